# The camera-intrinsics value type (header only: the cell config and the observation codec share it without
# the proto library), and the proto conversions of poses (Eigen) and intrinsics.
exs2d_cc_library(AREA common NAME camera_intrinsics HDRS camera_intrinsics.h)
exs2d_cc_library(AREA common NAME angles HDRS angles.h)

exs2d_cc_library(AREA common NAME geometry
  SRCS proto_geometry.cc
  HDRS proto_geometry.h
  PUBLIC_DEPS exs2d::proto::common_v1 exs2d::common::camera_intrinsics exs2d::common::domain Eigen3::Eigen absl::statusor
    absl::strings)

exs2d_cc_test(AREA common NAME geometry SRCS test/proto_geometry_test.cc DEPS exs2d::common::geometry)
exs2d_cc_test(AREA common NAME angles SRCS test/angles_test.cc DEPS exs2d::common::angles)
exs2d_cc_test(AREA common NAME camera_intrinsics SRCS test/camera_intrinsics_test.cc
  DEPS exs2d::common::camera_intrinsics)
