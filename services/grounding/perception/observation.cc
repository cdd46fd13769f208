#include "services/grounding/perception/observation.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace exs2d::grounding {
namespace {

bool Finite(double v) { return std::isfinite(v); }

}  // namespace

absl::Status ValidateObservation(const Observation& observation) {
  const cv::Mat& color = observation.color_rgb8;
  const cv::Mat& depth = observation.depth_m;
  if (color.empty()) return absl::InvalidArgumentError("observation.color is empty");
  if (depth.empty()) return absl::InvalidArgumentError("observation.depth is empty");
  if (color.type() != CV_8UC3) {
    return absl::InvalidArgumentError(
        absl::StrCat("observation.color must be CV_8UC3 (RGB8), got type ", color.type()));
  }
  if (depth.type() != CV_32FC1) {
    return absl::InvalidArgumentError(
        absl::StrCat("observation.depth must be CV_32FC1 (meters), got type ", depth.type()));
  }
  if (color.size() != depth.size()) {
    return absl::InvalidArgumentError(absl::StrCat("observation.color is ", color.cols, "x", color.rows,
                                                   " but observation.depth is ", depth.cols, "x", depth.rows));
  }
  const geometry::CameraIntrinsics& k = observation.intrinsics;
  if (k.width_px != color.cols || k.height_px != color.rows) {
    return absl::InvalidArgumentError(absl::StrCat("observation.intrinsics size ", k.width_px, "x",
                                                   k.height_px, " differs from the ", color.cols, "x",
                                                   color.rows, " images"));
  }
  if (!Finite(k.fx_px) || !Finite(k.fy_px) || k.fx_px <= 0.0 || k.fy_px <= 0.0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "observation.intrinsics fx/fy must be finite and positive, got ", k.fx_px, ", ", k.fy_px));
  }
  if (!Finite(k.cx_px) || !Finite(k.cy_px) || k.cx_px < 0.0 || k.cy_px < 0.0 || k.cx_px > color.cols ||
      k.cy_px > color.rows) {
    return absl::InvalidArgumentError(absl::StrCat("observation.intrinsics cx/cy must lie on the ",
                                                   color.cols, "x", color.rows, " image, got ", k.cx_px, ", ",
                                                   k.cy_px));
  }
  const Eigen::Matrix3d rotation = observation.camera_in_world.linear();
  const Eigen::Vector3d translation = observation.camera_in_world.translation();
  if (!rotation.allFinite() || !translation.allFinite()) {
    return absl::InvalidArgumentError("observation.camera_in_world has non-finite entries");
  }
  const double orthonormal_error = (rotation.transpose() * rotation - Eigen::Matrix3d::Identity()).norm();
  if (orthonormal_error > 1e-3 || std::abs(rotation.determinant() - 1.0) > 1e-3) {
    return absl::InvalidArgumentError(absl::StrCat(
        "observation.camera_in_world rotation is not a proper rotation (|R^T R - I| = ", orthonormal_error,
        ", det = ", rotation.determinant(), "); is the quaternion unit-norm?"));
  }
  if (!Finite(k.depth_min_m) || !Finite(k.depth_max_m) || k.depth_min_m <= 0.0 ||
      k.depth_max_m <= k.depth_min_m) {
    return absl::InvalidArgumentError(
        absl::StrCat("observation depth range must satisfy 0 < min < max, got [", k.depth_min_m, ", ",
                     k.depth_max_m, "]"));
  }
  return absl::OkStatus();
}

absl::Status ValidateWorkspaceBounds(const WorkspaceBounds& b) {
  const double values[] = {b.x_min_m, b.x_max_m, b.y_min_m, b.y_max_m, b.z_min_m, b.z_max_m};
  for (double v : values) {
    if (!Finite(v)) return absl::InvalidArgumentError("workspace bounds must be finite");
  }
  if (b.x_min_m >= b.x_max_m) return absl::InvalidArgumentError("workspace bounds need x_min < x_max");
  if (b.y_min_m >= b.y_max_m) return absl::InvalidArgumentError("workspace bounds need y_min < y_max");
  if (b.z_min_m >= b.z_max_m) return absl::InvalidArgumentError("workspace bounds need z_min < z_max");
  return absl::OkStatus();
}

absl::StatusOr<Eigen::Isometry3d> PoseFromPositionQuaternion(const Eigen::Vector3d& position_m, double qw,
                                                             double qx, double qy, double qz) {
  if (!position_m.allFinite()) return absl::InvalidArgumentError("pose position must be finite");
  Eigen::Quaterniond q(qw, qx, qy, qz);
  if (!q.coeffs().allFinite()) return absl::InvalidArgumentError("pose quaternion must be finite");
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > 1e-3) {
    return absl::InvalidArgumentError(absl::StrCat("pose quaternion (w, x, y, z) = (", qw, ", ", qx, ", ", qy, ", ",
                                                   qz, ") is not unit-norm (norm ", norm, ")"));
  }
  q.normalize();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = q.toRotationMatrix();
  pose.translation() = position_m;
  return pose;
}

absl::StatusOr<Observation> ObservationFromDecoded(Observation decoded, absl::string_view field) {
  // Observations that carry no depth range accept every finite positive depth.
  constexpr double kNoMinDepthM = 1e-6;
  constexpr double kNoMaxDepthM = 1e6;
  if (!(decoded.intrinsics.depth_min_m > 0)) decoded.intrinsics.depth_min_m = kNoMinDepthM;
  if (!(decoded.intrinsics.depth_max_m > 0)) decoded.intrinsics.depth_max_m = kNoMaxDepthM;
  if (absl::Status valid = ValidateObservation(decoded); !valid.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": ", valid.message()));
  }
  return decoded;
}

}  // namespace exs2d::grounding
