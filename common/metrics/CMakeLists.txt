# Prometheus metrics written by hand (no maintained C++ client is packaged in Debian 12): registry + text
# exposition, the /metrics HTTP server (cpp-httplib) and the gRPC server interceptor for RPC counts/latency.
exs2d_cc_library(AREA common NAME metrics
  SRCS metric.cc metric_registry.cc text_format.cc metrics_http_server.cc rpc_metrics_interceptor.cc
  HDRS metric.h metric_registry.h text_format.h metrics_http_server.h rpc_metrics_interceptor.h scoped_timer.h
  PUBLIC_DEPS gRPC::grpc++ absl::status absl::statusor absl::strings Threads::Threads
  PRIVATE_DEPS PkgConfig::CPP_HTTPLIB spdlog::spdlog)

exs2d_cc_test(AREA common NAME metrics
  SRCS test/metric_registry_test.cc test/text_format_test.cc test/metrics_http_server_test.cc
    test/rpc_metrics_interceptor_test.cc
  DEPS exs2d::common::metrics exs2d::common::server exs2d::common::server_testing PkgConfig::CPP_HTTPLIB)
