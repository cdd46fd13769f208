#include "services/grounding/perception/heightmap.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "absl/strings/str_cat.h"

#include "common/status/status_macros.h"

namespace exs2d::grounding {

absl::StatusOr<Heightmap> ComputeHeightmap(const Observation& observation, const HeightmapGeometry& geometry,
                                           const HeightmapOptions& options) {
  RETURN_IF_ERROR(ValidateObservation(observation));
  const int rows = geometry.rows();
  const int cols = geometry.cols();
  Heightmap map{geometry, cv::Mat(rows, cols, CV_32FC1, cv::Scalar(0.0f)), cv::Mat(rows, cols, CV_8UC3, cv::Scalar(0, 0, 0)),
                cv::Mat(rows, cols, CV_8UC1, cv::Scalar(0))};
  // Highest z per cell so far; -inf marks an empty cell.
  std::vector<float> best(static_cast<size_t>(rows) * cols, -std::numeric_limits<float>::infinity());

  const WorkspaceBounds& b = geometry.bounds();
  const double inv_pixel = 1.0 / geometry.pixel_size_m();
  const double z_low = b.z_min_m - options.floor_tolerance_m;
  const geometry::CameraIntrinsics& k = observation.intrinsics;
  const Eigen::Matrix3d r = observation.camera_in_world.linear();
  const Eigen::Vector3d t = observation.camera_in_world.translation();
  const float min_depth = static_cast<float>(k.depth_min_m);
  const float max_depth = static_cast<float>(k.depth_max_m);

  for (int v = 0; v < observation.depth_m.rows; ++v) {
    const float* depth_row = observation.depth_m.ptr<float>(v);
    const cv::Vec3b* color_row = observation.color_rgb8.ptr<cv::Vec3b>(v);
    const double ray_y = (v - k.cy_px) / k.fy_px;
    // World point = t + d * (R * ray) with ray = ((u - cx)/fx, (v - cy)/fy, 1): the row part is shared.
    const Eigen::Vector3d row_part = r.col(1) * ray_y + r.col(2);
    for (int u = 0; u < observation.depth_m.cols; ++u) {
      const float d = depth_row[u];
      if (!(d >= min_depth && d <= max_depth)) continue;  // Also rejects NaN.
      const double ray_x = (u - k.cx_px) / k.fx_px;
      const Eigen::Vector3d p = t + static_cast<double>(d) * (r.col(0) * ray_x + row_part);
      if (p.x() < b.x_min_m || p.x() >= b.x_max_m || p.y() < b.y_min_m || p.y() >= b.y_max_m ||
          p.z() < z_low || p.z() >= b.z_max_m) {
        continue;
      }
      int col = static_cast<int>((p.x() - b.x_min_m) * inv_pixel);
      int row = static_cast<int>((p.y() - b.y_min_m) * inv_pixel);
      if (col >= cols) col = cols - 1;
      if (row >= rows) row = rows - 1;
      const float z = static_cast<float>(p.z());
      float& cell = best[static_cast<size_t>(row) * cols + col];
      if (z > cell) {
        cell = z;
        map.height.at<float>(row, col) = std::max(0.0f, static_cast<float>(p.z() - b.z_min_m));
        map.color.at<cv::Vec3b>(row, col) = color_row[u];
        map.valid.at<uint8_t>(row, col) = 255;
      }
    }
  }
  return map;
}

absl::StatusOr<Heightmap> CropHeightmap(const Heightmap& heightmap, const cv::Rect& box) {
  const cv::Rect grid(0, 0, heightmap.height.cols, heightmap.height.rows);
  if (box.area() <= 0 || (box & grid) != box) {
    return absl::InvalidArgumentError(absl::StrCat("crop box (", box.x, ", ", box.y, ", ", box.width, "x", box.height,
                                                   ") does not lie inside the ", grid.width, "x", grid.height,
                                                   " heightmap"));
  }
  const HeightmapGeometry& g = heightmap.geometry;
  WorkspaceBounds b = g.bounds();
  b.x_min_m = g.bounds().x_min_m + box.x * g.pixel_size_m();
  b.x_max_m = b.x_min_m + box.width * g.pixel_size_m();
  b.y_min_m = g.bounds().y_min_m + box.y * g.pixel_size_m();
  b.y_max_m = b.y_min_m + box.height * g.pixel_size_m();
  ASSIGN_OR_RETURN(HeightmapGeometry crop, HeightmapGeometry::Create(b, g.pixel_size_m()));
  return Heightmap{crop, heightmap.height(box).clone(), heightmap.color(box).clone(), heightmap.valid(box).clone()};
}

}  // namespace exs2d::grounding
