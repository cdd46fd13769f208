# spdlog setup shared by every service: service name and per-thread context (task id...) on every line.
exs2d_cc_library(AREA common NAME logging
  SRCS log_context.cc logging.cc
  HDRS log_context.h logging.h
  PUBLIC_DEPS spdlog::spdlog absl::status absl::statusor absl::strings
  PRIVATE_DEPS absl::str_format)

exs2d_cc_test(AREA common NAME logging SRCS test/logging_test.cc DEPS exs2d::common::logging)
