// The views of an eye-to-hand calibration, taken by the arm gateway itself: one arm, with the ChArUco board
// on its tool, is moved through a list of joint poses (ExecuteRound, so every move passes the gateway's
// safety check), and at each pose, once the arm has settled, the gateway's tool pose (GetArmState) and a
// camera frame (Capture) are read. The tool pose is the cell frame's, so HandEyeCameraInBase on these views
// gives the camera in the cell directly (`exs2d_calibrate capture`, then `exs2d_calibrate handeye`;
// README.md).
//
// Units and frames: radians, seconds, meters; poses in the cell (world) frame.
// Thread-safety: free functions; one call drives one arm at a time.
// Status codes: INVALID_ARGUMENT naming the option, or `poses[i]` (a pose that is not finite, or whose size
// is not the arm's joint count), before the arm moves; fewer than kMinHandEyePoses or more than
// kMaxHandEyePoses poses is INVALID_ARGUMENT. Then, prefixed "pose <i>: ": the gateway's own answers
// (NOT_FOUND for an unknown arm, INVALID_ARGUMENT for a refused trajectory, UNAVAILABLE, ...); ABORTED when a
// move does not complete (its outcome and reason named); FAILED_PRECONDITION when the arm is faulted before a
// move or ends farther than kReachedToleranceRad from the pose. WriteHandEyeViews: INTERNAL naming the file
// it cannot write.
#ifndef EXS2D_TOOLS_CALIBRATE_HANDEYE_CAPTURE_H_
#define EXS2D_TOOLS_CALIBRATE_HANDEYE_CAPTURE_H_

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "exs2d/arm/v1/arm_gateway.grpc.pb.h"

namespace exs2d::calibrate {

inline constexpr int kMaxHandEyePoses = 64;
inline constexpr double kReachedToleranceRad = 0.01;
inline constexpr double kMaxJointSpeedRadPerS = 1.0;  // The capture's speed ceiling (57.3 deg/s).

struct HandEyeCaptureOptions {
  std::string arm;       // The arm carrying the board (required).
  std::string world_id;  // "" for the gateway's default world.
  // Speed of the joint that moves farthest in each move, rad/s, in (0, kMaxJointSpeedRadPerS]; a move lasts
  // at least 0.5 s.
  double joint_speed_rad_per_s = 0.2;
  absl::Duration settle = absl::Milliseconds(500);  // Wait after a move before reading, [0, 10 s].
  absl::Duration call_timeout = absl::Seconds(10);  // Per call, (0, 120 s]; a move gets its duration more.
};

struct HandEyeView {
  Eigen::VectorXd joints_rad;                                       // As reported after the move.
  Eigen::Isometry3d tool_in_world = Eigen::Isometry3d::Identity();  // The gateway's tool pose.
  cv::Mat color_rgb8;                                               // The frame captured at that pose.
};

absl::StatusOr<std::vector<HandEyeView>> CaptureHandEyeViews(
    arm::v1::ArmGatewayService::StubInterface& gateway, const HandEyeCaptureOptions& options,
    const std::vector<Eigen::VectorXd>& poses);

// Writes <folder>/view_<NN>.png (the colour frames) and <folder>/views.yaml, a list of
// {image: view_<NN>.png, tool_in_world: [x, y, z, qw, qx, qy, qz], joints_rad: [...]}: the --views input of
// `exs2d_calibrate handeye`. Creates the folder.
absl::Status WriteHandEyeViews(const std::string& folder, const std::vector<HandEyeView>& views);

}  // namespace exs2d::calibrate

#endif  // EXS2D_TOOLS_CALIBRATE_HANDEYE_CAPTURE_H_
