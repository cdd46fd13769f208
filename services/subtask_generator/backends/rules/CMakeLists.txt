exs2d_cc_library(AREA subtask NAME rules
  SRCS instruction_parser.cc plan_builder.cc rules_backend.cc rules_backend_config.cc two_arm_phrasing.cc
  HDRS instruction_parser.h plan_builder.h rules_backend.h rules_backend_config.h two_arm_phrasing.h
  PUBLIC_DEPS exs2d::subtask::backend exs2d::common::domain absl::status absl::statusor absl::strings
  PRIVATE_DEPS exs2d::subtask::plan exs2d::common::status)

exs2d_cc_test(AREA subtask NAME rules_backend
  SRCS test/instruction_parser_test.cc test/rules_backend_test.cc test/rules_backend_language_test.cc
    test/two_arm_phrasing_test.cc
  DEPS exs2d::subtask::rules exs2d::subtask::plan exs2d::sim::tasks)
