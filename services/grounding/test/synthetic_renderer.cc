#include "services/grounding/test/synthetic_renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace exs2d::grounding::testing {
namespace {

struct PreparedBox {
  Eigen::Matrix3d box_from_world;
  Eigen::Vector3d center;
  Eigen::Vector3d half;
  cv::Vec3b top_rgb;
  cv::Vec3b side_rgb;
  cv::Rect pixels;  // Image region the box can cover.
};

cv::Vec3b Scale(const cv::Vec3b& c, double f) {
  return {cv::saturate_cast<uint8_t>(c[0] * f), cv::saturate_cast<uint8_t>(c[1] * f),
          cv::saturate_cast<uint8_t>(c[2] * f)};
}

}  // namespace

CameraSetup DefaultCellCamera() {
  CameraSetup camera;
  Eigen::Matrix3d r;
  // Columns are the camera axes in the world: x_cam = -y_world, y_cam = -x_world, z_cam = -z_world.
  r << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  camera.camera_in_world.linear() = r;
  camera.camera_in_world.translation() = Eigen::Vector3d(0.315, 0.0, 0.90);
  return camera;
}

WorkspaceBounds DefaultCellWorkspace() { return {0.14, 0.49, -0.45, 0.45, 0.0, 0.28}; }

Observation RenderScene(const std::vector<RenderBox>& boxes, const CameraSetup& camera,
                        const RenderOptions& options) {
  const geometry::CameraIntrinsics& k = camera.intrinsics;
  Observation obs;
  obs.intrinsics = k;
  obs.camera_in_world = camera.camera_in_world;
  obs.color_rgb8 = cv::Mat(k.height_px, k.width_px, CV_8UC3);
  obs.depth_m = cv::Mat(k.height_px, k.width_px, CV_32FC1);
  const Eigen::Matrix3d r = camera.camera_in_world.linear();
  const Eigen::Vector3d origin = camera.camera_in_world.translation();
  const Eigen::Isometry3d camera_from_world = camera.camera_in_world.inverse();

  std::vector<PreparedBox> prepared;
  for (const RenderBox& b : boxes) {
    PreparedBox p;
    p.box_from_world = Eigen::AngleAxisd(-b.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    p.center = b.center_m;
    p.half = 0.5 * b.size_m;
    p.top_rgb = b.rgb;
    p.side_rgb = Scale(b.rgb, options.side_shade);
    double u0 = 1e9, u1 = -1e9, v0 = 1e9, v1 = -1e9;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d corner_box((i & 1 ? 1 : -1) * p.half.x(), (i & 2 ? 1 : -1) * p.half.y(),
                                       (i & 4 ? 1 : -1) * p.half.z());
      const Eigen::Vector3d corner = p.center + p.box_from_world.transpose() * corner_box;
      const Eigen::Vector3d c = camera_from_world * corner;
      if (c.z() <= 1e-6) continue;
      const double u = k.fx_px * c.x() / c.z() + k.cx_px, v = k.fy_px * c.y() / c.z() + k.cy_px;
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    const int iu0 = std::max(0, static_cast<int>(std::floor(u0)) - 1);
    const int iv0 = std::max(0, static_cast<int>(std::floor(v0)) - 1);
    const int iu1 = std::min(k.width_px - 1, static_cast<int>(std::ceil(u1)) + 1);
    const int iv1 = std::min(k.height_px - 1, static_cast<int>(std::ceil(v1)) + 1);
    if (iu1 < iu0 || iv1 < iv0) continue;
    p.pixels = cv::Rect(iu0, iv0, iu1 - iu0 + 1, iv1 - iv0 + 1);
    prepared.push_back(p);
  }

  // Table first, then boxes keep the nearest hit.
  for (int v = 0; v < k.height_px; ++v) {
    for (int u = 0; u < k.width_px; ++u) {
      const Eigen::Vector3d dir = r * Eigen::Vector3d((u - k.cx_px) / k.fx_px, (v - k.cy_px) / k.fy_px, 1.0);
      float depth = std::numeric_limits<float>::infinity();
      cv::Vec3b rgb(0, 0, 0);
      if (dir.z() < -1e-9) {
        depth = static_cast<float>(-origin.z() / dir.z());
        rgb = options.table_rgb;
      }
      obs.depth_m.at<float>(v, u) = depth;
      obs.color_rgb8.at<cv::Vec3b>(v, u) = rgb;
    }
  }
  for (const PreparedBox& p : prepared) {
    const Eigen::Vector3d o = p.box_from_world * (origin - p.center);
    for (int v = p.pixels.y; v < p.pixels.y + p.pixels.height; ++v) {
      for (int u = p.pixels.x; u < p.pixels.x + p.pixels.width; ++u) {
        // Ray parameter t is the optical-axis depth because the camera-frame ray has z = 1.
        const Eigen::Vector3d d =
            p.box_from_world * (r * Eigen::Vector3d((u - k.cx_px) / k.fx_px, (v - k.cy_px) / k.fy_px, 1.0));
        double t_near = -std::numeric_limits<double>::infinity();
        double t_far = std::numeric_limits<double>::infinity();
        int axis = -1;
        bool miss = false;
        for (int a = 0; a < 3 && !miss; ++a) {
          if (std::abs(d[a]) < 1e-12) {
            if (std::abs(o[a]) > p.half[a]) miss = true;
            continue;
          }
          double t0 = (-p.half[a] - o[a]) / d[a];
          double t1 = (p.half[a] - o[a]) / d[a];
          if (t0 > t1) std::swap(t0, t1);
          if (t0 > t_near) t_near = t0, axis = a;
          t_far = std::min(t_far, t1);
          if (t_near > t_far) miss = true;
        }
        if (miss || t_near <= 0.0) continue;
        float& depth = obs.depth_m.at<float>(v, u);
        if (t_near < depth) {
          depth = static_cast<float>(t_near);
          obs.color_rgb8.at<cv::Vec3b>(v, u) = axis == 2 ? p.top_rgb : p.side_rgb;
        }
      }
    }
  }

  std::mt19937 rng(options.seed);
  if (options.color_noise_sigma > 0.0 || options.depth_noise_sigma_m > 0.0) {
    std::normal_distribution<double> color_noise(0.0, std::max(options.color_noise_sigma, 1e-12));
    std::normal_distribution<double> depth_noise(0.0, std::max(options.depth_noise_sigma_m, 1e-12));
    for (int v = 0; v < k.height_px; ++v) {
      for (int u = 0; u < k.width_px; ++u) {
        if (options.color_noise_sigma > 0.0) {
          cv::Vec3b& c = obs.color_rgb8.at<cv::Vec3b>(v, u);
          for (int ch = 0; ch < 3; ++ch) c[ch] = cv::saturate_cast<uint8_t>(c[ch] + color_noise(rng));
        }
        if (options.depth_noise_sigma_m > 0.0)
          obs.depth_m.at<float>(v, u) += static_cast<float>(depth_noise(rng));
      }
    }
  }
  if (options.dropped_depth_fraction > 0.0) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const float kinds[3] = {0.0f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()};
    int next = 0;
    for (int v = 0; v < k.height_px; ++v) {
      for (int u = 0; u < k.width_px; ++u) {
        if (unit(rng) < options.dropped_depth_fraction) obs.depth_m.at<float>(v, u) = kinds[next++ % 3];
      }
    }
  }
  return obs;
}

}  // namespace exs2d::grounding::testing
