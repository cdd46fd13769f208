# P-DCoord (docs/architecture.md §1 step 3, §6): round scheduling (scheduling/) and dual-arm motion (motion/).
add_subdirectory(scheduling)
add_subdirectory(motion)

# The service: conversions, the gRPC adapter and the binary.
exs2d_cc_library(AREA coordinator NAME service
  SRCS coordination_conversions.cc coordination_service.cc coordinator_config.cc
  HDRS coordination_conversions.h coordination_service.h coordinator_config.h
  PUBLIC_DEPS exs2d::coordinator::motion exs2d::coordinator::scheduling exs2d::proto::coordination_v1
    exs2d::common::cell_model exs2d::common::config absl::synchronization
  PRIVATE_DEPS exs2d::common::client exs2d::common::domain_proto exs2d::common::geometry exs2d::common::grpc_status
    exs2d::common::status absl::strings absl::time spdlog::spdlog)
exs2d_cc_binary(NAME coordinator
  SRCS main.cc
  DEPS exs2d::coordinator::service exs2d::common::service exs2d::common::cell)
exs2d_cc_test(AREA coordinator NAME config SRCS test/coordinator_config_test.cc
  DEPS exs2d::coordinator::service exs2d::tests::support)
exs2d_cc_test(AREA coordinator NAME conversions SRCS test/coordination_conversions_test.cc
  DEPS exs2d::coordinator::service)

exs2d_cc_test(AREA coordinator NAME service SRCS test/coordination_service_test.cc
  DEPS exs2d::coordinator::service exs2d::common::cell exs2d::common::geometry gRPC::grpc++ TIMEOUT 120)
