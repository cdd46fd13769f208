#include "services/grounding/perception/heightmap_geometry.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"

namespace exs2d::grounding {

absl::StatusOr<HeightmapGeometry> HeightmapGeometry::Create(const WorkspaceBounds& bounds, double pixel_size_m) {
  RETURN_IF_ERROR(ValidateWorkspaceBounds(bounds));
  if (!std::isfinite(pixel_size_m) || pixel_size_m <= 0.0) {
    return absl::InvalidArgumentError(absl::StrCat("pixel size must be finite and positive, got ", pixel_size_m));
  }
  const double rows = std::round((bounds.y_max_m - bounds.y_min_m) / pixel_size_m);
  const double cols = std::round((bounds.x_max_m - bounds.x_min_m) / pixel_size_m);
  if (rows < 1 || cols < 1 || rows > 4096 || cols > 4096) {
    return absl::InvalidArgumentError(absl::StrCat("heightmap grid would be ", cols, "x", rows,
                                                   " px; expected 1..4096 per side"));
  }
  return HeightmapGeometry(bounds, pixel_size_m, static_cast<int>(rows), static_cast<int>(cols));
}

Eigen::Vector3d HeightmapGeometry::RavensPixelToWorld(double row, double col, double height_m) const {
  return {bounds_.x_min_m + col * pixel_size_m_, bounds_.y_min_m + row * pixel_size_m_,
          bounds_.z_min_m + height_m};
}

Eigen::Vector3d HeightmapGeometry::PixelCenterToWorld(double row, double col, double height_m) const {
  return {bounds_.x_min_m + (col + 0.5) * pixel_size_m_, bounds_.y_min_m + (row + 0.5) * pixel_size_m_,
          bounds_.z_min_m + height_m};
}

cv::Point HeightmapGeometry::WorldToPixel(double x_m, double y_m) const {
  return {static_cast<int>(std::lround((x_m - bounds_.x_min_m) / pixel_size_m_)),
          static_cast<int>(std::lround((y_m - bounds_.y_min_m) / pixel_size_m_))};
}

cv::Point HeightmapGeometry::WorldToBin(double x_m, double y_m) const {
  return {static_cast<int>(std::floor((x_m - bounds_.x_min_m) / pixel_size_m_)),
          static_cast<int>(std::floor((y_m - bounds_.y_min_m) / pixel_size_m_))};
}

cv::Point2d HeightmapGeometry::WorldToPixelCenter(double x_m, double y_m) const {
  return {(x_m - bounds_.x_min_m) / pixel_size_m_ - 0.5, (y_m - bounds_.y_min_m) / pixel_size_m_ - 0.5};
}

}  // namespace exs2d::grounding
