# exs2d_demo: the README's demo, through the public API (tools/demo.sh starts the services around it).
exs2d_cc_binary(NAME demo
  SRCS demo_main.cc
  DEPS exs2d::proto::orchestrator_v1 ${OpenCV_LIBS} absl::flags absl::flags_parse absl::strings absl::str_format
    absl::time nlohmann_json::nlohmann_json)
