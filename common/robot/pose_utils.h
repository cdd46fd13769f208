// Small pose helpers shared by IK callers, planners and tests.
//
// Units: meters, radians. Thread-safe (pure functions).
#ifndef EXS2D_COMMON_ROBOT_POSE_UTILS_H_
#define EXS2D_COMMON_ROBOT_POSE_UTILS_H_

#include "Eigen/Geometry"

namespace exs2d::robot {

// Tool pose for a top-down grasp: tool origin at `position`, tool z axis pointing straight down (world -z),
// tool x axis at `yaw_rad` about world z, i.e. R = Rz(yaw) * Rx(pi). Same frame as `position`.
Eigen::Isometry3d TopDownToolPose(const Eigen::Vector3d& position, double yaw_rad);

// How far a tool points down: the cosine of the angle between the tool z axis (the approach direction,
// `tool_rotation` the tool's orientation in the world) and world -z; 1 straight down, 0 horizontal. A tool
// is within a tilt limit when this is >= cos(limit) (the carry-tilt check of the collision checker and the
// coordinator's upright pre-place search). Inline: the collision checker's hot path calls it.
inline double ToolDownCosine(const Eigen::Matrix3d& tool_rotation) { return -tool_rotation.col(2).z(); }

// Position error |a.t - b.t| (m).
double PositionError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

// Rotation angle of a.R^T * b.R (rad, in [0, pi]).
double OrientationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

// Pose from position and unit quaternion (w, x, y, z); the quaternion is normalized.
Eigen::Isometry3d MakePose(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation);

// Pose from position and yaw about z.
Eigen::Isometry3d MakePoseXyzYaw(const Eigen::Vector3d& position, double yaw_rad);

// Fixed-axis roll-pitch-yaw, R = Rz(rz) * Ry(ry) * Rx(rx): the convention of the Pro 630 controller's
// get_coords / set_coords (which speak mm and degrees: convert at the driver's edge). rpy in rad.
Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& rpy_rad);
// Inverse of RotationFromRpy, with ry in [-pi/2, pi/2]; at ry = +-pi/2 (gimbal lock) rx is set to 0.
Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& rotation);

}  // namespace exs2d::robot

#endif  // EXS2D_COMMON_ROBOT_POSE_UTILS_H_
