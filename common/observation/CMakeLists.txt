exs2d_cc_library(AREA common NAME observation
  SRCS proto_observation.cc
  HDRS proto_observation.h
  PUBLIC_DEPS exs2d::proto::common_v1 exs2d::common::camera_intrinsics exs2d::common::image Eigen3::Eigen opencv_core absl::statusor absl::time
  PRIVATE_DEPS exs2d::common::geometry exs2d::common::status absl::strings)

exs2d_cc_test(AREA common NAME observation SRCS test/proto_observation_test.cc DEPS exs2d::common::observation)
