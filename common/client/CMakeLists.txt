# ChannelFactory: client channels with round_robin, idempotent-only retries, TLS/mTLS, bearer token,
# keepalive; per-call deadline helpers. (The config-file reader for client sections is common/service.)
exs2d_cc_library(AREA common NAME client
  SRCS channel_factory.cc call_context.cc
  HDRS channel_factory.h call_context.h
  PUBLIC_DEPS gRPC::grpc++ absl::status absl::statusor absl::time absl::strings
  PRIVATE_DEPS exs2d::common::tracing exs2d::common::status nlohmann_json::nlohmann_json absl::str_format)

exs2d_cc_test(AREA common NAME client
  SRCS test/channel_factory_test.cc
  DEPS exs2d::common::client exs2d::common::server exs2d::common::server_testing
  nlohmann_json::nlohmann_json)
