# The one in-memory observation type (header only: cameras and the sim use it without the proto library),
# and its wire codec.
exs2d_cc_library(AREA common NAME rgbd_observation
  HDRS rgbd_observation.h
  PUBLIC_DEPS exs2d::common::camera_intrinsics Eigen3::Eigen opencv_core absl::time)

exs2d_cc_library(AREA common NAME observation
  SRCS proto_observation.cc
  HDRS proto_observation.h
  PUBLIC_DEPS exs2d::proto::common_v1 exs2d::common::rgbd_observation exs2d::common::image absl::statusor
  PRIVATE_DEPS exs2d::common::geometry exs2d::common::status absl::strings)

exs2d_cc_test(AREA common NAME observation SRCS test/proto_observation_test.cc DEPS exs2d::common::observation)
