# exs2dctl: the C++ command-line client of the public API.
exs2d_cc_binary(NAME ctl
  SRCS exs2dctl.cc
  DEPS exs2d::proto::orchestrator_v1 exs2d::common::client absl::flags absl::flags_parse absl::flags_usage
    absl::strings absl::str_format)
set_target_properties(exs2d_ctl PROPERTIES OUTPUT_NAME exs2dctl)
