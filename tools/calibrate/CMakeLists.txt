# exs2d_calibrate: camera intrinsics (ChArUco), camera -> cell extrinsics, eye-to-hand calibration with views
# captured through the arm gateway. README.md.
exs2d_cc_library(AREA calibrate NAME calibration
  SRCS charuco_board.cc camera_calibration.cc
  HDRS charuco_board.h camera_calibration.h
  PUBLIC_DEPS opencv_core opencv_aruco Eigen3::Eigen absl::statusor
  PRIVATE_DEPS opencv_imgproc opencv_calib3d absl::strings absl::str_format)

# Writing the camera block into a cell file in place (text-level: the file's comments and other blocks kept).
exs2d_cc_library(AREA calibrate NAME cell_update
  SRCS cell_file_update.cc
  HDRS cell_file_update.h
  PUBLIC_DEPS absl::statusor absl::strings)

# The hand-eye views taken through the arm gateway (its ExecuteRound, GetArmState and Capture).
exs2d_cc_library(AREA calibrate NAME handeye_capture
  SRCS handeye_capture.cc
  HDRS handeye_capture.h
  PUBLIC_DEPS exs2d::proto::arm_v1 opencv_core Eigen3::Eigen absl::status absl::statusor absl::time
  PRIVATE_DEPS exs2d::calibrate::calibration exs2d::common::client exs2d::common::geometry
    exs2d::common::grpc_status exs2d::common::observation exs2d::common::status opencv_imgcodecs opencv_imgproc
    absl::strings absl::str_format)

exs2d_cc_binary(NAME calibrate
  SRCS calibrate_main.cc
  DEPS exs2d::calibrate::calibration exs2d::calibrate::handeye_capture exs2d::calibrate::cell_update
    exs2d::common::cell exs2d::common::client exs2d::common::status opencv_imgcodecs yaml-cpp absl::flags
    absl::flags_parse absl::strings absl::str_format)

exs2d_cc_test(AREA calibrate NAME calibration
  SRCS test/camera_calibration_test.cc
  DEPS exs2d::calibrate::calibration)
exs2d_cc_test(AREA calibrate NAME cell_update
  SRCS test/cell_file_update_test.cc
  DEPS exs2d::calibrate::cell_update exs2d::calibrate::calibration exs2d::common::cell)
