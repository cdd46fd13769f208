# The start-up and serving sequence shared by every service binary.
exs2d_cc_library(AREA common NAME service
  SRCS service_main.cc channel_config.cc
  HDRS service_main.h channel_config.h
  PUBLIC_DEPS exs2d::common::config exs2d::common::server exs2d::common::client exs2d::common::metrics absl::status
  PRIVATE_DEPS exs2d::common::logging exs2d::common::tracing exs2d::common::status spdlog::spdlog)
