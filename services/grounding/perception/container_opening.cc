#include "services/grounding/perception/container_opening.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace exs2d::grounding {
namespace {

constexpr double kMinHollowShare = 0.25;  // Of the footprint's pixels.
constexpr int kYawSteps = 180;            // Over an eighth turn: a quarter of a degree.

// World xy of the convex hull of the mask's pixel centres.
std::vector<Eigen::Vector2d> HullInWorld(const cv::Mat& mask, const HeightmapGeometry& geometry) {
  std::vector<cv::Point> points, hull;
  cv::findNonZero(mask, points);
  if (points.empty()) return {};
  if (points.size() >= 3) {
    cv::convexHull(points, hull);
  } else {
    hull = points;
  }
  std::vector<Eigen::Vector2d> out;
  out.reserve(hull.size());
  for (const cv::Point& p : hull) out.push_back(geometry.PixelCenterToWorld(p.y, p.x, 0.0).head<2>());
  return out;
}

// Support distances of `points` from `centre` along +direction and -direction.
std::array<double, 2> Supports(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& centre,
                               double direction_rad) {
  const Eigen::Vector2d u(std::cos(direction_rad), std::sin(direction_rad));
  double high = -std::numeric_limits<double>::infinity(), low = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& p : points) {
    const double projection = u.dot(p - centre);
    high = std::max(high, projection);
    low = std::min(low, projection);
  }
  return {high, -low};
}

}  // namespace

std::optional<ContainerMeasurement> MeasureContainer(const cv::Mat& footprint, const cv::Mat& height,
                                                     const HeightmapGeometry& geometry, double rim_height_m,
                                                     double bottom_m) {
  const cv::Moments moments = cv::moments(footprint, true);
  if (moments.m00 <= 0) return std::nullopt;
  ContainerMeasurement out;
  out.centre_xy_m =
      geometry.PixelCenterToWorld(moments.m01 / moments.m00, moments.m10 / moments.m00, 0.0).head<2>();
  const std::vector<Eigen::Vector2d> outer = HullInWorld(footprint, geometry);

  double best_sum = std::numeric_limits<double>::infinity();
  for (int step = 0; step < kYawSteps; ++step) {
    const double yaw = step * (M_PI / 4) / kYawSteps;
    double sum = 0.0;
    for (int k = 0; k < 4; ++k) {
      const std::array<double, 2> s = Supports(outer, out.centre_xy_m, yaw + k * M_PI / 4);
      sum += s[0] + s[1];
    }
    if (sum < best_sum) best_sum = sum, out.yaw_rad = yaw;
  }
  const double half_pixel = 0.5 * geometry.pixel_size_m();
  std::array<double, 4> outer_half{}, inner_half{};
  for (int k = 0; k < 4; ++k) {
    const std::array<double, 2> s = Supports(outer, out.centre_xy_m, out.yaw_rad + k * M_PI / 4);
    outer_half[k] = std::max(s[0], s[1]) + half_pixel;
  }
  // k = 0, 2: along yaw and across it; k = 1, 3: the diagonals.
  const double hx = outer_half[0], hy = outer_half[2];
  out.size_x_m = 2.0 * hx;
  out.size_y_m = 2.0 * hy;
  const double diagonal = std::max(outer_half[1], outer_half[3]);

  const cv::Mat hollow = footprint & (height < bottom_m + 0.5 * (rim_height_m - bottom_m));
  const int hollow_px = cv::countNonZero(hollow);
  if (hollow_px < kMinHollowShare * cv::countNonZero(footprint)) return out;
  const std::vector<Eigen::Vector2d> inner = HullInWorld(hollow, geometry);
  for (int k = 0; k < 4; ++k) {
    const std::array<double, 2> s = Supports(inner, out.centre_xy_m, out.yaw_rad + k * M_PI / 4);
    inner_half[k] = std::min(s[0], s[1]);
  }
  double thickness = std::max(outer_half[0] - inner_half[0], outer_half[2] - inner_half[2]);
  const double corner_cut = std::clamp(hx + hy - std::sqrt(2.0) * diagonal, 0.0, std::min(hx, hy));
  // The diagonals are walls only where the corners are cut (scene_obstacles' rule); a rectangle's corner is
  // sqrt(2) x the wall thick along them.
  if (corner_cut >= thickness * std::tan(M_PI / 8.0)) {
    thickness = std::max({thickness, outer_half[1] - inner_half[1], outer_half[3] - inner_half[3]});
  }
  if (!(thickness > 0.0 && thickness < std::min(hx, hy))) return out;
  std::vector<float> floor;
  floor.reserve(hollow_px);
  for (int r = 0; r < hollow.rows; ++r) {
    const uint8_t* m = hollow.ptr<uint8_t>(r);
    const float* h = height.ptr<float>(r);
    for (int c = 0; c < hollow.cols; ++c) {
      if (m[c]) floor.push_back(h[c]);
    }
  }
  std::nth_element(floor.begin(), floor.begin() + static_cast<long>(0.9 * (floor.size() - 1)), floor.end());
  const double floor_top = floor[static_cast<size_t>(0.9 * (floor.size() - 1))];
  domain::ContainerOpening opening;
  opening.wall_thickness_m = thickness;
  opening.floor_height_m = std::max(0.0, floor_top - bottom_m);
  opening.corner_cut_m = corner_cut;
  out.opening = opening;
  return out;
}

}  // namespace exs2d::grounding
