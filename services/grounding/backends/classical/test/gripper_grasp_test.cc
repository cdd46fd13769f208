// GripperGraspPlanner on synthetic footprints (pixel grids of known shapes): the closing line across the
// narrow side, the tool centre between the contacts, both open fingers clear of the neighbours, and bad
// geometry refused naming its field.
#include "services/grounding/backends/classical/gripper_grasp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

namespace exs2d::grounding {
namespace {

constexpr double kPixelM = 0.003125;

// Pixel centres (kPixelM grid) inside `inside(x, y)` (shape frame), placed at `center` turned by `yaw`.
std::vector<Eigen::Vector2d> Footprint(const std::function<bool(double, double)>& inside,
                                       const Eigen::Vector2d& center, double yaw) {
  std::vector<Eigen::Vector2d> points;
  for (double x = -0.05; x <= 0.05; x += kPixelM) {
    for (double y = -0.05; y <= 0.05; y += kPixelM) {
      if (!inside(x, y)) continue;
      points.push_back(center + Eigen::Vector2d(std::cos(yaw) * x - std::sin(yaw) * y,
                                                std::sin(yaw) * x + std::cos(yaw) * y));
    }
  }
  return points;
}

// Contact extents of `points` along the grasp's closing line, within the pad's band: (min, max) along u.
std::pair<double, double> Contacts(const std::vector<Eigen::Vector2d>& points, const GripperGrasp& grasp,
                                   double pad_width_m) {
  const Eigen::Vector2d u(std::cos(grasp.yaw_rad), std::sin(grasp.yaw_rad));
  const Eigen::Vector2d v(-u.y(), u.x());
  double lo = 1e9, hi = -1e9;
  for (const Eigen::Vector2d& p : points) {
    if (std::abs((p - grasp.center_m).dot(v)) > 0.5 * pad_width_m) continue;
    lo = std::min(lo, (p - grasp.center_m).dot(u));
    hi = std::max(hi, (p - grasp.center_m).dot(u));
  }
  return {lo, hi};
}

double AngleModHalfTurn(double a) {
  a = std::fmod(a, M_PI);
  return a < 0 ? a + M_PI : a;
}

GripperGraspPlanner Planner() {
  auto planner = GripperGraspPlanner::Create(GripperGeometry{});
  EXPECT_TRUE(planner.ok()) << planner.status();
  return *planner;
}

TEST(GripperGraspTest, ARectangleIsClosedAcrossItsNarrowSideAtItsCentre) {
  const GripperGraspPlanner planner = Planner();
  const Eigen::Vector2d center(0.3, -0.1);
  const double yaw = 30.0 * M_PI / 180;  // Its 3 cm side along yaw + 90°.
  const auto points =
      Footprint([](double x, double y) { return std::abs(x) < 0.03 && std::abs(y) < 0.015; }, center, yaw);
  const std::vector<GripperGrasp> grasps = planner.Candidates(points, kPixelM, 0.01, {});
  ASSERT_FALSE(grasps.empty());
  const GripperGrasp& best = grasps.front();
  EXPECT_NEAR(AngleModHalfTurn(best.yaw_rad), AngleModHalfTurn(yaw + M_PI / 2), 3.0 * M_PI / 180);
  EXPECT_NEAR(best.width_m, 0.03, 2 * kPixelM);
  EXPECT_NEAR(best.across_m, 0.06, 2 * kPixelM);
  EXPECT_LT((best.center_m - center).norm(), 2 * kPixelM);
}

TEST(GripperGraspTest, AnObjectWiderThanTheStrokeEveryWayHasNoGrasp) {
  const GripperGraspPlanner planner = Planner();
  const auto points =
      Footprint([](double x, double y) { return std::hypot(x, y) < 0.04; }, Eigen::Vector2d(0.3, 0.0), 0.0);
  EXPECT_TRUE(planner.Candidates(points, kPixelM, 0.01, {}).empty());
}

// A U (the kit piece: two 15 mm arms 60 mm apart on a 15 mm base): the tool goes between the contacts, which
// is empty space here, so the piece is not pushed sideways when the fingers close.
TEST(GripperGraspTest, TheToolCentreIsMidwayBetweenTheContactsOfAU) {
  const GripperGraspPlanner planner = Planner();
  auto u_shape = [](double x, double y) {
    const bool arm = std::abs(std::abs(x) - 0.0225) <= 0.0075 && std::abs(y) <= 0.03;
    const bool base = std::abs(x) <= 0.03 && y >= -0.03 && y <= -0.015;
    return arm || base;
  };
  const auto points = Footprint(u_shape, Eigen::Vector2d(0.25, 0.1), 0.4);
  const std::vector<GripperGrasp> grasps = planner.Candidates(points, kPixelM, 0.01, {});
  ASSERT_FALSE(grasps.empty());
  for (size_t i = 0; i < std::min<size_t>(grasps.size(), 10); ++i) {
    const auto [lo, hi] = Contacts(points, grasps[i], GripperGeometry{}.finger_width_m);
    EXPECT_NEAR(lo + hi, 0.0, 1e-9 + kPixelM) << "grasp " << i;
    EXPECT_LE(hi - lo + kPixelM, GripperGeometry{}.stroke_m - 2 * GripperGeometry{}.contact_margin_m) << i;
  }
  // Near the middle: within 1.5 cm of the footprint's centroid.
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  EXPECT_LT((grasps.front().center_m - centroid).norm(), 0.015);
}

TEST(GripperGraspTest, TheFingersKeepClearOfANeighbourBesideTheNarrowSide) {
  const GripperGraspPlanner planner = Planner();
  const Eigen::Vector2d center(0.3, 0.0);
  // A 4 x 2 cm bar along x: closed across y by default.
  const auto points =
      Footprint([](double x, double y) { return std::abs(x) < 0.02 && std::abs(y) < 0.01; }, center, 0.0);
  const std::vector<GripperGrasp> free = planner.Candidates(points, kPixelM, 0.01, {});
  ASSERT_FALSE(free.empty());
  EXPECT_NEAR(AngleModHalfTurn(free.front().yaw_rad), M_PI / 2, 3.0 * M_PI / 180);
  // A tall block 4.5 cm beside it in +y, where a finger closing across y would come down.
  GraspObstacle block;
  block.center_m = center + Eigen::Vector2d(0.0, 0.06);
  block.size_m = Eigen::Vector2d(0.04, 0.04);
  block.top_m = 0.04;
  const std::vector<GripperGrasp> blocked = planner.Candidates(points, kPixelM, 0.01, {block});
  ASSERT_FALSE(blocked.empty());
  for (const GripperGrasp& g : blocked) {
    EXPECT_GE(planner.FingerClearance(g.center_m, g.yaw_rad, 0.01, {block}), GripperGeometry{}.clearance_m);
  }
  // A finger across y would overlap it; the best remaining grasp closes across x (4 cm, still in the stroke).
  EXPECT_LT(planner.FingerClearance(free.front().center_m, free.front().yaw_rad, 0.01, {block}), 0.0);
  const double yaw = AngleModHalfTurn(blocked.front().yaw_rad);
  EXPECT_LT(std::min(yaw, M_PI - yaw), 3.0 * M_PI / 180);
  // The same block lower than the finger tips (a flat zone, a kit plate) is passed over.
  block.top_m = 0.005;
  const std::vector<GripperGrasp> low = planner.Candidates(points, kPixelM, 0.01, {block});
  ASSERT_FALSE(low.empty());
  EXPECT_NEAR(AngleModHalfTurn(low.front().yaw_rad), M_PI / 2, 3.0 * M_PI / 180);
}

TEST(GripperGraspTest, FingerClearanceIsTheGapToTheNearestBox) {
  const GripperGraspPlanner planner = Planner();
  // Fingers at yaw 0 span x in +-[0.035, 0.043] and y in [-0.01, 0.01] around the origin.
  GraspObstacle box;
  box.center_m = Eigen::Vector2d(0.043 + 0.01 + 0.02, 0.0);  // 1 cm beyond the outer face of the +x finger.
  box.size_m = Eigen::Vector2d(0.04, 0.04);
  box.top_m = 0.05;
  EXPECT_NEAR(planner.FingerClearance(Eigen::Vector2d::Zero(), 0.0, 0.0, {box}), 0.01, 1e-9);
  box.center_m.x() -= 0.015;  // Now 5 mm into it.
  EXPECT_NEAR(planner.FingerClearance(Eigen::Vector2d::Zero(), 0.0, 0.0, {box}), -0.005, 1e-9);
}

TEST(GripperGraspTest, BadGeometryIsRefusedNamingTheField) {
  GripperGeometry geometry;
  geometry.stroke_m = 0.0;
  auto planner = GripperGraspPlanner::Create(geometry);
  ASSERT_FALSE(planner.ok());
  EXPECT_EQ(planner.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(planner.status().message().find("gripper.stroke_m"), std::string::npos) << planner.status();
  geometry = GripperGeometry{};
  geometry.finger_width_m = std::nan("");
  planner = GripperGraspPlanner::Create(geometry);
  ASSERT_FALSE(planner.ok());
  EXPECT_NE(planner.status().message().find("gripper.finger_width_m"), std::string::npos) << planner.status();
}

}  // namespace
}  // namespace exs2d::grounding
