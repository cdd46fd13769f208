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

// A centred octagon: half-widths hx, hy along its axes and the corners cut by `cut` along each axis (0: a
// rectangle), of area 4 hx hy - 2 cut^2.
struct OctagonOutline {
  double hx = 0.0, hy = 0.0, cut = 0.0;

  // Every side moved outward by `d` (inward when negative): a cut corner's chamfer moves too, which changes
  // the cut by (2 - sqrt 2) d; a rectangle's corners stay square.
  OctagonOutline Offset(double d) const {
    return {hx + d, hy + d, cut > 0.0 ? std::max(0.0, cut + kChamferGrowth * d) : 0.0};
  }
  // The offset whose area is `area`: the root near 0 of 4 (hx + d)(hy + d) - 2 (cut + g d)^2 = area.
  double OffsetToArea(double area) const {
    const double g = cut > 0.0 ? kChamferGrowth : 0.0;
    const double a = 4.0 - 2.0 * g * g, b = 4.0 * (hx + hy) - 4.0 * cut * g;
    const double c = 4.0 * hx * hy - 2.0 * cut * cut - area;
    return (-b + std::sqrt(std::max(0.0, b * b - 4.0 * a * c))) / (2.0 * a);
  }

  static constexpr double kChamferGrowth = 2.0 - M_SQRT2;
};

// Support distances of `points` from `centre`// Support distances of `points` from `centre` along +direction
// and -direction.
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
  // The outline's middle along the flats (yaw and across it), and its half-widths there and along the
  // diagonals between the pixel centres' support lines; corner_cut from those.
  const Eigen::Vector2d along(std::cos(out.yaw_rad), std::sin(out.yaw_rad)), across(-along.y(), along.x());
  const std::array<double, 2> s_along = Supports(outer, out.centre_xy_m, out.yaw_rad);
  const std::array<double, 2> s_across = Supports(outer, out.centre_xy_m, out.yaw_rad + M_PI / 2);
  out.centre_xy_m += 0.5 * (s_along[0] - s_along[1]) * along + 0.5 * (s_across[0] - s_across[1]) * across;
  std::array<double, 4> half{};
  for (int k = 0; k < 4; ++k) {
    const std::array<double, 2> s = Supports(outer, out.centre_xy_m, out.yaw_rad + k * M_PI / 4);
    half[k] = 0.5 * (s[0] + s[1]);
  }
  // k = 0, 2: along yaw and across it; k = 1, 3: the diagonals.
  const double diagonal = std::max(half[1], half[3]);
  const double cut =
      std::clamp(half[0] + half[2] - std::sqrt(2.0) * diagonal, 0.0, std::min(half[0], half[2]));
  // That octagon grown (or shrunk) until its area is the footprint's: the heightmap keeps each bin's highest
  // point, so the extreme pixel of a side lies anywhere within a pixel of it, while the area spreads by well
  // under half a pixel a side on average (the camera's points are 2 mm apart on the table; a bin the rim
  // barely touches often holds none of them).
  const double pixel_area = geometry.pixel_size_m() * geometry.pixel_size_m();
  const OctagonOutline shape{half[0], half[2], cut};
  const OctagonOutline outline = shape.Offset(shape.OffsetToArea(cv::countNonZero(footprint) * pixel_area));
  const double hx = outline.hx, hy = outline.hy;
  out.size_x_m = 2.0 * hx;
  out.size_y_m = 2.0 * hy;

  const cv::Mat hollow = footprint & (height < bottom_m + 0.5 * (rim_height_m - bottom_m));
  const int hollow_px = cv::countNonZero(hollow);
  if (hollow_px < kMinHollowShare * cv::countNonZero(footprint)) return out;
  // The walls: the outline shrunk until its area is the hollow's (its convex hull, so what stands in the
  // bowl does not count as wall). Taking each side's extreme pixels, outside and in, read 6 mm walls as
  // 13 mm.
  std::vector<cv::Point> hollow_pixels, hollow_hull;
  cv::findNonZero(hollow, hollow_pixels);
  cv::convexHull(hollow_pixels, hollow_hull);
  const cv::Rect around = cv::boundingRect(hollow_hull);
  int inside_px = 0;  // Pixels whose centre lies in the hull (on its edge too), as the hollow's own pixels.
  for (int r = around.y; r < around.y + around.height; ++r) {
    for (int c = around.x; c < around.x + around.width; ++c) {
      inside_px += cv::pointPolygonTest(hollow_hull, cv::Point2f(c, r), false) >= 0 ? 1 : 0;
    }
  }
  const double thickness = -outline.OffsetToArea(inside_px * pixel_area);
  const double corner_cut = outline.cut;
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
