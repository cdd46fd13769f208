# Request validation over protobuf descriptors: the bound table (LimitTable), the walker (RequestValidator) and
# the project's table (Exs2dRequestLimits). ServerRunner applies it to every request (common/server).
exs2d_cc_library(AREA common NAME validation
  SRCS limit_table.cc request_validator.cc exs2d_request_limits.cc
  HDRS limit_table.h request_validator.h exs2d_request_limits.h
  PUBLIC_DEPS protobuf::libprotobuf absl::status absl::statusor
  PRIVATE_DEPS exs2d::common::status absl::strings)

exs2d_cc_test(AREA common NAME validation
  SRCS test/request_validator_test.cc test/exs2d_request_limits_test.cc
  DEPS exs2d::common::validation exs2d::proto::orchestrator_v1 exs2d::proto::subtask_v1
    exs2d::proto::arm_v1 exs2d::proto::coordination_v1 exs2d::proto::grounding_v1 exs2d::proto::common_v1
    absl::strings)
