# W3C trace context: traceparent parsing/formatting, the per-request server hooks that put trace_id/task_id on
# every log line, task traces by id, and the client-side metadata injection.
exs2d_cc_library(AREA common NAME tracing
  SRCS trace_context.cc request_trace.cc
  HDRS trace_context.h request_trace.h
  PUBLIC_DEPS exs2d::common::logging gRPC::grpc++ absl::status absl::statusor absl::strings
  PRIVATE_DEPS spdlog::spdlog)

exs2d_cc_test(AREA common NAME tracing
  SRCS test/trace_context_test.cc test/request_trace_test.cc
  DEPS exs2d::common::tracing exs2d::common::server exs2d::common::server_testing exs2d::common::client)
