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
