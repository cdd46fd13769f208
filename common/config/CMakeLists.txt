# Service configuration: YAML file -> typed struct with validation, environment overrides, common flags.
exs2d_cc_library(AREA common NAME config
  SRCS config_reader.cc server_config.cc command_line.cc
  HDRS config_reader.h server_config.h command_line.h
  PUBLIC_DEPS yaml-cpp absl::status absl::statusor absl::strings absl::optional
  PRIVATE_DEPS exs2d::common::status absl::flags absl::flags_parse absl::flags_usage)

exs2d_cc_test(AREA common NAME config
  SRCS test/config_reader_test.cc test/server_config_test.cc test/command_line_test.cc
  DEPS exs2d::common::config absl::flags absl::flags_parse)
