# Arm gateway service: one robot cell behind one API (docs/architecture.md §2). The interface is arm_backend.h; backends
# live in backends/<name>/, the hardware camera in camera/, the safety layer in safety/, the simulated task families in tasks/, the shared
# backend conformance suite in test/.
foreach(dir tasks safety camera backends/fake backends/sim backends/elephant)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# The service: conversions, the gRPC adapter, backend selection and the binary.
if(TARGET exs2d_arm_gateway_safety AND TARGET exs2d_arm_gateway_fake_backend AND TARGET exs2d_arm_gateway_elephant
   AND TARGET exs2d_arm_gateway_sim_cell)
  exs2d_cc_library(AREA arm_gateway NAME service
    SRCS arm_gateway_conversions.cc arm_gateway_service.cc backend_factory.cc backends/sim/gateway_sim_backend.cc
      gateway_config.cc
    HDRS arm_gateway_conversions.h arm_gateway_service.h backend_factory.h arm_backend.h
      backends/sim/gateway_sim_backend.h gateway_config.h
    PUBLIC_DEPS exs2d::arm_gateway::safety exs2d::proto::arm_v1 exs2d::common::cell_model exs2d::common::domain
      exs2d::common::config exs2d::common::backend_registry exs2d::common::metrics exs2d::common::observation
      absl::statusor absl::synchronization
    PRIVATE_DEPS exs2d::arm_gateway::fake_backend exs2d::arm_gateway::elephant exs2d::arm_gateway::camera
      exs2d::arm_gateway::sim exs2d::arm_gateway::sim_observation
      exs2d::arm_gateway::sim_tasks exs2d::arm_gateway::sim_cell exs2d::common::domain_proto
      exs2d::common::geometry exs2d::common::grpc_status exs2d::common::logging
      exs2d::common::server exs2d::common::status spdlog::spdlog absl::strings)
  exs2d_cc_binary(NAME arm_gateway
    SRCS main.cc
    DEPS exs2d::arm_gateway::service exs2d::common::service exs2d::common::cell exs2d::common::status spdlog::spdlog)
endif()

# The shared backend conformance suite and the service tests (after the service, which they use).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test/CMakeLists.txt)
  add_subdirectory(test)
endif()
