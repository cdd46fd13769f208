# The `fake` ArmBackend: instant and deterministic, for other services' tests.
exs2d_cc_library(AREA arm_gateway NAME fake_backend
  SRCS fake_arm_backend.cc
  HDRS fake_arm_backend.h
  PUBLIC_DEPS exs2d::common::domain opencv_core Eigen3::Eigen absl::status absl::statusor absl::strings
    absl::synchronization absl::time
  PRIVATE_DEPS absl::str_format)

if(EXS2D_BUILD_TESTS)
  exs2d_cc_test(AREA arm_gateway NAME fake_backend
    SRCS test/fake_arm_backend_test.cc
    DEPS exs2d::arm_gateway::fake_backend)
  if(EXISTS ${PROJECT_SOURCE_DIR}/services/arm_gateway/test/CMakeLists.txt)
    exs2d_cc_test(AREA arm_gateway NAME fake_backend_conformance
      SRCS test/fake_arm_backend_conformance_test.cc
      DEPS exs2d::arm_gateway::fake_backend exs2d_arm_gateway_backend_conformance)
  endif()
endif()
