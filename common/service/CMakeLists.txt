# The start-up and serving sequence shared by every service binary.
exs2d_cc_library(AREA common NAME service
  SRCS service_main.cc channel_config.cc
  HDRS service_main.h channel_config.h
  PUBLIC_DEPS exs2d::common::config exs2d::common::server exs2d::common::client exs2d::common::metrics absl::status
  PRIVATE_DEPS exs2d::common::logging exs2d::common::tracing exs2d::common::status spdlog::spdlog)

# Backends chosen by name from config: one registry shape for every service (header only).
exs2d_cc_library(AREA common NAME backend_registry
  HDRS backend_registry.h
  PUBLIC_DEPS exs2d::common::config absl::status absl::statusor absl::strings)

exs2d_cc_test(AREA common NAME backend_registry SRCS test/backend_registry_test.cc DEPS exs2d::common::backend_registry)
