#include "common/geometry/proto_geometry.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace exs2d::geometry {
namespace {

bool Finite(double a, double b, double c) { return std::isfinite(a) && std::isfinite(b) && std::isfinite(c); }

}  // namespace

Eigen::Vector3d FromProto(const common::v1::Vector3& v) { return {v.x(), v.y(), v.z()}; }

common::v1::Vector3 ToProto(const Eigen::Vector3d& v) {
  common::v1::Vector3 out;
  out.set_x(v.x());
  out.set_y(v.y());
  out.set_z(v.z());
  return out;
}

absl::StatusOr<Eigen::Quaterniond> FromProto(const common::v1::Quaternion& q, absl::string_view field) {
  if (!Finite(q.w(), q.x(), q.y()) || !std::isfinite(q.z())) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": quaternion has a non-finite component"));
  }
  Eigen::Quaterniond out(q.w(), q.x(), q.y(), q.z());
  const double norm = out.norm();
  if (std::abs(norm - 1.0) > kQuaternionNormTolerance) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ": quaternion (w, x, y, z) must be unit length, has norm ", norm));
  }
  out.normalize();
  return out;
}

common::v1::Quaternion ToProto(const Eigen::Quaterniond& q) {
  common::v1::Quaternion out;
  out.set_w(q.w());
  out.set_x(q.x());
  out.set_y(q.y());
  out.set_z(q.z());
  return out;
}

absl::StatusOr<Eigen::Isometry3d> FromProto(const common::v1::Pose& pose, absl::string_view field,
                                            absl::string_view expected_frame) {
  if (!pose.frame().empty() && pose.frame() != expected_frame) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".frame: expected \"", expected_frame,
                                                   "\" (or empty), got \"", pose.frame(), "\""));
  }
  const Eigen::Vector3d position = FromProto(pose.position_m());
  if (!position.allFinite()) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".position_m: non-finite component"));
  }
  auto orientation = FromProto(pose.orientation(), absl::StrCat(field, ".orientation"));
  if (!orientation.ok()) return orientation.status();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = orientation->toRotationMatrix();
  out.translation() = position;
  return out;
}

common::v1::Pose ToProto(const Eigen::Isometry3d& pose, absl::string_view frame) {
  common::v1::Pose out;
  out.set_frame(std::string(frame));
  *out.mutable_position_m() = ToProto(Eigen::Vector3d(pose.translation()));
  *out.mutable_orientation() = ToProto(Eigen::Quaterniond(pose.linear()).normalized());
  return out;
}

common::v1::CameraIntrinsics ToProto(const CameraIntrinsics& intrinsics) {
  common::v1::CameraIntrinsics out;
  out.set_width(static_cast<uint32_t>(intrinsics.width_px));
  out.set_height(static_cast<uint32_t>(intrinsics.height_px));
  out.set_fx_px(intrinsics.fx_px);
  out.set_fy_px(intrinsics.fy_px);
  out.set_cx_px(intrinsics.cx_px);
  out.set_cy_px(intrinsics.cy_px);
  out.set_depth_min_m(intrinsics.depth_min_m);
  out.set_depth_max_m(intrinsics.depth_max_m);
  return out;
}

domain::Se2Pose FromProto(const common::v1::Se2Pose& pose) { return {pose.x_m(), pose.y_m(), pose.yaw_rad()}; }

common::v1::Se2Pose ToProto(const domain::Se2Pose& pose) {
  common::v1::Se2Pose out;
  out.set_frame("world");
  out.set_x_m(pose.x_m);
  out.set_y_m(pose.y_m);
  out.set_yaw_rad(pose.yaw_rad);
  return out;
}

double YawOf(const Eigen::Isometry3d& pose) {
  // For a top-down tool the x axis lies in the table plane; for any rotation the projection of x onto the
  // plane gives the heading.
  const Eigen::Vector3d x_axis = pose.linear().col(0);
  return std::atan2(x_axis.y(), x_axis.x());
}

Eigen::Isometry3d TopDownPose(const Eigen::Vector3d& position_m, double yaw_rad) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  // Rz(yaw) * Rx(pi): tool z points down, tool x heads along yaw.
  out.linear() = (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
  out.translation() = position_m;
  return out;
}

absl::Status ValidateWorkspace(const common::v1::Workspace& w, absl::string_view field) {
  const double values[] = {w.x_min_m(), w.x_max_m(), w.y_min_m(), w.y_max_m(), w.z_min_m(), w.z_max_m()};
  for (double value : values) {
    if (!std::isfinite(value)) {
      return absl::InvalidArgumentError(absl::StrCat(field, ": non-finite bound"));
    }
  }
  if (!(w.x_min_m() < w.x_max_m())) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": x_min_m must be below x_max_m"));
  }
  if (!(w.y_min_m() < w.y_max_m())) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": y_min_m must be below y_max_m"));
  }
  if (!(w.z_min_m() < w.z_max_m())) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": z_min_m must be below z_max_m"));
  }
  return absl::OkStatus();
}

}  // namespace exs2d::geometry
