# Shared ArmBackend conformance suite (arm_backend_conformance.h). An OBJECT library so that the TEST_P bodies
# reach every test binary that links it (a static archive would drop the unreferenced registrations).
if(EXS2D_BUILD_TESTS)
  add_library(exs2d_arm_gateway_backend_conformance OBJECT arm_backend_conformance.cc arm_backend_conformance.h)
  target_compile_options(exs2d_arm_gateway_backend_conformance PRIVATE ${EXS2D_WARNING_FLAGS})
  target_include_directories(exs2d_arm_gateway_backend_conformance PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(exs2d_arm_gateway_backend_conformance
    PUBLIC GTest::gtest GTest::gmock exs2d::common::domain absl::status absl::statusor Eigen3::Eigen opencv_core)
  add_library(exs2d::arm_gateway::backend_conformance ALIAS exs2d_arm_gateway_backend_conformance)
endif()

# The sim backend runs the same suite (it lives beside the gateway service, which owns the sim adapter).
if(TARGET exs2d_arm_gateway_service)
  exs2d_cc_test(AREA arm_gateway NAME sim_backend_conformance SRCS sim_backend_conformance_test.cc
    DEPS exs2d::arm_gateway::backend_conformance exs2d::arm_gateway::service exs2d::arm_gateway::sim_cell
      exs2d::common::cell)
endif()
if(TARGET exs2d_arm_gateway_service)
  exs2d_cc_test(AREA arm_gateway NAME service SRCS arm_gateway_service_test.cc
    DEPS exs2d::arm_gateway::service exs2d::common::cell)
endif()
if(TARGET exs2d_arm_gateway_service)
  exs2d_cc_test(AREA arm_gateway NAME gateway_config SRCS gateway_config_test.cc
    DEPS exs2d::arm_gateway::service exs2d::common::cell exs2d::common::config)
  exs2d_cc_test(AREA arm_gateway NAME gateway_sim_backend SRCS gateway_sim_backend_test.cc
    DEPS exs2d::arm_gateway::service exs2d::arm_gateway::sim_cell exs2d::common::cell)
endif()
if(TARGET exs2d_arm_gateway_service)
  exs2d_cc_test(AREA arm_gateway NAME conversions SRCS arm_gateway_conversions_test.cc
    DEPS exs2d::arm_gateway::service exs2d::common::observation exs2d::common::cell)
endif()
