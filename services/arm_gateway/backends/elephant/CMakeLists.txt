# Elephant Robotics Pro 630 backend of the arm gateway (TCP text protocol, port 5001). See README.md.
exs2d_cc_library(AREA arm_gateway NAME elephant_protocol
  SRCS pro630_wire.cc pro630_reply_reader.cc
  HDRS pro630_wire.h pro630_reply_reader.h
  PUBLIC_DEPS absl::status absl::statusor absl::strings Eigen3::Eigen)

exs2d_cc_library(AREA arm_gateway NAME elephant_client
  SRCS pro630_client.cc
  HDRS pro630_client.h
  PUBLIC_DEPS exs2d::arm_gateway::elephant_protocol absl::synchronization absl::time
  PRIVATE_DEPS spdlog::spdlog)

exs2d_cc_library(AREA arm_gateway NAME elephant
  SRCS elephant_backend.cc round_timeline.cc
  HDRS elephant_backend.h round_timeline.h
  PUBLIC_DEPS exs2d::arm_gateway::elephant_client exs2d::arm_gateway::camera_interface exs2d::common::domain opencv_core Eigen3::Eigen absl::status
    absl::statusor
    absl::synchronization absl::time Threads::Threads
  PRIVATE_DEPS exs2d::common::status absl::str_format spdlog::spdlog)

if(EXS2D_BUILD_TESTS)
  add_subdirectory(test)
endif()
