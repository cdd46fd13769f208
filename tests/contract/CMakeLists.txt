# Contract tests: every service binary on a loopback port, checked for health, reflection, its contract's
# behaviour, JSON fixtures, and a Python client. The checks are also the user tool exs2d_contract_check.
exs2d_proto_library(AREA tests NAME grpc_reflection_v1alpha_proto
  ROOT ${EXS2D_GRPC_PROTO_DIR}
  PROTOS grpc/reflection/v1alpha/reflection.proto
  IMPORT_DIRS ${EXS2D_GRPC_PROTO_DIR}
  GRPC)

# Must not link grpc++_reflection: it carries its own copy of the reflection messages.
exs2d_cc_library(AREA tests NAME contract_checks
  SRCS contract_checks.cc
  HDRS contract_checks.h
  PUBLIC_DEPS gRPC::grpc++
  PRIVATE_DEPS exs2d::tests::grpc_reflection_v1alpha_proto exs2d::common::health_proto
    exs2d::proto::arm_v1 exs2d::proto::grounding_v1 exs2d::proto::subtask_v1 exs2d::proto::coordination_v1
    exs2d::proto::orchestrator_v1 absl::strings)

exs2d_cc_binary(NAME contract_check
  SRCS contract_check_main.cc
  DEPS exs2d::tests::contract_checks absl::flags absl::flags_parse absl::flags_usage absl::strings
    nlohmann_json::nlohmann_json)

exs2d_cc_test(AREA tests NAME contract
  SRCS contract_test.cc
  DEPS exs2d::tests::contract_checks exs2d::tests::support exs2d::proto::arm_v1 exs2d::proto::grounding_v1
    exs2d::proto::subtask_v1 exs2d::proto::coordination_v1 exs2d::proto::orchestrator_v1
    exs2d::arm_gateway::elephant_fake_controller exs2d::arm_gateway::camera absl::strings opencv_core Eigen3::Eigen
  LABELS contract
  TIMEOUT 300)
# The test starts the service binaries: build them first.
foreach(binary exs2d_arm_gateway exs2d_grounding exs2d_subtask_generator exs2d_coordinator exs2d_orchestrator
        exs2d_contract_check)
  if(TARGET ${binary} AND TARGET exs2d_tests_contract_test)
    add_dependencies(exs2d_tests_contract_test ${binary})
  endif()
endforeach()

# The contracts from Python (Debian's python3-grpcio / python3-grpc-tools under /usr/bin/python3).
add_test(NAME tests.python_contract COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python_contract_test.py
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(tests.python_contract PROPERTIES LABELS contract TIMEOUT 300
  ENVIRONMENT "EXS2D_SOURCE_DIR=${PROJECT_SOURCE_DIR};EXS2D_BINARY_DIR=${PROJECT_BINARY_DIR}")
