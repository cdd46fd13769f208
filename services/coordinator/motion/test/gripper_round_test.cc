// Rounds on a cell whose arms hold objects with parallel grippers (deploy/cells/sim_gripper.yaml; issue 15
// point 3, step 4): the fingers close across the object's narrow side with their tips grasp_depth_m below its
// top, an object wider than the stroke is refused per subtask, and the open fingers are collision geometry
// (common/cell FingerBoxes), so a neighbour in the fingers' way is refused where a suction cup would pick.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "common/cell/cell_config.h"
#include "common/cell/cell_model.h"
#include "common/cell/scene_obstacles.h"
#include "services/coordinator/motion/round_planner.h"
#include "services/coordinator/motion/test/motion_test_helpers.h"

namespace exs2d::coordinator {
namespace {

using ::testing::HasSubstr;
using testing::Subtask;

std::shared_ptr<const cell::CellModel> LoadGripperCell(double padding_m) {
  return testing::LoadCell(padding_m, "deploy/cells/sim_gripper.yaml");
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

// A bowl whose hollow perception measured is a floor and walls (common/cell ObstaclesFromScene), so the
// open fingers may go down into its hollow: a 4 cm block on the floor of the sim's bowl (0.12 m across the
// flats, 6 mm walls, 3 mm floor) leaves 1.1 cm between each open finger (3.5 to 4.3 cm from the centre) and
// the inner wall, more than the 1 cm padding. As one solid box, the same bowl refuses the pick: the fingers
// and the block are inside its box.
TEST_F(GripperRoundTest, TheOpenFingersGoDownIntoABowlsHollowThatItsSolidBoxRefused) {
  domain::SceneObject bowl;
  bowl.id = "bowl_blue_0";
  bowl.category = domain::ObjectCategory::kBowl;
  bowl.pose = {0.32, 0.12, 0.0};
  bowl.top_height_m = bowl.size_z_m = 0.035;
  bowl.size_x_m = bowl.size_y_m = 0.12;
  domain::SceneObject block;
  block.id = "block_red_0";
  block.category = domain::ObjectCategory::kBlock;
  block.pose = {0.32, 0.12, 0.0};
  block.top_height_m = 0.043;
  block.size_x_m = block.size_y_m = block.size_z_m = 0.04;
  const auto plan_with = [&](const domain::SceneObject& bowl_as_seen) {
    domain::SceneDescription scene;
    scene.objects = {bowl_as_seen, block};
    const std::vector<robot::BoxObstacle> boxes = cell::ObstaclesFromScene(scene);
    RoundRequest request = MoveOne(*cell::EnclosingBox(boxes, "block_red_0"));
    request.actions[0].pick_object_id = "block_red_0";
    request.scene_boxes = boxes;
    return planner_->PlanRound(request);
  };

  absl::StatusOr<RoundPlan> solid = plan_with(bowl);
  ASSERT_TRUE(solid.ok()) << solid.status();
  EXPECT_TRUE(solid->round.actions.empty()) << "the solid box holds the fingers and the block";
  ASSERT_EQ(solid->unplannable.size(), 1u);
  EXPECT_THAT(solid->unplannable[0].reason, HasSubstr("bowl_blue_0"));

  bowl.opening = domain::ContainerOpening{0.006, 0.003, 0.06 * (1.0 - std::tan(M_PI / 8.0))};
  absl::StatusOr<RoundPlan> hollow = plan_with(bowl);
  ASSERT_TRUE(hollow.ok()) << hollow.status();
  ASSERT_EQ(hollow->round.actions.size(), 1u)
      << (hollow->unplannable.empty() ? "" : hollow->unplannable[0].reason);
  // The tips went down into the hollow, below the rim, grasp_depth_m under the block's top.
  const Eigen::Isometry3d tool = ToolAtGrasp(*hollow);
  EXPECT_LT(tool.translation().z(), bowl.top_height_m);
  EXPECT_NEAR(tool.translation().z(), 0.043 - cell_->arms()[0].end_effector.gripper.grasp_depth_m, 2e-3);
}

// A friction grasp keeps its object upright: while it holds one, a gripper arm's tool stays within the cell's
// max_carry_tilt_deg (30) of pointing down; the planners treat a tilt beyond it as a collision. Without the
// limit the free-space transit turned the tool up to 178 degrees while carrying, and blocks slipped out of
// the grasp in the sim (results/bench-gripper).
TEST_F(GripperRoundTest, ACarriedObjectStaysUprightThroughTheTransit) {
  const double limit = cell_->arms()[0].end_effector.gripper.max_carry_tilt_rad;
  ASSERT_NEAR(limit, 30.0 * M_PI / 180.0, 1e-12);
  // Across the table: from the left arm's side to the right arm's.
  const robot::BoxObstacle cube = Box("cube", 0.30, 0.16, Eigen::Vector3d(0.04, 0.04, 0.04));
  RoundRequest request = MoveOne(cube);
  request.actions[0].place_position_m = Eigen::Vector3d(0.30, -0.05, 0.04);
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->round.actions.size(), 1u);
  double grasp_s = -1.0, release_s = -1.0;
  std::string arm;
  for (const GripperEvent& event : plan->trajectory.events) {
    (event.action == GripperAction::kGrasp ? grasp_s : release_s) = event.time_s;
    arm = event.arm;
  }
  ASSERT_GE(grasp_s, 0.0);
  ASSERT_GT(release_s, grasp_s);
  const int k = arm == cell_->arms()[0].name ? 0 : 1;
  double worst = 0.0;
  for (double t = grasp_s; t <= release_s; t += 0.005) {
    const Eigen::Isometry3d tool =
        cell_->arms()[k].ToolPoseInWorld(plan->trajectory.PositionAt(t).segment(6 * k, 6));
    worst = std::max(worst, std::acos(std::clamp(-tool.rotation().col(2).z(), -1.0, 1.0)));
  }
  EXPECT_LE(worst, limit + 0.02) << "worst tilt " << worst * 180.0 / M_PI << " deg";

  // The checker: a tilted carrying tool is a collision named after the held object; on a suction cell
  // (no limit) the same state is free.
  Eigen::VectorXd q = planner_->park_joints(0);
  Eigen::VectorXd state(12);
  state << q, planner_->park_joints(1);
  robot::HeldObject held = robot::HeldObject::BelowTool(Eigen::Vector3d(0.02, 0.02, 0.02), 0.0, "cube");
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> upright =
      cell_->MakeCollisionChecker({}, {{cell_->arms()[0].name, held}});
  ASSERT_TRUE(upright.ok()) << upright.status();
  const double park_tilt =
      std::acos(std::clamp(-cell_->arms()[0].ToolPoseInWorld(q).rotation().col(2).z(), -1.0, 1.0));
  Eigen::VectorXd tilted = state;
  tilted[4] += park_tilt < 0.2 ? 1.2 : 0.0;  // the wrist joint turns the tool 69 degrees off vertical
  const double tilt = std::acos(
      std::clamp(-cell_->arms()[0].ToolPoseInWorld(tilted.segment(0, 6)).rotation().col(2).z(), -1.0, 1.0));
  ASSERT_GT(tilt, limit + 0.1);
  absl::StatusOr<robot::CollisionReport> report = (*upright)->Check(tilted, true);
  ASSERT_TRUE(report.ok());
  bool named = false;
  for (const robot::CollisionContact& contact : report->contacts) {
    named = named || (contact.body_a == "left/held:cube" && contact.body_b == robot::kCarryTiltBody);
  }
  EXPECT_TRUE(named) << "tilt " << tilt * 180.0 / M_PI << " deg";
  std::shared_ptr<const cell::CellModel> suction = testing::LoadCell(0.0);
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> sucked =
      suction->MakeCollisionChecker({}, {{suction->arms()[0].name, held}});
  ASSERT_TRUE(sucked.ok()) << sucked.status();
  report = (*sucked)->Check(tilted, true);
  ASSERT_TRUE(report.ok());
  for (const robot::CollisionContact& contact : report->contacts)
    EXPECT_NE(contact.body_b, robot::kCarryTiltBody);
}

}  // namespace
}  // namespace exs2d::coordinator
