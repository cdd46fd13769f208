// ObstaclesFromScene: which scene objects become collision boxes, and where.
#include "common/cell/scene_obstacles.h"

#include <cmath>
#include <set>
#include <string>

#include "gtest/gtest.h"

namespace exs2d::cell {
namespace {

domain::SceneObject Object(const std::string& id, domain::ObjectCategory category, double size_z_m) {
  domain::SceneObject object;
  object.id = id;
  object.category = category;
  object.pose = {0.3, -0.1, M_PI / 2};
  object.top_height_m = 0.05;
  object.size_x_m = 0.06;
  object.size_y_m = 0.02;
  object.size_z_m = size_z_m;
  return object;
}

TEST(SceneObstaclesTest, EveryBodyIsABoxAtItsPoseFromItsTopDown) {
  domain::SceneDescription scene;
  scene.objects = {Object("block_red_0", domain::ObjectCategory::kBlock, 0.04)};
  const std::vector<robot::BoxObstacle> boxes = ObstaclesFromScene(scene);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].name, "block_red_0");
  EXPECT_NEAR(boxes[0].pose_in_world.translation().x(), 0.3, 1e-12);
  EXPECT_NEAR(boxes[0].pose_in_world.translation().y(), -0.1, 1e-12);
  EXPECT_NEAR(boxes[0].pose_in_world.translation().z(), 0.03, 1e-12);  // Top 0.05, 0.04 high.
  // Yawed a quarter turn: the box's own x lies along world y.
  EXPECT_NEAR((boxes[0].pose_in_world.rotation() * Eigen::Vector3d::UnitX()).y(), 1.0, 1e-12);
  EXPECT_EQ(boxes[0].size_m, Eigen::Vector3d(0.06, 0.02, 0.04));
}

TEST(SceneObstaclesTest, ZonesKitHolesAndFlatObjectsAreNotObstaclesButTheKitIs) {
  domain::SceneDescription scene;
  scene.objects = {Object("zone_green", domain::ObjectCategory::kZone, 0.001),
                   Object("kit_hole_1", domain::ObjectCategory::kKitHole, 0.01),
                   Object("sticker", domain::ObjectCategory::kUnknown, 0.0),
                   Object("kit", domain::ObjectCategory::kKit, 0.01),
                   Object("bowl_blue_0", domain::ObjectCategory::kBowl, 0.05)};
  std::vector<std::string> names;
  for (const robot::BoxObstacle& box : ObstaclesFromScene(scene)) names.push_back(box.name);
  EXPECT_EQ(names, (std::vector<std::string>{"kit", "bowl_blue_0"}));
  EXPECT_TRUE(IsFlatMarking(scene.objects[0]));
  EXPECT_TRUE(IsFlatMarking(scene.objects[1]));
  EXPECT_TRUE(IsFlatMarking(scene.objects[2]));
  EXPECT_FALSE(IsFlatMarking(scene.objects[3]));
}

// A described object whose footprint could not be measured (a size of 0 along x or y) is no box to hit: a
// zero-size box would be refused by the collision checker and sink every plan of the round.
TEST(SceneObstaclesTest, AnObjectWithoutFootprintIsNotAnObstacle) {
  domain::SceneDescription scene;
  scene.objects = {Object("letter_brown_0", domain::ObjectCategory::kLetter, 0.01),
                   Object("letter_red_0", domain::ObjectCategory::kLetter, 0.01)};
  scene.objects[0].size_y_m = 0.0;
  std::vector<std::string> names;
  for (const robot::BoxObstacle& box : ObstaclesFromScene(scene)) names.push_back(box.name);
  EXPECT_EQ(names, (std::vector<std::string>{"letter_red_0"}));
  EXPECT_TRUE(IsFlatMarking(scene.objects[0]));
}

TEST(SceneObstaclesTest, ExcludedIdsAreLeftOut) {
  domain::SceneDescription scene;
  scene.objects = {Object("a", domain::ObjectCategory::kBlock, 0.04),
                   Object("b", domain::ObjectCategory::kBlock, 0.04)};
  const std::vector<robot::BoxObstacle> boxes = ObstaclesFromScene(scene, {"a"});
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].name, "b");
}

// The sim's octagonal bowl (0.12 m across the flats, 3.5 cm high, 6 mm walls, 3 mm floor) as the classical
// describer measures it, at a yaw and away from the origin.
domain::SceneObject Bowl() {
  domain::SceneObject bowl;
  bowl.id = "bowl_pink_0";
  bowl.category = domain::ObjectCategory::kBowl;
  bowl.pose = {0.30, -0.10, 0.3};
  bowl.top_height_m = 0.035;
  bowl.size_x_m = bowl.size_y_m = 0.12;
  bowl.size_z_m = 0.035;
  bowl.opening = domain::ContainerOpening{0.006, 0.003, 0.06 * (1.0 - std::tan(M_PI / 8.0))};
  return bowl;
}

// A point in the bowl's own frame (x along its yaw), in the world.
Eigen::Vector3d InBowl(const domain::SceneObject& bowl, double x, double y, double z) {
  const double c = std::cos(bowl.pose.yaw_rad), s = std::sin(bowl.pose.yaw_rad);
  return {bowl.pose.x_m + c * x - s * y, bowl.pose.y_m + s * x + c * y, z};
}

// True when some box contains the point.
bool Occupied(const std::vector<robot::BoxObstacle>& boxes, const Eigen::Vector3d& point) {
  for (const robot::BoxObstacle& box : boxes) {
    const Eigen::Vector3d local = box.pose_in_world.inverse() * point;
    if ((local.cwiseAbs() - 0.5 * box.size_m).maxCoeff() <= 1e-9) return true;
  }
  return false;
}

TEST(SceneObstaclesTest, AMeasuredBowlIsItsFloorAndEightWallsAllNamedByItsId) {
  domain::SceneDescription scene;
  scene.objects = {Bowl()};
  const std::vector<robot::BoxObstacle> boxes = ObstaclesFromScene(scene);
  // Two crossed floor boxes, 4 side walls, 4 corner walls.
  ASSERT_EQ(boxes.size(), 10u);
  for (const robot::BoxObstacle& box : boxes) EXPECT_EQ(box.name, "bowl_pink_0");
  const domain::SceneObject& bowl = scene.objects[0];
  // The hollow is free above the floor, at the centre and 5 cm out along a flat and along a diagonal.
  EXPECT_FALSE(Occupied(boxes, InBowl(bowl, 0.0, 0.0, 0.02)));
  EXPECT_FALSE(Occupied(boxes, InBowl(bowl, 0.05, 0.0, 0.02)));
  EXPECT_FALSE(Occupied(boxes, InBowl(bowl, 0.035, 0.035, 0.02)));
  // The floor is there under it.
  EXPECT_TRUE(Occupied(boxes, InBowl(bowl, 0.0, 0.0, 0.0015)));
  EXPECT_TRUE(Occupied(boxes, InBowl(bowl, 0.04, 0.0, 0.0015)));
  // The walls: mid-thickness on a flat (x = 5.7 cm) and on a corner wall (5.7 cm out along the diagonal),
  // near the rim and near the table, and both sides of a side/corner joint.
  EXPECT_TRUE(Occupied(boxes, InBowl(bowl, 0.057, 0.0, 0.034)));
  EXPECT_TRUE(Occupied(boxes, InBowl(bowl, 0.0, -0.057, 0.001)));
  EXPECT_TRUE(Occupied(boxes, InBowl(bowl, 0.057 / std::sqrt(2.0), 0.057 / std::sqrt(2.0), 0.02)));
  const double vertex_y = 0.06 * std::tan(M_PI / 8.0);  // Where a flat meets a corner wall.
  EXPECT_TRUE(Occupied(boxes, InBowl(bowl, 0.0565, vertex_y - 0.001, 0.02)));
  EXPECT_TRUE(Occupied(boxes, InBowl(bowl, 0.0565, vertex_y + 0.001, 0.02)));
  EXPECT_TRUE(Occupied(boxes, InBowl(bowl, 0.0545, vertex_y + 0.0015, 0.02)));  // Inside the joint.
  // The corners of the bounding box are outside the octagon: free now, where the solid box was not.
  EXPECT_FALSE(Occupied(boxes, InBowl(bowl, 0.055, 0.055, 0.02)));
  // Nothing above the rim or outside the footprint.
  EXPECT_FALSE(Occupied(boxes, InBowl(bowl, 0.057, 0.0, 0.036)));
  EXPECT_FALSE(Occupied(boxes, InBowl(bowl, 0.0605, 0.0, 0.02)));
}

TEST(SceneObstaclesTest, ARectangularContainerHasFourFullWallsAndOneFloor) {
  domain::SceneObject tray = Bowl();
  tray.size_x_m = 0.16;
  tray.opening->corner_cut_m = 0.0;
  domain::SceneDescription scene;
  scene.objects = {tray};
  const std::vector<robot::BoxObstacle> boxes = ObstaclesFromScene(scene);
  ASSERT_EQ(boxes.size(), 5u);
  EXPECT_TRUE(Occupied(boxes, InBowl(tray, 0.077, 0.057, 0.02)));  // The corner is wall.
  EXPECT_FALSE(Occupied(boxes, InBowl(tray, 0.07, 0.05, 0.02)));   // Inside it is not.
  EXPECT_TRUE(Occupied(boxes, InBowl(tray, 0.07, 0.05, 0.001)));   // The floor.
}

TEST(SceneObstaclesTest, WithoutAFloorOnlyTheWallsAreLeft) {
  domain::SceneObject ring = Bowl();
  ring.opening->floor_height_m = 0.0;
  domain::SceneDescription scene;
  scene.objects = {ring};
  const std::vector<robot::BoxObstacle> boxes = ObstaclesFromScene(scene);
  EXPECT_EQ(boxes.size(), 8u);
  EXPECT_FALSE(Occupied(boxes, InBowl(ring, 0.0, 0.0, 0.001)));
}

// An opening that does not fit the box is no reason to drop the object: it stays one solid box.
TEST(SceneObstaclesTest, AnOpeningThatDoesNotFitLeavesTheSolidBox) {
  domain::SceneObject bowl = Bowl();
  bowl.opening->wall_thickness_m = 0.07;
  domain::SceneDescription scene;
  scene.objects = {bowl};
  const std::vector<robot::BoxObstacle> boxes = ObstaclesFromScene(scene);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].size_m, Eigen::Vector3d(0.12, 0.12, 0.035));
  EXPECT_FALSE(domain::ValidateOpening(bowl, "objects[0]").ok());
  EXPECT_NE(domain::ValidateOpening(bowl, "objects[0]").message().find("objects[0].opening.wall_thickness_m"),
            std::string::npos);
}

// What a carrying arm holds and what the validator's carried-object rules use: the object's one box, from
// its bottom to its rim over its footprint, whatever its parts.
TEST(SceneObstaclesTest, TheEnclosingBoxOfABowlsPartsIsItsSolidBox) {
  domain::SceneDescription scene;
  scene.objects = {Object("block_red_0", domain::ObjectCategory::kBlock, 0.04), Bowl()};
  const std::vector<robot::BoxObstacle> boxes = ObstaclesFromScene(scene);
  const std::optional<robot::BoxObstacle> bowl = EnclosingBox(boxes, "bowl_pink_0");
  ASSERT_TRUE(bowl.has_value());
  EXPECT_EQ(bowl->name, "bowl_pink_0");
  EXPECT_TRUE(bowl->size_m.isApprox(Eigen::Vector3d(0.12, 0.12, 0.035), 1e-9));
  EXPECT_TRUE(bowl->pose_in_world.translation().isApprox(Eigen::Vector3d(0.30, -0.10, 0.0175), 1e-9));
  EXPECT_NEAR((bowl->pose_in_world.rotation() * Eigen::Vector3d::UnitX()).y(), std::sin(0.3), 1e-9);
  const std::optional<robot::BoxObstacle> block = EnclosingBox(boxes, "block_red_0");
  ASSERT_TRUE(block.has_value());
  EXPECT_TRUE(block->size_m.isApprox(boxes[0].size_m, 1e-12));
  EXPECT_TRUE(block->pose_in_world.isApprox(boxes[0].pose_in_world, 1e-12));
  EXPECT_FALSE(EnclosingBox(boxes, "nothing").has_value());
}

// A tray (plate and two raised handles, 0.34 m along y) with a block on its plate, a block beside it on the
// table, and one hovering above the handles' tops: only the block on the plate rides with the tray.
TEST(SceneObstaclesTest, OnlyWhatLiesOnACarrierRidesOnIt) {
  domain::SceneObject tray = Object("tray_blue_0", domain::ObjectCategory::kKitPiece, 0.05);
  tray.pose = {0.3, 0.0, M_PI / 2};
  tray.size_x_m = 0.34;
  tray.size_y_m = 0.08;
  domain::SceneObject on_plate = Object("block_red_0", domain::ObjectCategory::kBlock, 0.04);
  on_plate.pose = {0.3, 0.01, 0.3};
  on_plate.top_height_m = 0.048;  // On the 8 mm plate.
  domain::SceneObject beside = Object("block_green_0", domain::ObjectCategory::kBlock, 0.04);
  beside.pose = {0.3, 0.25, 0.0};
  beside.top_height_m = 0.04;
  domain::SceneObject above = Object("block_blue_0", domain::ObjectCategory::kBlock, 0.04);
  above.pose = {0.3, -0.05, 0.0};
  above.top_height_m = 0.10;  // Its bottom 1 cm above the handles' tops.
  domain::SceneObject under = Object("mat_0", domain::ObjectCategory::kKitPiece, 0.004);
  under.pose = {0.3, 0.0, 0.0};
  under.top_height_m = 0.004;  // Under the tray: its bottom is the table, below the tray's.
  domain::SceneDescription scene;
  scene.objects = {tray, on_plate, beside, above, under};
  const std::vector<robot::BoxObstacle> boxes = ObstaclesFromScene(scene);
  EXPECT_EQ(RidingOn(boxes, "tray_blue_0"), std::set<std::string>{"block_red_0"});
  EXPECT_TRUE(RidingOn(boxes, "block_green_0").empty());
  EXPECT_TRUE(RidingOn(boxes, "no_such_object").empty());
}

}  // namespace
}  // namespace exs2d::cell
