#include "services/subtask_generator/plan_validator.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "services/subtask_generator/object_refs.h"

namespace exs2d::subtask {
namespace {

using ::testing::HasSubstr;

domain::SceneObject Object(std::string id, domain::ObjectCategory category, std::string color,
                           std::string label = "") {
  domain::SceneObject object;
  object.id = std::move(id);
  object.category = category;
  object.color = std::move(color);
  object.label = std::move(label);
  return object;
}

domain::SceneDescription Scene() {
  domain::SceneDescription scene;
  scene.objects = {Object("block_red", domain::ObjectCategory::kBlock, "red"),
                   Object("bowl_red", domain::ObjectCategory::kBowl, "red"),
                   Object("zone_green", domain::ObjectCategory::kZone, "green")};
  return scene;
}

domain::Subtask Make(std::string id, std::string pick, std::string target, std::vector<std::string> predecessors = {}) {
  domain::Subtask subtask;
  subtask.id = std::move(id);
  subtask.text = "put it there";
  subtask.pick.object_id = std::move(pick);
  subtask.target.object_id = std::move(target);
  subtask.predecessors = std::move(predecessors);
  return subtask;
}

TEST(ValidateSceneTest, RejectsEmptyAndDuplicateIds) {
  domain::SceneDescription scene = Scene();
  EXPECT_TRUE(ValidateScene(scene).ok());
  scene.objects[2].id = "block_red";
  EXPECT_THAT(ValidateScene(scene).message(), HasSubstr("scene.objects[2].id \"block_red\" is a duplicate"));
  scene.objects[1].id = "";
  EXPECT_THAT(ValidateScene(scene).message(), HasSubstr("scene.objects[1].id is empty"));
  EXPECT_EQ(ValidateScene(domain::SceneDescription{}).code(), absl::StatusCode::kInvalidArgument);
}

TEST(ValidatePlanTest, AcceptsAValidPlan) {
  EXPECT_TRUE(ValidatePlan({Make("s1", "block_red", "bowl_red")}, Scene()).ok());
}

TEST(ValidatePlanTest, RejectsObjectsNotInTheScene) {
  const absl::Status status = ValidatePlan({Make("s1", "block_blue", "bowl_red")}, Scene());
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("picks \"block_blue\", which is not in the scene"));
}

TEST(ValidatePlanTest, RejectsCyclesAndUnknownPredecessors) {
  EXPECT_THAT(ValidatePlan({Make("s1", "block_red", "bowl_red", {"s2"}), Make("s2", "bowl_red", "zone_green", {"s1"})},
                           Scene())
                  .message(),
              HasSubstr("cycle"));
  EXPECT_THAT(ValidatePlan({Make("s1", "block_red", "bowl_red", {"s9"})}, Scene()).message(),
              HasSubstr("unknown predecessor \"s9\""));
}

TEST(ValidatePlanTest, RejectsPickingAZoneAndPickingTwice) {
  EXPECT_THAT(ValidatePlan({Make("s1", "zone_green", "bowl_red")}, Scene()).message(), HasSubstr("cannot be moved"));
  EXPECT_THAT(ValidatePlan({Make("s1", "block_red", "bowl_red"), Make("s2", "block_red", "zone_green")}, Scene())
                  .message(),
              HasSubstr("again"));
  EXPECT_THAT(ValidatePlan({}, Scene()).message(), HasSubstr("no subtasks"));
}

TEST(ObjectRefsTest, DescribesEachCategory) {
  EXPECT_EQ(DescribeObject(Object("a", domain::ObjectCategory::kBlock, "red")), "red block");
  EXPECT_EQ(DescribeObject(Object("a", domain::ObjectCategory::kLetter, "blue", "e")), "blue letter E");
  EXPECT_EQ(DescribeObject(Object("a", domain::ObjectCategory::kKitPiece, "red", "letter E")), "red E");
  EXPECT_EQ(DescribeObject(Object("a", domain::ObjectCategory::kKitHole, "", "Plus")), "plus hole");
  const domain::ObjectRef ref = MakeObjectRef(Object("zone_green", domain::ObjectCategory::kZone, "Green"));
  EXPECT_EQ(ref.object_id, "zone_green");
  EXPECT_EQ(ref.color, "green");
  EXPECT_EQ(ref.description, "green zone");
}

}  // namespace
}  // namespace exs2d::subtask
