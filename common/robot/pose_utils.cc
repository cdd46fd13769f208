#include "common/robot/pose_utils.h"

#include <algorithm>
#include <cmath>

namespace exs2d::robot {

Eigen::Isometry3d TopDownToolPose(const Eigen::Vector3d& position, double yaw_rad) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = position;
  pose.linear() = (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                      .toRotationMatrix();
  return pose;
}

double PositionError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm();
}

double OrientationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::Matrix3d relative = a.linear().transpose() * b.linear();
  // Angle from the trace; clamped because rounding can push the cosine just outside [-1, 1].
  const double cosine = std::clamp((relative.trace() - 1.0) / 2.0, -1.0, 1.0);
  if (cosine > 0.999999) {
    // acos loses precision near 0: use the skew part instead.
    const Eigen::Vector3d skew(relative(2, 1) - relative(1, 2), relative(0, 2) - relative(2, 0),
                               relative(1, 0) - relative(0, 1));
    return std::asin(std::min(1.0, skew.norm() / 2.0));
  }
  return std::acos(cosine);
}

Eigen::Isometry3d MakePose(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = position;
  pose.linear() = orientation.normalized().toRotationMatrix();
  return pose;
}

Eigen::Isometry3d MakePoseXyzYaw(const Eigen::Vector3d& position, double yaw_rad) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = position;
  pose.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return pose;
}

Eigen::Matrix3d RotationFromRpy(const Eigen::Vector3d& rpy_rad) {
  return (Eigen::AngleAxisd(rpy_rad.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy_rad.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy_rad.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3d RpyFromRotation(const Eigen::Matrix3d& r) {
  // R = Rz Ry Rx: r(2,0) = -sin(ry), r(2,1) = cos(ry) sin(rx), r(2,2) = cos(ry) cos(rx),
  // r(1,0) = sin(rz) cos(ry), r(0,0) = cos(rz) cos(ry).
  // atan2 keeps full precision near +-pi/2, where asin(-r(2,0)) would not.
  const double pitch = std::atan2(-r(2, 0), std::hypot(r(0, 0), r(1, 0)));
  if (std::hypot(r(0, 0), r(1, 0)) < 1e-9) {
    // Gimbal lock: only rz - rx (or rz + rx) is defined; report rx = 0.
    return Eigen::Vector3d(0.0, pitch, std::atan2(-r(0, 1), r(1, 1)));
  }
  return Eigen::Vector3d(std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0)));
}

}  // namespace exs2d::robot
