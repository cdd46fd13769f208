#include "services/arm_gateway/camera/depth_registration.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"

namespace exs2d::arm_gateway::camera {
namespace {

absl::Status CheckPinhole(const geometry::CameraIntrinsics& k, absl::string_view name) {
  if (k.width_px <= 0 || k.height_px <= 0) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": width_px and height_px must be > 0"));
  }
  if (!(k.fx_px > 0.0) || !(k.fy_px > 0.0)) {
    return absl::InvalidArgumentError(absl::StrCat(name, ": fx_px and fy_px must be > 0"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<DepthRegistration> DepthRegistration::Create(const geometry::CameraIntrinsics& depth,
                                                            const geometry::CameraIntrinsics& color,
                                                            const Eigen::Isometry3d& depth_in_color,
                                                            double depth_scale_m) {
  if (absl::Status s = CheckPinhole(depth, "depth_intrinsics"); !s.ok()) return s;
  if (absl::Status s = CheckPinhole(color, "color intrinsics"); !s.ok()) return s;
  if (!(depth_scale_m > 0.0)) return absl::InvalidArgumentError("depth_scale_m: must be > 0");
  return DepthRegistration(depth, color, depth_in_color, depth_scale_m);
}

absl::StatusOr<cv::Mat> DepthRegistration::Register(const cv::Mat& depth_raw) const {
  if (depth_raw.type() != CV_16UC1 || depth_raw.cols != depth_.width_px || depth_raw.rows != depth_.height_px) {
    return absl::DataLossError(absl::StrCat("depth frame is ", depth_raw.cols, "x", depth_raw.rows, " type ",
                                            depth_raw.type(), ", expected ", depth_.width_px, "x",
                                            depth_.height_px, " CV_16UC1 (Z16)"));
  }
  cv::Mat out(color_.height_px, color_.width_px, CV_32FC1, cv::Scalar(0.0f));
  const Eigen::Matrix3d rotation = depth_in_color_.linear();
  const Eigen::Vector3d translation = depth_in_color_.translation();
  for (int v = 0; v < depth_raw.rows; ++v) {
    const uint16_t* row = depth_raw.ptr<uint16_t>(v);
    for (int u = 0; u < depth_raw.cols; ++u) {
      if (row[u] == 0) continue;
      const double z = row[u] * depth_scale_m_;
      // The pixel's two opposite corners, projected: their box in the colour image is the pixel's footprint.
      double u_min = 1e18, u_max = -1e18, v_min = 1e18, v_max = -1e18, z_color = 0.0;
      bool behind = false;
      for (int corner = 0; corner < 2; ++corner) {
        const double du = u + (corner == 0 ? -0.5 : 0.5);
        const double dv = v + (corner == 0 ? -0.5 : 0.5);
        const Eigen::Vector3d p_depth((du - depth_.cx_px) / depth_.fx_px * z, (dv - depth_.cy_px) / depth_.fy_px * z,
                                      z);
        const Eigen::Vector3d p = rotation * p_depth + translation;
        if (p.z() <= 0.0) {
          behind = true;
          break;
        }
        const double pu = color_.fx_px * p.x() / p.z() + color_.cx_px;
        const double pv = color_.fy_px * p.y() / p.z() + color_.cy_px;
        u_min = std::min(u_min, pu);
        u_max = std::max(u_max, pu);
        v_min = std::min(v_min, pv);
        v_max = std::max(v_max, pv);
        z_color += 0.5 * p.z();
      }
      if (behind) continue;
      // Colour pixel centres inside the footprint, edges included (at least the nearest one): touching footprints
      // overlap on their shared edge, so rounding never leaves a hole between neighbours.
      int u0 = static_cast<int>(std::ceil(u_min - 1e-6)), u1 = static_cast<int>(std::floor(u_max + 1e-6));
      int v0 = static_cast<int>(std::ceil(v_min - 1e-6)), v1 = static_cast<int>(std::floor(v_max + 1e-6));
      if (u1 < u0) u0 = u1 = static_cast<int>(std::lround(0.5 * (u_min + u_max)));
      if (v1 < v0) v0 = v1 = static_cast<int>(std::lround(0.5 * (v_min + v_max)));
      u0 = std::max(u0, 0);
      v0 = std::max(v0, 0);
      u1 = std::min(u1, color_.width_px - 1);
      v1 = std::min(v1, color_.height_px - 1);
      const float zf = static_cast<float>(z_color);
      for (int cv_row = v0; cv_row <= v1; ++cv_row) {
        float* out_row = out.ptr<float>(cv_row);
        for (int cu = u0; cu <= u1; ++cu) {
          if (out_row[cu] == 0.0f || zf < out_row[cu]) out_row[cu] = zf;
        }
      }
    }
  }
  return out;
}

}  // namespace exs2d::arm_gateway::camera
