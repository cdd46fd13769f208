// Rounds on a cell whose arms hold objects with parallel grippers (deploy/cells/sim_gripper.yaml; issue 15
// point 3, step 4): the fingers close across the object's narrow side with their tips grasp_depth_m below its
// top, an object wider than the stroke is refused per subtask, and the open fingers are collision geometry
// (common/cell FingerBoxes), so a neighbour in the fingers' way is refused where a suction cup would pick.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "common/cell/cell_config.h"
#include "common/cell/cell_model.h"
#include "services/coordinator/motion/round_planner.h"
#include "services/coordinator/motion/test/motion_test_helpers.h"

namespace exs2d::coordinator {
namespace {

using ::testing::HasSubstr;
using testing::Subtask;

std::shared_ptr<const cell::CellModel> LoadGripperCell(double padding_m) {
  absl::StatusOr<cell::CellConfig> config =
      cell::LoadCellConfigFile(testing::SourcePath("deploy/cells/sim_gripper.yaml"));
  EXPECT_TRUE(config.ok()) << config.status();
  cell::CellModelOptions options;
  options.collision.padding_m = padding_m;
  absl::StatusOr<std::unique_ptr<cell::CellModel>> model = cell::CellModel::Create(*config, options);
  EXPECT_TRUE(model.ok()) << model.status();
  return std::shared_ptr<const cell::CellModel>(std::move(*model));
}

// A box of `size` resting on the table at (x, y), axis-aligned.
robot::BoxObstacle Box(const std::string& name, double x, double y, const Eigen::Vector3d& size) {
  robot::BoxObstacle box;
  box.name = name;
  box.pose_in_world = robot::MakePoseXyzYaw(Eigen::Vector3d(x, y, size.z() / 2.0), 0.0);
  box.size_m = size;
  return box;
}

class GripperRoundTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cell_ = LoadGripperCell(0.01);
    ASSERT_TRUE(cell_->arms()[0].end_effector.is_parallel_gripper());
    RoundPlannerOptions options;
    options.joint.timeout_s = 5.0;  // Generous: tests assert results, not speed.
    absl::StatusOr<std::unique_ptr<RoundPlanner>> planner = RoundPlanner::Create(cell_, options);
    ASSERT_TRUE(planner.ok()) << planner.status();
    planner_ = *std::move(planner);
  }

  // One subtask: `object` from where it lies to 15 cm along -y, on the table.
  RoundRequest MoveOne(const robot::BoxObstacle& object, std::vector<robot::BoxObstacle> others = {}) const {
    RoundRequest request;
    request.subtasks = {Subtask("s1")};
    const Eigen::Vector3d place =
        object.pose_in_world.translation() + Eigen::Vector3d(0.0, -0.15, object.size_m.z() / 2.0);
    request.actions = {testing::Action("s1", object, place)};
    request.scene_boxes = std::move(others);
    request.scene_boxes.push_back(object);
    for (size_t k = 0; k < cell_->arms().size(); ++k) {
      request.arms.push_back({cell_->arms()[k].name, planner_->park_joints(static_cast<int>(k)), true});
    }
    return request;
  }

  // The acting arm's tool pose at the subtask's grasp.
  Eigen::Isometry3d ToolAtGrasp(const RoundPlan& plan) const {
    for (const GripperEvent& event : plan.trajectory.events) {
      if (event.action != GripperAction::kGrasp) continue;
      const int k = event.arm == cell_->arms()[0].name ? 0 : 1;
      return cell_->arms()[k].ToolPoseInWorld(plan.trajectory.PositionAt(event.time_s).segment(6 * k, 6));
    }
    ADD_FAILURE() << "no grasp";
    return Eigen::Isometry3d::Identity();
  }

  std::shared_ptr<const cell::CellModel> cell_;
  std::unique_ptr<RoundPlanner> planner_;
};

TEST_F(GripperRoundTest, TheFingersCloseAcrossTheNarrowSideBelowTheTop) {
  const double depth = cell_->arms()[0].end_effector.gripper.grasp_depth_m;
  // Bars longer than the stroke (7 cm): only their narrow side fits between the fingers.
  for (const Eigen::Vector3d& size : {Eigen::Vector3d(0.02, 0.08, 0.04), Eigen::Vector3d(0.08, 0.02, 0.04)}) {
    const robot::BoxObstacle object = Box("bar", 0.32, 0.12, size);
    absl::StatusOr<RoundPlan> plan = planner_->PlanRound(MoveOne(object));
    ASSERT_TRUE(plan.ok()) << plan.status();
    ASSERT_EQ(plan->round.actions.size(), 1u) << "size " << size.transpose();
    const Eigen::Isometry3d tool = ToolAtGrasp(*plan);
    EXPECT_NEAR(tool.translation().z(), size.z() - depth, 2e-3) << "the tips grasp_depth_m below the top";
    EXPECT_NEAR((tool.translation() - object.pose_in_world.translation()).head<2>().norm(), 0.0, 2e-3);
    // Tool x is the closing direction: along the object's narrow axis.
    const Eigen::Vector3d closing = tool.rotation().col(0);
    const Eigen::Vector3d narrow = size.x() < size.y() ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    EXPECT_NEAR(std::abs(closing.dot(narrow)), 1.0, 1e-3) << "size " << size.transpose();
  }
}

TEST_F(GripperRoundTest, AnObjectWiderThanTheStrokeIsUnplannableNamingTheGripper) {
  const double stroke = cell_->arms()[0].end_effector.gripper.stroke_m;
  const robot::BoxObstacle wide =
      Box("crate", 0.32, 0.12, Eigen::Vector3d(stroke + 0.01, stroke + 0.02, 0.04));
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(MoveOne(wide));
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_TRUE(plan->round.actions.empty());
  ASSERT_EQ(plan->unplannable.size(), 1u);
  EXPECT_EQ(plan->unplannable[0].subtask_id, "s1");
  EXPECT_THAT(plan->unplannable[0].reason, HasSubstr("wider than arm"));
  EXPECT_THAT(plan->unplannable[0].reason, HasSubstr("stroke_m"));
}

TEST_F(GripperRoundTest, TheOpenFingersAreCollisionGeometry) {
  // A 2 x 8 cm bar, fingers closing along x (its 8 cm side does not fit the 7 cm stroke); a tall neighbour
  // 1 cm beyond its +x face, inside the open finger's path (stroke / 2 = 3.5 cm from the centre) but clear of
  // a suction cup on the bar's top.
  const robot::BoxObstacle bar = Box("bar", 0.32, 0.12, Eigen::Vector3d(0.02, 0.08, 0.04));
  const robot::BoxObstacle wall =
      Box("wall", 0.32 + 0.01 + 0.02 + 0.01, 0.12, Eigen::Vector3d(0.02, 0.14, 0.08));
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(MoveOne(bar, {wall}));
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_TRUE(plan->round.actions.empty()) << "the open finger would descend through the wall";
  ASSERT_EQ(plan->unplannable.size(), 1u);

  // The collision model itself: the open fingers are boxes on the tool body, named after their side.
  std::vector<std::string> finger_links;
  for (const robot::ArmCollisionModel::Shape& shape : cell_->arms()[0].collision->shapes()) {
    if (shape.link_name.rfind("finger_", 0) == 0) finger_links.push_back(shape.link_name);
  }
  EXPECT_THAT(finger_links, ::testing::UnorderedElementsAre("finger_neg_x", "finger_pos_x"));

  // A 4 cm cube beside the same wall fits between the fingers either way: they close along y instead.
  const robot::BoxObstacle cube = Box("cube", 0.32, 0.12, Eigen::Vector3d(0.04, 0.04, 0.04));
  absl::StatusOr<RoundPlan> turned = planner_->PlanRound(MoveOne(cube, {wall}));
  ASSERT_TRUE(turned.ok()) << turned.status();
  ASSERT_EQ(turned->round.actions.size(), 1u);
  EXPECT_NEAR(std::abs(ToolAtGrasp(*turned).rotation().col(0).dot(Eigen::Vector3d::UnitY())), 1.0, 1e-3);

  // A suction cell picks the same bar beside the same wall.
  std::shared_ptr<const cell::CellModel> suction = testing::LoadCell(0.01);
  RoundPlannerOptions options;
  options.joint.timeout_s = 5.0;
  absl::StatusOr<std::unique_ptr<RoundPlanner>> suction_planner = RoundPlanner::Create(suction, options);
  ASSERT_TRUE(suction_planner.ok()) << suction_planner.status();
  absl::StatusOr<RoundPlan> sucked = (*suction_planner)->PlanRound(MoveOne(bar, {wall}));
  ASSERT_TRUE(sucked.ok()) << sucked.status();
  EXPECT_EQ(sucked->round.actions.size(), 1u);
}

}  // namespace
}  // namespace exs2d::coordinator
