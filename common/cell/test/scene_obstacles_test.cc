// ObstaclesFromScene: which scene objects become collision boxes, and where.
#include "common/cell/scene_obstacles.h"

#include <cmath>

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

}  // namespace
}  // namespace exs2d::cell
