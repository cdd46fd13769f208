# The safety layer in front of every arm backend.
exs2d_cc_library(AREA arm_gateway NAME safety
  SRCS trajectory_validator.cc
  HDRS trajectory_validator.h
  PUBLIC_DEPS exs2d::common::cell_model exs2d::common::robot absl::statusor opencv_core
  PRIVATE_DEPS exs2d::common::cell exs2d::common::status absl::strings absl::str_format)

exs2d_cc_test(AREA arm_gateway NAME safety SRCS test/trajectory_validator_test.cc
  DEPS exs2d::arm_gateway::safety)
