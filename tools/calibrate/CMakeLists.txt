# exs2d_calibrate: camera intrinsics (ChArUco), camera -> cell extrinsics, eye-to-hand calibration. README.md.
exs2d_cc_library(AREA calibrate NAME calibration
  SRCS charuco_board.cc camera_calibration.cc
  HDRS charuco_board.h camera_calibration.h
  PUBLIC_DEPS opencv_core opencv_aruco Eigen3::Eigen absl::statusor
  PRIVATE_DEPS opencv_imgproc opencv_calib3d absl::strings absl::str_format)

exs2d_cc_binary(NAME calibrate
  SRCS calibrate_main.cc
  DEPS exs2d::calibrate::calibration opencv_imgcodecs yaml-cpp absl::flags absl::flags_parse absl::strings
    absl::str_format)

exs2d_cc_test(AREA calibrate NAME calibration
  SRCS test/camera_calibration_test.cc
  DEPS exs2d::calibrate::calibration)
