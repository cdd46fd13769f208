# Subtask generator (VL-SubGen): backend interface, shared plan checks, backends, evaluation bench.
# The gRPC service adapter, its conversions and main.cc are added here by the service owner.
exs2d_cc_library(AREA subtask NAME backend
  SRCS call_bounds.cc
  HDRS call_bounds.h subtask_backend.h
  PUBLIC_DEPS exs2d::common::domain exs2d::common::image absl::status absl::statusor absl::strings absl::time)

exs2d_cc_library(AREA subtask NAME plan
  SRCS object_refs.cc plan_validator.cc
  HDRS object_refs.h plan_validator.h
  PUBLIC_DEPS exs2d::common::domain absl::status absl::strings)

exs2d_cc_test(AREA subtask NAME plan_validator SRCS test/plan_validator_test.cc DEPS exs2d::subtask::plan)

add_subdirectory(backends)
add_subdirectory(eval)

# The interface's contract, run against every backend.
exs2d_cc_test(AREA subtask NAME backend_conformance
  SRCS test/subtask_backend_conformance_test.cc
  DEPS exs2d::subtask::rules exs2d::subtask::vlm exs2d::subtask::fake_openai_server exs2d::subtask::plan
       nlohmann_json::nlohmann_json absl::strings absl::synchronization)

# The service: gRPC adapter and binary.
exs2d_cc_library(AREA subtask NAME service
  SRCS subtask_service.cc
  HDRS subtask_service.h
  PUBLIC_DEPS exs2d::subtask::backend exs2d::proto::subtask_v1
  PRIVATE_DEPS exs2d::common::client exs2d::common::domain_proto exs2d::common::observation exs2d::common::grpc_status
    exs2d::common::status exs2d::common::metrics absl::strings absl::time)
exs2d_cc_binary(NAME subtask_generator
  SRCS main.cc
  DEPS exs2d::subtask::service exs2d::subtask::backend_factory exs2d::common::service exs2d::common::status)
