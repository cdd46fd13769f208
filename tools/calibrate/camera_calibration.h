// The calibration computations behind exs2d_calibrate (tools/calibrate/README.md):
//   - CalibrateIntrinsics: pinhole + 5 distortion coefficients from ChArUco views (cv::aruco::calibrateCameraCharuco);
//   - EstimateBoardPose: the board's pose in the camera from one view (cv::aruco::estimatePoseCharucoBoard);
//   - CameraInWorldFromBoard: camera -> cell extrinsics from a board lying at a known pose in the cell;
//   - HandEyeCameraInBase: eye-to-hand calibration (camera fixed, board on the tool flange) with
//     cv::calibrateHandEye from N flange poses (from the arm) and the board poses seen at them;
//   - CameraBlockYaml: the cell file's camera block for the result.
//
// Frames and units: meters, radians, pixels; `a_in_b` is the pose of frame a in frame b. Camera = OpenCV optical
// frame (x right, y down, z forward), as the cell file's camera pose.
//
// Thread-safety: pure functions.
// Status codes: INVALID_ARGUMENT for too few views / poses (naming how many are needed), mismatched inputs, or
// degenerate motions (hand-eye rotations too small or about one axis only); NOT_FOUND passes through from board
// detection; INTERNAL for an OpenCV failure.
#ifndef EXS2D_TOOLS_CALIBRATE_CAMERA_CALIBRATION_H_
#define EXS2D_TOOLS_CALIBRATE_CAMERA_CALIBRATION_H_

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "absl/status/statusor.h"
#include "tools/calibrate/charuco_board.h"

namespace exs2d::calibrate {

inline constexpr int kMinIntrinsicsViews = 4;
inline constexpr int kMinHandEyePoses = 3;

struct IntrinsicsResult {
  PinholeIntrinsics intrinsics;
  double rms_reprojection_px = 0.0;
  int views = 0;
};

absl::StatusOr<IntrinsicsResult> CalibrateIntrinsics(const CharucoBoard& board,
                                                     const std::vector<BoardObservation>& views, cv::Size image_size);

struct BoardPose {
  Eigen::Isometry3d board_in_camera = Eigen::Isometry3d::Identity();
  double rms_reprojection_px = 0.0;
};

absl::StatusOr<BoardPose> EstimateBoardPose(const CharucoBoard& board, const BoardObservation& view,
                                            const PinholeIntrinsics& intrinsics);

Eigen::Isometry3d CameraInWorldFromBoard(const Eigen::Isometry3d& board_in_world,
                                         const Eigen::Isometry3d& board_in_camera);

struct HandEyeResult {
  Eigen::Isometry3d camera_in_base = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d board_in_flange = Eigen::Isometry3d::Identity();
  // Largest disagreement, over the poses, between the board pose predicted through the arm and the one seen.
  double max_translation_residual_m = 0.0;
  double max_rotation_residual_rad = 0.0;
};

// `min_rotation_rad`: relative flange rotations smaller than this do not count as motion.
absl::StatusOr<HandEyeResult> HandEyeCameraInBase(const std::vector<Eigen::Isometry3d>& flange_in_base,
                                                  const std::vector<Eigen::Isometry3d>& board_in_camera,
                                                  double min_rotation_rad = 0.17);

// The cell file's `camera:` block (position_m, quaternion_wxyz, intrinsics, depth_range_m), indented by two spaces
// under `camera:`, with the distortion and errors as comments.
std::string CameraBlockYaml(const Eigen::Isometry3d& camera_in_world, const PinholeIntrinsics& intrinsics,
                            double depth_min_m, double depth_max_m, const std::string& comment);

}  // namespace exs2d::calibrate

#endif  // EXS2D_TOOLS_CALIBRATE_CAMERA_CALIBRATION_H_
