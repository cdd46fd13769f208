# Grounding service (SA-Map): the backend interface and its shared helpers live here, implementations in
# backends/, the gRPC adapter, conversions, config and main.cc at this level.
add_subdirectory(perception)

exs2d_cc_library(AREA grounding NAME api
  SRCS object_query.cc
  HDRS grounder.h object_query.h
  PUBLIC_DEPS exs2d::grounding::perception exs2d::common::angles exs2d::common::domain absl::status absl::statusor absl::strings
              absl::time Eigen3::Eigen ${OpenCV_LIBS})

add_subdirectory(backends/classical)
add_subdirectory(backends/model)
add_subdirectory(backends/learned)
add_subdirectory(backends/oracle)

exs2d_cc_library(AREA grounding NAME service
  SRCS grounding_conversions.cc grounding_service.cc grounding_config.cc observation_store.cc
  HDRS grounding_conversions.h grounding_service.h grounding_config.h observation_store.h
  PUBLIC_DEPS exs2d::grounding::api exs2d::grounding::classical exs2d::grounding::model exs2d::grounding::learned exs2d::grounding::oracle
    exs2d::common::backend_registry
    exs2d::proto::grounding_v1
    exs2d::common::config exs2d::common::image absl::synchronization absl::time
  PRIVATE_DEPS exs2d::common::client exs2d::common::observation exs2d::common::geometry exs2d::common::domain_proto
    exs2d::common::grpc_status exs2d::common::status exs2d::common::metrics spdlog::spdlog absl::strings absl::hash)

exs2d_cc_binary(NAME grounding
  SRCS main.cc
  DEPS exs2d::grounding::service exs2d::common::service spdlog::spdlog)

add_subdirectory(test)
add_subdirectory(bench)

exs2d_cc_test(AREA grounding NAME object_query SRCS test/object_query_test.cc DEPS exs2d::grounding::api)
exs2d_cc_test(AREA grounding NAME grounding_config SRCS test/grounding_config_test.cc DEPS exs2d::grounding::service)
exs2d_cc_test(AREA grounding NAME observation_store SRCS test/observation_store_test.cc
  DEPS exs2d::grounding::service)
