// One object carried by both arms (joint_carry.h, a simultaneity group whose two members pick the same scene
// object): the places made one rigid move, the carry path keeping the tools' relative transform, and
// PlanRound on carry-tray-to-stand's first rounds (the tray by both handles with the block riding on it,
// evaluation seeds from 1000): both arms grasp and release at one instant, the relative tool transform holds
// within 1 mm and 0.01 rad at every 5 ms from the grasp to the release, and the round is collision-free at
// every 5 ms on the unpadded cell with the tray held by both tools (the block rides on it: no obstacle); the
// tray rises approach_height_m and never above its higher end. An obstacle in the carry's way refuses the
// group with a typed reason naming it. A fold (fold-cloth's first rounds, the cloth laid onto itself by both
// near corners): the same checks, the tools rising fold_lift_m only, and the transport one arc whose height
// over the straight line is fold_arc_height_m * sin(pi s) within 2 mm at every 5 ms.
#include "services/coordinator/motion/joint_carry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/cell/scene_obstacles.h"
#include "common/robot/pose_utils.h"
#include "services/coordinator/motion/group_motion_failure.h"
#include "services/coordinator/motion/test/motion_test_helpers.h"
#include "services/coordinator/motion/testing/family_scenes.h"

namespace exs2d::coordinator {
namespace {

using ::testing::HasSubstr;

constexpr double kStepS = 0.005;
constexpr double kRelativePositionToleranceM = 0.001;
constexpr double kRelativeAngleToleranceRad = 0.01;

PickPlaceAction Handle(const std::string& id, const Eigen::Vector3d& pick, double pick_yaw,
                       const Eigen::Vector3d& place, double place_yaw) {
  PickPlaceAction action;
  action.subtask_id = id;
  action.pick_object_id = "tray";
  action.pick_position_m = pick;
  action.pick_yaw_rad = pick_yaw;
  action.place_position_m = place;
  action.place_yaw_rad = place_yaw;
  return action;
}

TEST(MakePlacesRigidTest, BothReleasesAreOneRigidMoveOfTheGrasps) {
  // Grasps 0.30 m apart along y; the grounded releases are turned by 0.2 rad, 0.31 m apart, 4 cm higher
  // on one end than the other: the rigid move keeps 0.30 m, turns both yaws by 0.2, rises by the mean.
  PickPlaceAction a = Handle("s1", {0.30, 0.15, 0.05}, 0.1, {0.0, 0.0, 0.0}, 0.0);
  PickPlaceAction b = Handle("s2", {0.30, -0.15, 0.05}, -0.3, {0.0, 0.0, 0.0}, 0.0);
  const double theta = 0.2;
  const Eigen::Vector2d centre(0.55, 0.01);
  const Eigen::Vector2d half = Eigen::Rotation2Dd(theta) * Eigen::Vector2d(0.0, 0.155);
  a.place_position_m << centre + half, 0.10;
  b.place_position_m << centre - half, 0.08;
  ASSERT_TRUE(MakePlacesRigid(a, b).ok());
  EXPECT_NEAR((a.place_position_m - b.place_position_m).norm(), 0.30, 1e-9);
  EXPECT_NEAR(0.5 * (a.place_position_m + b.place_position_m).x(), centre.x(), 1e-9);
  EXPECT_NEAR(0.5 * (a.place_position_m + b.place_position_m).y(), centre.y(), 1e-9);
  EXPECT_NEAR(a.place_position_m.z(), 0.09, 1e-9);
  EXPECT_NEAR(b.place_position_m.z(), 0.09, 1e-9);
  EXPECT_NEAR(a.place_yaw_rad, 0.1 + theta, 1e-9);
  EXPECT_NEAR(b.place_yaw_rad, -0.3 + theta, 1e-9);
  const PickPlaceAction a_once = a;
  ASSERT_TRUE(MakePlacesRigid(a, b).ok());  // Idempotent.
  EXPECT_TRUE(a.place_position_m.isApprox(a_once.place_position_m, 1e-12));

  PickPlaceAction c = Handle("s3", {0.30, 0.0, 0.05}, 0.0, {0.5, 0.0, 0.05}, 0.0);
  PickPlaceAction d = Handle("s4", {0.302, 0.0, 0.05}, 0.0, {0.5, 0.1, 0.05}, 0.0);
  const absl::Status status = MakePlacesRigid(c, d);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(status.message()), HasSubstr("pick_position_m"));
}

// The relative pose of arm 1's tool in arm 0's tool frame at `q` (12-D).
Eigen::Isometry3d Relative(const cell::CellModel& cell, const Eigen::VectorXd& q) {
  return cell.arms()[0].ToolPoseInWorld(q.head(6)).inverse() * cell.arms()[1].ToolPoseInWorld(q.tail(6));
}

void ExpectSameRelative(const Eigen::Isometry3d& expected, const Eigen::Isometry3d& actual,
                        const std::string& where) {
  EXPECT_LT((expected.translation() - actual.translation()).norm(), kRelativePositionToleranceM) << where;
  EXPECT_LT(Eigen::AngleAxisd(expected.linear().transpose() * actual.linear()).angle(),
            kRelativeAngleToleranceRad)
      << where;
}

class JointCarryTest : public testing::RoundPlannerFixture {};

TEST(FoldsOntoItselfTest, OnlyAnActionLayingItsObjectOntoItselfIsAFold) {
  PickPlaceAction fold = Handle("s1", {0.3, 0.1, 0.008}, 0.0, {0.52, 0.1, 0.016}, 0.0);
  fold.pick_object_id = "cloth_orange";
  fold.place_target_id = "cloth_orange";
  EXPECT_TRUE(FoldsOntoItself(fold));
  PickPlaceAction carry = fold;
  carry.place_target_id = "stand";
  EXPECT_FALSE(FoldsOntoItself(carry));
  PickPlaceAction unnamed = fold;
  unnamed.pick_object_id.clear();
  unnamed.place_target_id.clear();
  EXPECT_FALSE(FoldsOntoItself(unnamed));
}

TEST_F(JointCarryTest, TheCarryPathKeepsTheToolsRelativeTransform) {
  const cell::CellModel& cell = *verifying_cell_;
  // Both tools over a tray's handles near the workspace's near edge, carried 0.18 m out to near its far
  // edge, turned 0.1 rad, 4 cm up.
  absl::StatusOr<Eigen::VectorXd> q_a = cell.arms()[0].SolveIkInWorld(
      robot::TopDownToolPose({0.24, 0.15, 0.15}, 0.0), planner_->park_joints(0));
  absl::StatusOr<Eigen::VectorXd> q_b = cell.arms()[1].SolveIkInWorld(
      robot::TopDownToolPose({0.24, -0.15, 0.15}, 0.0), planner_->park_joints(1));
  ASSERT_TRUE(q_a.ok() && q_b.ok());
  const Eigen::Vector2d goal_xy =
      Eigen::Vector2d(0.42, 0.0) + Eigen::Rotation2Dd(0.1) * Eigen::Vector2d(0.0, 0.15);
  const Eigen::Isometry3d goal = robot::TopDownToolPose({goal_xy.x(), goal_xy.y(), 0.19}, 0.1);
  absl::StatusOr<std::array<std::vector<Eigen::VectorXd>, 2>> paths =
      RigidCarryPath(cell.arms()[0], *q_a, cell.arms()[1], *q_b, goal);
  ASSERT_TRUE(paths.ok()) << paths.status();
  ASSERT_EQ((*paths)[0].size(), (*paths)[1].size());
  ASSERT_GT((*paths)[0].size(), 40u);  // About 0.23 m of travel at 5 mm.
  Eigen::VectorXd q(12);
  q << *q_a, *q_b;
  const Eigen::Isometry3d relative = Relative(cell, q);
  double highest = 0.0;
  for (size_t i = 0; i < (*paths)[0].size(); ++i) {
    q << (*paths)[0][i], (*paths)[1][i];
    ExpectSameRelative(relative, Relative(cell, q), absl::StrCat("step ", i));
    highest = std::max(highest, cell.arms()[0].ToolPoseInWorld(q.head(6)).translation().z());
  }
  EXPECT_TRUE(
      cell.arms()[0].ToolPoseInWorld((*paths)[0].back()).translation().isApprox(goal.translation(), 1e-3));
  EXPECT_LT(highest, 0.19 + 0.03);  // Up to the higher end (the tools' midpoint), not beyond.
}

TEST_F(JointCarryTest, AnArcCarryRisesBySineOverTheStraightLine) {
  const cell::CellModel& cell = *verifying_cell_;
  // Two cups 1 cm over a cloth's near corners (fold-cloth's cloth: 0.22 m, centred 0.195 m from the
  // workspace's near edge), swung 0.22 m along x onto the far corners, one cloth height (8 mm) up. At yaw
  // 0 the left wrist runs out of reach at the far end; a quarter turn keeps it clear.
  constexpr double kYaw = M_PI / 2;
  absl::StatusOr<Eigen::VectorXd> q_a = cell.arms()[0].SolveIkInWorld(
      robot::TopDownToolPose({0.225, 0.11, 0.018}, kYaw), planner_->park_joints(0));
  absl::StatusOr<Eigen::VectorXd> q_b = cell.arms()[1].SolveIkInWorld(
      robot::TopDownToolPose({0.225, -0.11, 0.018}, kYaw), planner_->park_joints(1));
  ASSERT_TRUE(q_a.ok() && q_b.ok());
  const Eigen::Vector3d from(0.225, 0.0, 0.018);
  const Eigen::Vector3d to(0.445, 0.0, 0.026);
  constexpr double kArcM = 0.08;
  RigidCarryOptions options;
  options.arc_height_m = kArcM;
  absl::StatusOr<std::array<std::vector<Eigen::VectorXd>, 2>> paths =
      RigidCarryPath(cell.arms()[0], *q_a, cell.arms()[1], *q_b,
                     robot::TopDownToolPose({0.445, 0.11, 0.026}, kYaw), options);
  ASSERT_TRUE(paths.ok()) << paths.status();
  ASSERT_EQ((*paths)[0].size(), (*paths)[1].size());
  ASSERT_GT((*paths)[0].size(), 40u);
  Eigen::VectorXd q(12);
  q << *q_a, *q_b;
  const Eigen::Isometry3d relative = Relative(cell, q);
  double highest = 0.0;
  for (size_t i = 0; i < (*paths)[0].size(); ++i) {
    q << (*paths)[0][i], (*paths)[1][i];
    ExpectSameRelative(relative, Relative(cell, q), absl::StrCat("step ", i));
    const Eigen::Vector3d mid = 0.5 * (cell.arms()[0].ToolPoseInWorld(q.head(6)).translation() +
                                       cell.arms()[1].ToolPoseInWorld(q.tail(6)).translation());
    const double s = (mid.x() - from.x()) / (to.x() - from.x());
    const double line_z = from.z() + s * (to.z() - from.z());
    EXPECT_NEAR(mid.z() - line_z, kArcM * std::sin(M_PI * s), 1e-3) << "step " << i;
    highest = std::max(highest, mid.z());
  }
  EXPECT_NEAR(highest, 0.5 * (from.z() + to.z()) + kArcM, 2e-3);
  q << (*paths)[0].back(), (*paths)[1].back();
  EXPECT_LT(
      (cell.arms()[0].ToolPoseInWorld(q.head(6)).translation() - Eigen::Vector3d(0.445, 0.11, 0.026)).norm(),
      1e-3);
  options.arc_height_m = -0.01;
  EXPECT_EQ(
      RigidCarryPath(cell.arms()[0], *q_a, cell.arms()[1], *q_b, robot::TopDownToolPose(to, 0.0), options)
          .status()
          .code(),
      absl::StatusCode::kInvalidArgument);
}

TEST_F(JointCarryTest, ACarryOutOfOneArmsReachSaysWhichArmByIndex) {
  const cell::CellModel& cell = *verifying_cell_;
  absl::StatusOr<Eigen::VectorXd> q_left = cell.arms()[0].SolveIkInWorld(
      robot::TopDownToolPose({0.35, 0.10, 0.15}, 0.0), planner_->park_joints(0));
  absl::StatusOr<Eigen::VectorXd> q_right = cell.arms()[1].SolveIkInWorld(
      robot::TopDownToolPose({0.35, -0.10, 0.15}, 0.0), planner_->park_joints(1));
  ASSERT_TRUE(q_left.ok() && q_right.ok());
  // Carried 0.8 m along +y, the left arm's IK fails first (its wrist runs out of range on the way). Which
  // arm failed is an index into the call's arms: 0 when the left arm is arm_a, 1 when it is arm_b, the same
  // physical failure, and the arm the message names.
  const Eigen::Vector3d dy(0.0, 0.8, 0.0);
  int failed_arm = 7;
  absl::StatusOr<std::array<std::vector<Eigen::VectorXd>, 2>> paths =
      RigidCarryPath(cell.arms()[0], *q_left, cell.arms()[1], *q_right,
                     robot::TopDownToolPose(Eigen::Vector3d(0.35, 0.10, 0.15) + dy, 0.0), {}, &failed_arm);
  ASSERT_FALSE(paths.ok());
  EXPECT_EQ(paths.status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(failed_arm, 0) << paths.status();
  EXPECT_THAT(std::string(paths.status().message()), HasSubstr("left ("));
  EXPECT_THAT(std::string(paths.status().message()), ::testing::Not(HasSubstr("right (")));
  failed_arm = 7;
  paths =
      RigidCarryPath(cell.arms()[1], *q_right, cell.arms()[0], *q_left,
                     robot::TopDownToolPose(Eigen::Vector3d(0.35, -0.10, 0.15) + dy, 0.0), {}, &failed_arm);
  ASSERT_FALSE(paths.ok());
  EXPECT_EQ(failed_arm, 1) << paths.status();
  EXPECT_THAT(std::string(paths.status().message()), HasSubstr("left ("));
  // A bad input is no arm's failure.
  failed_arm = 7;
  EXPECT_EQ(RigidCarryPath(cell.arms()[0], Eigen::VectorXd::Zero(2), cell.arms()[1], *q_right,
                           robot::TopDownToolPose({0.3, 0.1, 0.15}, 0.0), {}, &failed_arm)
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(failed_arm, -1);
}

TEST_F(JointCarryTest, BadFoldOptionsAreRefusedNamingThem) {
  for (const auto& [field, value] :
       std::vector<std::pair<std::string, double>>{{"fold_lift_m", 0.0}, {"fold_arc_height_m", -0.01}}) {
    RoundPlannerOptions options;
    (field == "fold_lift_m" ? options.fold_lift_m : options.fold_arc_height_m) = value;
    absl::StatusOr<std::unique_ptr<RoundPlanner>> planner = RoundPlanner::Create(planning_cell_, options);
    EXPECT_EQ(planner.status().code(), absl::StatusCode::kInvalidArgument) << field;
    EXPECT_THAT(std::string(planner.status().message()), HasSubstr(field));
  }
}

class JointCarryFamilyTest : public testing::RoundPlannerFixture {
 protected:
  // Every 5 ms of `plan` from the grasp to the release: the relative tool transform of the grasp, and no
  // collision on the unpadded cell with the tray held by both tools (its bottom raised by the support
  // clearance while it leaves or reaches its rest, as planned), the other scene boxes but the stand and
  // what rides on the tray.
  void ExpectRigidAndSafe(const RoundPlan& plan, const RoundRequest& request, const std::string& tray,
                          const std::string& stand) {
    const DualArmTrajectory& trajectory = plan.trajectory;
    ASSERT_EQ(trajectory.events.size(), 4u);
    const double grasp = trajectory.events[0].time_s;
    EXPECT_DOUBLE_EQ(trajectory.events[1].time_s, grasp);
    EXPECT_EQ(trajectory.events[1].action, GripperAction::kGrasp);
    const double release = trajectory.events[2].time_s;
    EXPECT_DOUBLE_EQ(trajectory.events[3].time_s, release);
    EXPECT_EQ(trajectory.events[3].action, GripperAction::kRelease);
    const cell::CellModel& cell = *verifying_cell_;
    const Eigen::VectorXd q_grasp = trajectory.PositionAt(grasp);
    const Eigen::Isometry3d relative = Relative(cell, q_grasp);
    const std::optional<robot::BoxObstacle> box = cell::EnclosingBox(request.scene_boxes, tray);
    ASSERT_TRUE(box.has_value());
    const std::set<std::string> riders = cell::RidingOn(request.scene_boxes, tray);
    std::vector<robot::BoxObstacle> boxes;
    for (const robot::BoxObstacle& b : request.scene_boxes) {
      if (b.name != tray && b.name != stand && riders.count(b.name) == 0) boxes.push_back(b);
    }
    std::map<std::string, robot::HeldObject> held;
    std::map<std::string, robot::HeldObject> resting;
    for (int k = 0; k < 2; ++k) {
      const cell::CellArm& arm = cell.arms()[k];
      held[arm.name] = robot::GraspedAsSeen(arm.ToolPoseInWorld(q_grasp.segment(6 * k, 6)), *box);
      resting[arm.name] = robot::RaisedBottom(held[arm.name], planner_->options().support_clearance_m);
    }
    absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> carrying =
        cell.MakeCollisionChecker(boxes, held);
    absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> at_rest =
        cell.MakeCollisionChecker(boxes, resting);
    ASSERT_TRUE(carrying.ok() && at_rest.ok());
    double lift_end = grasp;
    double lower_start = release;
    for (const MotionPhase& phase : trajectory.phases) {
      if (phase.name == "lift") lift_end = phase.end_s;
      if (phase.name == "descend_to_place") lower_start = phase.start_s;
    }
    int samples = 0;
    const double speed_cap = planner_->options().joint_carry_max_speed_mps;
    for (double t = grasp; t <= release + 1e-12; t += kStepS, ++samples) {
      const Eigen::VectorXd q = trajectory.PositionAt(t);
      // The tools no faster than the joint carry's cap (the block rides by friction).
      const Eigen::VectorXd q_next = trajectory.PositionAt(t + kStepS);
      for (int k = 0; k < 2; ++k) {
        const double speed = (cell.arms()[k].ToolPoseInWorld(q_next.segment(6 * k, 6)).translation() -
                              cell.arms()[k].ToolPoseInWorld(q.segment(6 * k, 6)).translation())
                                 .norm() /
                             kStepS;
        EXPECT_LT(speed, 1.05 * speed_cap) << "arm " << k << " at t = " << t;
      }
      ExpectSameRelative(relative, Relative(cell, q), absl::StrCat("t = ", t));
      const bool resting_end = t <= lift_end || t >= lower_start;
      absl::StatusOr<robot::CollisionReport> report = (resting_end ? *at_rest : *carrying)->Check(q, false);
      ASSERT_TRUE(report.ok());
      ASSERT_FALSE(report->in_collision())
          << "t = " << t << ": " << report->contacts[0].body_a << " - " << report->contacts[0].body_b;
    }
    EXPECT_GT(samples, 100);
  }

  // The phase of `trajectory` named `name`.
  static MotionPhase Phase(const DualArmTrajectory& trajectory, const std::string& name) {
    for (const MotionPhase& phase : trajectory.phases) {
      if (phase.name == name) return phase;
    }
    ADD_FAILURE() << "no phase " << name;
    return {};
  }

  // Arm `k`'s tool tip at `time_s`.
  Eigen::Vector3d Tip(const DualArmTrajectory& trajectory, int k, double time_s) const {
    return verifying_cell_->arms()[k]
        .ToolPoseInWorld(trajectory.PositionAt(time_s).segment(6 * k, 6))
        .translation();
  }

  // The midpoint of the two tool tips at `time_s` (a joint carry's reference point).
  Eigen::Vector3d Midpoint(const DualArmTrajectory& trajectory, double time_s) const {
    return 0.5 * (Tip(trajectory, 0, time_s) + Tip(trajectory, 1, time_s));
  }

  // How far both tools rise between the grasp and the end of the lift (each arm's; they must agree).
  void ExpectBothLift(const DualArmTrajectory& trajectory, double lift_m) const {
    const double grasp = trajectory.events[0].time_s;
    const double lifted = Phase(trajectory, "lift").end_s;
    for (int k = 0; k < 2; ++k) {
      EXPECT_NEAR(Tip(trajectory, k, lifted).z() - Tip(trajectory, k, grasp).z(), lift_m, 1e-3)
          << "arm " << k;
    }
  }
};

TEST_F(JointCarryFamilyTest, TheTrayIsCarriedByBothToolsAsOneBody) {
  for (uint64_t seed : {1000, 1001, 1002}) {
    SCOPED_TRACE(absl::StrCat("carry-tray-to-stand seed ", seed));
    absl::StatusOr<testing::FamilyScene> scene =
        testing::MakeFamilyScene(*planner_, "carry-tray-to-stand", seed);
    ASSERT_TRUE(scene.ok()) << scene.status();
    const RoundRequest& request = scene->request;
    ASSERT_EQ(request.actions.size(), 2u);
    ASSERT_TRUE(PicksSameObject(request.actions[0], request.actions[1]));
    absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
    ASSERT_TRUE(plan.ok()) << plan.status();
    ASSERT_EQ(plan->round.actions.size(), 2u);
    EXPECT_TRUE(plan->round.simultaneous());
    EXPECT_NE(plan->round.actions[0].arm, plan->round.actions[1].arm);
    // The places reported (the planner's where it changed them) are one rigid move of the grasps.
    std::vector<PickPlaceAction> reported;
    for (const PickPlaceAction& action : request.actions) {
      auto changed = plan->planned_actions.find(action.subtask_id);
      reported.push_back(changed != plan->planned_actions.end() ? changed->second : action);
    }
    EXPECT_NEAR((reported[0].place_position_m - reported[1].place_position_m).head<2>().norm(),
                (reported[0].pick_position_m - reported[1].pick_position_m).head<2>().norm(), 1e-9);
    EXPECT_FALSE(cell::RidingOn(request.scene_boxes, request.actions[0].pick_object_id).empty())
        << "the block rides on the tray";
    ExpectRigidAndSafe(*plan, request, request.actions[0].pick_object_id, request.actions[0].place_target_id);
    // A rigid tray: lifted approach_height_m, carried no higher than its higher end.
    EXPECT_FALSE(FoldsOntoItself(request.actions[0]));
    ExpectBothLift(plan->trajectory, planner_->options().approach_height_m);
    const MotionPhase transport = Phase(plan->trajectory, "transport");
    const double top = std::max(Midpoint(plan->trajectory, transport.start_s).z(),
                                Midpoint(plan->trajectory, transport.end_s).z());
    for (double t = transport.start_s; t <= transport.end_s; t += kStepS) {
      EXPECT_LT(Midpoint(plan->trajectory, t).z(), top + 1e-3) << "t = " << t;
    }
  }
}

TEST_F(JointCarryFamilyTest, TheClothIsFoldedOnOneLowArcByBothArmsAtOnce) {
  const RoundPlannerOptions& options = planner_->options();
  for (uint64_t seed : {1000, 1001, 1002}) {
    SCOPED_TRACE(absl::StrCat("fold-cloth seed ", seed));
    absl::StatusOr<testing::FamilyScene> scene = testing::MakeFamilyScene(*planner_, "fold-cloth", seed);
    ASSERT_TRUE(scene.ok()) << scene.status();
    const RoundRequest& request = scene->request;
    ASSERT_EQ(request.actions.size(), 2u);
    ASSERT_TRUE(PicksSameObject(request.actions[0], request.actions[1]));
    ASSERT_TRUE(FoldsOntoItself(request.actions[0]) && FoldsOntoItself(request.actions[1]));
    absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
    ASSERT_TRUE(plan.ok()) << plan.status();
    ASSERT_EQ(plan->round.actions.size(), 2u);
    EXPECT_TRUE(plan->round.simultaneous());
    EXPECT_NE(plan->round.actions[0].arm, plan->round.actions[1].arm);
    const std::string& cloth = request.actions[0].pick_object_id;
    ExpectRigidAndSafe(*plan, request, cloth, cloth);
    const DualArmTrajectory& trajectory = plan->trajectory;
    ExpectBothLift(trajectory, options.fold_lift_m);
    // The releases are where the grounded places are, one cloth height above the grasps: each corner lands
    // on its far corner.
    const double release = trajectory.events[2].time_s;
    for (int k = 0; k < 2; ++k) {
      const std::string& arm = verifying_cell_->arms()[k].name;
      const auto scheduled = std::find_if(plan->round.actions.begin(), plan->round.actions.end(),
                                          [&](const ScheduledAction& a) { return a.arm == arm; });
      ASSERT_NE(scheduled, plan->round.actions.end()) << arm;
      const auto action =
          std::find_if(request.actions.begin(), request.actions.end(),
                       [&](const PickPlaceAction& a) { return a.subtask_id == scheduled->subtask_id; });
      ASSERT_NE(action, request.actions.end());
      // A fold's grounded places are one rigid move already (both corners travel the same vector).
      auto planned = plan->planned_actions.find(action->subtask_id);
      if (planned != plan->planned_actions.end()) {
        EXPECT_LT((planned->second.place_position_m - action->place_position_m).norm(), 1e-6) << arm;
      }
      EXPECT_LT((Tip(trajectory, k, release) - action->place_position_m).norm(), 1e-3) << arm;
    }
    // The transport: one arc of the tools' midpoint, fold_arc_height_m * sin(pi s) above the straight line
    // between its ends, s its progress along that line.
    const MotionPhase transport = Phase(trajectory, "transport");
    const Eigen::Vector3d from = Midpoint(trajectory, transport.start_s);
    const Eigen::Vector3d to = Midpoint(trajectory, transport.end_s);
    const Eigen::Vector3d chord = to - from;
    ASSERT_GT(chord.norm(), 0.2);
    double highest = from.z();
    for (double t = transport.start_s; t <= transport.end_s + 1e-12; t += kStepS) {
      const Eigen::Vector3d mid = Midpoint(trajectory, t);
      const double s =
          std::clamp((mid - from).head<2>().dot(chord.head<2>()) / chord.head<2>().squaredNorm(), 0.0, 1.0);
      EXPECT_NEAR(mid.z() - (from.z() + s * chord.z()), options.fold_arc_height_m * std::sin(M_PI * s), 2e-3)
          << "t = " << t;
      highest = std::max(highest, mid.z());
    }
    EXPECT_GT(highest, 0.5 * (from.z() + to.z()) + options.fold_arc_height_m - 2e-3);
  }
}

// The classical grounder reads the tray's yaw half a turn from the oracle's (a symmetric tray): the grasp
// yaws differ by pi. A suction cup grasps at any yaw, and the carry must still plan.
TEST_F(JointCarryFamilyTest, GraspYawsHalfATurnOffStillPlan) {
  for (uint64_t seed : {1000, 1001, 1002}) {
    SCOPED_TRACE(absl::StrCat("carry-tray-to-stand seed ", seed));
    absl::StatusOr<testing::FamilyScene> scene =
        testing::MakeFamilyScene(*planner_, "carry-tray-to-stand", seed);
    ASSERT_TRUE(scene.ok()) << scene.status();
    RoundRequest request = scene->request;
    for (PickPlaceAction& action : request.actions) {
      action.pick_yaw_rad -= M_PI;
      action.place_yaw_rad -= M_PI;
    }
    absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
    ASSERT_TRUE(plan.ok()) << plan.status();
    ExpectRigidAndSafe(*plan, request, request.actions[0].pick_object_id, request.actions[0].place_target_id);
  }
}

TEST_F(JointCarryFamilyTest, AnObstacleInTheCarrysWayRefusesTheGroupNamingIt) {
  absl::StatusOr<testing::FamilyScene> scene =
      testing::MakeFamilyScene(*planner_, "carry-tray-to-stand", 1000);
  ASSERT_TRUE(scene.ok()) << scene.status();
  RoundRequest request = scene->request;
  // A 25 cm post between the tray and the stand: the tray cannot pass over it at the hovers' height.
  const Eigen::Vector3d from =
      0.5 * (request.actions[0].pick_position_m + request.actions[1].pick_position_m);
  const Eigen::Vector3d to =
      0.5 * (request.actions[0].place_position_m + request.actions[1].place_position_m);
  robot::BoxObstacle wall =
      testing::Block("wall", 0.5 * (from.x() + to.x()), 0.5 * (from.y() + to.y()), 0.04);
  wall.size_m = Eigen::Vector3d(0.03, 0.20, 0.25);
  wall.pose_in_world.translation().z() = 0.125;
  request.scene_boxes.push_back(wall);
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition);
  const std::optional<GroupMotionFailure> failure = GroupMotionFailureFromStatus(plan.status());
  ASSERT_TRUE(failure.has_value()) << plan.status();
  // Reaching over the post to the stand, the forearm meets it on the way down to the release already (the
  // place side's IK filter sees the scene boxes); else the carry would, in transport.
  EXPECT_THAT(failure->phase, ::testing::AnyOf("descend_to_place", "transport")) << plan.status();
  EXPECT_EQ(failure->against, "wall") << plan.status();
}

}  // namespace
}  // namespace exs2d::coordinator
