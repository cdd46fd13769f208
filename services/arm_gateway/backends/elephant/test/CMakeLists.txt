# Test-only fake Pro 630 controller (real wire protocol on 127.0.0.1) and the elephant backend's tests.
exs2d_cc_library(AREA arm_gateway NAME elephant_fake_controller
  SRCS fake_pro630_controller.cc
  HDRS fake_pro630_controller.h
  PUBLIC_DEPS absl::status absl::statusor absl::strings absl::synchronization absl::time Threads::Threads
  PRIVATE_DEPS Eigen3::Eigen)

exs2d_cc_test(AREA arm_gateway NAME elephant_protocol
  SRCS pro630_wire_test.cc pro630_reply_reader_test.cc round_timeline_test.cc
  DEPS exs2d::arm_gateway::elephant)

exs2d_cc_test(AREA arm_gateway NAME elephant_client
  SRCS pro630_client_test.cc fake_pro630_controller_test.cc
  DEPS exs2d::arm_gateway::elephant_client exs2d::arm_gateway::elephant_fake_controller)

exs2d_cc_test(AREA arm_gateway NAME elephant_backend
  SRCS elephant_backend_test.cc
  DEPS exs2d::arm_gateway::elephant exs2d::arm_gateway::elephant_fake_controller)

if(EXISTS ${PROJECT_SOURCE_DIR}/services/arm_gateway/test/CMakeLists.txt)
  exs2d_cc_test(AREA arm_gateway NAME elephant_conformance
    SRCS elephant_backend_conformance_test.cc
    DEPS exs2d::arm_gateway::elephant exs2d::arm_gateway::elephant_fake_controller exs2d::arm_gateway::camera
      exs2d_arm_gateway_backend_conformance)
endif()
