// MeasureContainer: a bowl's outline, wall thickness, chamfer and floor from a heightmap rendered from known
// shapes, and no opening for what is not hollow.
#include "services/grounding/perception/container_opening.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace exs2d::grounding {
namespace {

struct Rendered {
  cv::Mat footprint, height;
};

// The Ravens workspace at 3.125 mm: each pixel centre is in the footprint when `outside_in` says 1 (wall) or
// 2 (hollow); walls at `rim_m`, the hollow at `floor_m`.
Rendered Render(const HeightmapGeometry& geometry,
                const std::function<int(const Eigen::Vector2d&)>& outside_in, double rim_m, double floor_m) {
  Rendered out;
  out.footprint = cv::Mat(geometry.rows(), geometry.cols(), CV_8UC1, cv::Scalar(0));
  out.height = cv::Mat(geometry.rows(), geometry.cols(), CV_32FC1, cv::Scalar(0.0f));
  for (int r = 0; r < geometry.rows(); ++r) {
    for (int c = 0; c < geometry.cols(); ++c) {
      const int where = outside_in(geometry.PixelCenterToWorld(r, c, 0.0).head<2>());
      if (where == 0) continue;
      out.footprint.at<uint8_t>(r, c) = 255;
      out.height.at<float>(r, c) = static_cast<float>(where == 1 ? rim_m : floor_m);
    }
  }
  return out;
}

// Inside the octagon of apothem `apothem` centred at `centre` with flats at yaw.
bool InOctagon(const Eigen::Vector2d& p, const Eigen::Vector2d& centre, double yaw, double apothem) {
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d u(std::cos(yaw + k * M_PI / 4), std::sin(yaw + k * M_PI / 4));
    if (std::abs(u.dot(p - centre)) > apothem) return false;
  }
  return true;
}

HeightmapGeometry Geometry() {
  WorkspaceBounds bounds{0.14, 0.49, -0.45, 0.45, 0.0, 0.28};
  return *HeightmapGeometry::Create(bounds);
}

// The sim's bowl: 0.12 m across the flats, 6 mm walls 3.5 cm high, a 3 mm floor, turned 20 degrees.
TEST(ContainerOpeningTest, AnOctagonalBowlIsMeasuredToAPixel) {
  const HeightmapGeometry geometry = Geometry();
  const Eigen::Vector2d centre(0.31, 0.12);
  const double yaw = 20.0 * M_PI / 180.0;
  const Rendered bowl = Render(
      geometry,
      [&](const Eigen::Vector2d& p) {
        return InOctagon(p, centre, yaw, 0.054) ? 2 : InOctagon(p, centre, yaw, 0.06) ? 1 : 0;
      },
      0.035, 0.003);
  const std::optional<ContainerMeasurement> m =
      MeasureContainer(bowl.footprint, bowl.height, geometry, 0.035, 0.0);
  ASSERT_TRUE(m.has_value());
  const double pixel = geometry.pixel_size_m();
  EXPECT_LT((m->centre_xy_m - centre).norm(), 0.5 * pixel);
  // The flats' yaw modulo an eighth turn: 20 degrees.
  EXPECT_NEAR(m->yaw_rad, yaw, 1.0 * M_PI / 180.0);
  // The areas match (each pixel in or out by its centre here): the outline within a third of a pixel a side,
  // the walls within a millimetre (the extreme pixels' rule it replaced allowed a pixel and a half).
  EXPECT_NEAR(m->size_x_m, 0.12, 0.67 * pixel);
  EXPECT_NEAR(m->size_y_m, 0.12, 0.67 * pixel);
  ASSERT_TRUE(m->opening.has_value());
  EXPECT_NEAR(m->opening->wall_thickness_m, 0.006, 0.001);
  EXPECT_NEAR(m->opening->floor_height_m, 0.003, 1e-6);
  EXPECT_NEAR(m->opening->corner_cut_m, 0.06 * (1.0 - std::tan(M_PI / 8.0)), 1.5 * pixel);
}

// A block standing in the bowl is not wall: the hollow's convex hull is the inside, block and all.
TEST(ContainerOpeningTest, ABlockInTheBowlLeavesTheWallsAsTheyAre) {
  const HeightmapGeometry geometry = Geometry();
  const Eigen::Vector2d centre(0.31, 0.12);
  const Rendered bowl = Render(
      geometry,
      [&](const Eigen::Vector2d& p) {
        const Eigen::Vector2d block = p - centre - Eigen::Vector2d(0.015, -0.01);
        if (std::abs(block.x()) <= 0.02 && std::abs(block.y()) <= 0.02) return 1;  // As tall as the rim.
        return InOctagon(p, centre, 0.0, 0.054) ? 2 : InOctagon(p, centre, 0.0, 0.06) ? 1 : 0;
      },
      0.035, 0.003);
  const std::optional<ContainerMeasurement> m =
      MeasureContainer(bowl.footprint, bowl.height, geometry, 0.035, 0.0);
  ASSERT_TRUE(m.has_value());
  ASSERT_TRUE(m->opening.has_value());
  EXPECT_NEAR(m->opening->wall_thickness_m, 0.006, 0.001);
}

TEST(ContainerOpeningTest, ARectangularTrayHasNoCornerCut) {
  const HeightmapGeometry geometry = Geometry();
  const Eigen::Vector2d centre(0.30, -0.20);
  const auto in_rect = [&](const Eigen::Vector2d& p, double hx, double hy) {
    return std::abs(p.x() - centre.x()) <= hx && std::abs(p.y() - centre.y()) <= hy;
  };
  const Rendered tray = Render(
      geometry,
      [&](const Eigen::Vector2d& p) {
        return in_rect(p, 0.072, 0.047) ? 2 : in_rect(p, 0.08, 0.055) ? 1 : 0;
      },
      0.03, 0.0);
  const std::optional<ContainerMeasurement> m =
      MeasureContainer(tray.footprint, tray.height, geometry, 0.03, 0.0);
  ASSERT_TRUE(m.has_value());
  const double pixel = geometry.pixel_size_m();
  // Its sides along the world axes: yaw 0 (or a quarter turn, which swaps the sizes).
  EXPECT_NEAR(std::remainder(m->yaw_rad, M_PI / 2), 0.0, 1e-9);
  EXPECT_NEAR(std::max(m->size_x_m, m->size_y_m), 0.16, 1.5 * pixel);
  EXPECT_NEAR(std::min(m->size_x_m, m->size_y_m), 0.11, 1.5 * pixel);
  ASSERT_TRUE(m->opening.has_value());
  EXPECT_NEAR(m->opening->corner_cut_m, 0.0, 1.5 * pixel);
  EXPECT_NEAR(m->opening->wall_thickness_m, 0.008, 0.001);
  EXPECT_NEAR(m->opening->floor_height_m, 0.0, 1e-9);
}

// A lid or a solid puck: nothing lower than half its height inside it, so no opening (the planners keep the
// solid box); an empty footprint is nothing at all.
TEST(ContainerOpeningTest, ASolidOutlineHasNoOpening) {
  const HeightmapGeometry geometry = Geometry();
  const Eigen::Vector2d centre(0.30, 0.0);
  const Rendered solid = Render(
      geometry, [&](const Eigen::Vector2d& p) { return InOctagon(p, centre, 0.0, 0.06) ? 1 : 0; }, 0.035,
      0.0);
  const std::optional<ContainerMeasurement> m =
      MeasureContainer(solid.footprint, solid.height, geometry, 0.035, 0.0);
  ASSERT_TRUE(m.has_value());
  EXPECT_FALSE(m->opening.has_value());
  EXPECT_NEAR(m->size_x_m, 0.12, 1.5 * geometry.pixel_size_m());
  EXPECT_FALSE(
      MeasureContainer(cv::Mat::zeros(solid.footprint.size(), CV_8UC1), solid.height, geometry, 0.035, 0.0)
          .has_value());
}

}  // namespace
}  // namespace exs2d::grounding
