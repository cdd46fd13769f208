// PlanRound and the 12-D planner on the default simulated cell (deploy/cells/sim_default.yaml). Every
// returned trajectory is re-checked by an independent dense check: a separate cell model WITHOUT the
// planner's collision padding, sampled every 0.002 rad (5x finer than the planner's 0.01 rad), with the held
// objects the gripper events imply, and every tool tip inside the cell's safety envelope (the arm gateway's
// test).
#include "services/coordinator/motion/round_planner.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/cell/safety_envelope.h"
#include "common/robot/pose_utils.h"
#include "services/coordinator/motion/joint_space_planner.h"
#include "services/coordinator/motion/test/motion_test_helpers.h"

namespace exs2d::coordinator {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;

using testing::Action;
using testing::Block;
using testing::LoadCell;
using testing::SourcePath;
using testing::Subtask;

class RoundPlannerTest : public testing::RoundPlannerFixture {};

TEST_F(RoundPlannerTest, IndependentPairMovesBothArmsSafely) {
  RoundRequest request;
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  const robot::BoxObstacle blue = Block("blue", 0.30, -0.25);
  request.scene_boxes = {red, blue, Block("green", 0.40, 0.0)};
  request.subtasks = {Subtask("s1"), Subtask("s2")};
  request.actions = {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05)),
                     Action("s2", blue, Eigen::Vector3d(0.40, -0.20, 0.05))};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->round.actions.size(), 2u);
  EXPECT_FALSE(plan->single_arm_fallback);
  EXPECT_EQ(plan->planned_rounds, 1);
  ExpectSafe(plan->trajectory, request);
  for (const ScheduledAction& scheduled : plan->round.actions) {
    const PickPlaceAction& action = scheduled.subtask_id == "s1" ? request.actions[0] : request.actions[1];
    const GripperEvent* grasp = Event(plan->trajectory, scheduled.subtask_id, GripperAction::kGrasp);
    const GripperEvent* release = Event(plan->trajectory, scheduled.subtask_id, GripperAction::kRelease);
    ASSERT_NE(grasp, nullptr);
    ASSERT_NE(release, nullptr);
    EXPECT_EQ(grasp->arm, scheduled.arm);
    EXPECT_LT(grasp->time_s, release->time_s);
    EXPECT_LT((ToolAt(plan->trajectory, scheduled.arm, grasp->time_s) - action.pick_position_m).norm(), 1e-3);
    EXPECT_LT((ToolAt(plan->trajectory, scheduled.arm, release->time_s) - action.place_position_m).norm(),
              1e-3);
  }
  // Ends parked.
  const Eigen::VectorXd end = plan->trajectory.positions.back();
  EXPECT_LT((end.segment(0, 6) - planner_->park_joints(0)).norm(), 1e-9);
  EXPECT_LT((end.segment(6, 6) - planner_->park_joints(1)).norm(), 1e-9);
}

TEST_F(RoundPlannerTest, AStopCheckEndsPlanningWithItsStatusBeforeAnyStage) {
  RoundRequest request;
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  request.scene_boxes = {red};
  request.subtasks = {Subtask("s1")};
  request.actions = {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05))};
  request.arms = ParkedArms();
  int asked = 0;
  request.stop = [&asked] {
    ++asked;
    return absl::CancelledError("the caller cancelled the call");
  };
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kCancelled);
  EXPECT_EQ(asked, 1);  // Asked once, before any stage ran.
  // The same request with a check that lets it go on plans, asking before the first candidate too.
  asked = 0;
  request.stop = [&asked] {
    ++asked;
    return absl::OkStatus();
  };
  plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->round.actions.size(), 1u);
  EXPECT_EQ(asked, 2);
}

TEST_F(RoundPlannerTest, PipelinedStackPlacesSecondOnlyAfterFirstHasCleared) {
  RoundRequest request;
  const robot::BoxObstacle a = Block("a", 0.25, 0.30);
  const robot::BoxObstacle b = Block("b", 0.25, -0.30);
  request.scene_boxes = {a, b};
  // Stack a at (0.38, 0), then b on a.
  request.subtasks = {Subtask("s1"), Subtask("s2", {"s1"})};
  request.actions = {Action("s1", a, Eigen::Vector3d(0.38, 0.0, 0.04)),
                     Action("s2", b, Eigen::Vector3d(0.38, 0.0, 0.08), "a")};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->round.actions.size(), 2u) << plan->reason;
  ASSERT_TRUE(plan->round.pipelined());
  EXPECT_EQ(plan->planned_rounds, 1);
  ExpectSafe(plan->trajectory, request);
  const GripperEvent* first_release = Event(plan->trajectory, "s1", GripperAction::kRelease);
  const GripperEvent* second_grasp = Event(plan->trajectory, "s2", GripperAction::kGrasp);
  const GripperEvent* second_release = Event(plan->trajectory, "s2", GripperAction::kRelease);
  ASSERT_TRUE(first_release && second_grasp && second_release);
  EXPECT_LT(second_grasp->time_s, first_release->time_s) << "the second arm picks while the first places";
  EXPECT_GT(second_release->time_s, first_release->time_s);
  // Until the first arm is back at its place hover, the second arm's tool stays out of the place column.
  const Eigen::Vector3d place = request.actions[1].place_position_m;
  double cleared = first_release->time_s;
  while (cleared < plan->trajectory.duration_s() &&
         ToolAt(plan->trajectory, first_release->arm, cleared).z() <
             request.actions[0].place_position_m.z() + 0.099) {
    cleared += 0.005;
  }
  for (double t = 0.0; t <= cleared; t += 0.005) {
    const Eigen::Vector3d tool = ToolAt(plan->trajectory, second_release->arm, t);
    EXPECT_GT((tool.head<2>() - place.head<2>()).norm(), 0.05) << "second arm over the stack at t = " << t;
  }
}

TEST_F(RoundPlannerTest, PaperGreedyNeverPipelinesTheStack) {
  RoundPlannerOptions options;
  options.joint.timeout_s = 5.0;
  options.scheduler.mode = AllocationMode::kPaperGreedy;
  absl::StatusOr<std::unique_ptr<RoundPlanner>> greedy = RoundPlanner::Create(planning_cell_, options);
  ASSERT_TRUE(greedy.ok());
  RoundRequest request;
  const robot::BoxObstacle a = Block("a", 0.25, 0.30);
  const robot::BoxObstacle b = Block("b", 0.25, -0.30);
  request.scene_boxes = {a, b};
  request.subtasks = {Subtask("s1"), Subtask("s2", {"s1"})};
  request.actions = {Action("s1", a, Eigen::Vector3d(0.38, 0.0, 0.045)),
                     Action("s2", b, Eigen::Vector3d(0.38, 0.0, 0.085), "a")};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = (*greedy)->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->round.actions.size(), 1u);
  EXPECT_EQ(plan->round.actions[0].subtask_id, "s1");
  EXPECT_EQ(plan->planned_rounds, 2);
  EXPECT_EQ(plan->lower_bound.with_pipelining(), 1);
  EXPECT_EQ(plan->lower_bound.no_pipelining(), 2);
  ExpectSafe(plan->trajectory, request);
}

TEST_F(RoundPlannerTest, AnUnreachableSubtaskIsReportedNamingArmAndPoseAndNothingMoves) {
  RoundRequest request;
  const robot::BoxObstacle far = Block("far", 1.40, 0.0);
  request.scene_boxes = {far};
  request.subtasks = {Subtask("s1")};
  request.actions = {Action("s1", far, Eigen::Vector3d(0.3, 0.0, 0.05))};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_TRUE(plan->round.actions.empty());
  EXPECT_TRUE(plan->trajectory.times_s.empty());
  ASSERT_EQ(plan->unplannable.size(), 1u);
  EXPECT_EQ(plan->unplannable[0].subtask_id, "s1");
  EXPECT_THAT(plan->unplannable[0].reason, HasSubstr("ready subtask \"s1\" is unreachable"));
  EXPECT_THAT(plan->unplannable[0].reason, HasSubstr("left (1.400"));
  EXPECT_THAT(plan->unplannable[0].reason, HasSubstr("right (1.400"));
}

TEST_F(RoundPlannerTest, AnUnreachableSubtaskDoesNotSinkTheRoundTheRestIsPlanned) {
  // s1's block lies out of both arms' reach; s3 waits on s1; s2 is reachable and independent.
  RoundRequest request;
  const robot::BoxObstacle far = Block("far", 1.40, 0.0);
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  request.scene_boxes = {far, red};
  request.subtasks = {Subtask("s1"), Subtask("s2"), Subtask("s3", {"s1"})};
  request.actions = {Action("s1", far, Eigen::Vector3d(0.3, 0.0, 0.05)),
                     Action("s2", red, Eigen::Vector3d(0.40, 0.20, 0.05))};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->round.actions.size(), 1u);
  EXPECT_EQ(plan->round.actions[0].subtask_id, "s2");
  ExpectSafe(plan->trajectory, request);
  ASSERT_EQ(plan->unplannable.size(), 1u);
  EXPECT_EQ(plan->unplannable[0].subtask_id, "s1");
  EXPECT_THAT(plan->unplannable[0].reason, HasSubstr("is unreachable"));
  // s3 is not reported: it is not ready, it waits on s1.
}

TEST_F(RoundPlannerTest, PairThatCollidesFallsBackToOneArmWithTheOtherParked) {
  RoundRequest request;
  const robot::BoxObstacle a = Block("a", 0.32, 0.03);
  const robot::BoxObstacle b = Block("b", 0.32, -0.03);
  request.scene_boxes = {a, b};
  request.subtasks = {Subtask("s1"), Subtask("s2")};
  // Both place at nearly the same spot: the arms cannot release there together.
  request.actions = {Action("s1", a, Eigen::Vector3d(0.42, 0.01, 0.05)),
                     Action("s2", b, Eigen::Vector3d(0.42, -0.01, 0.05))};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->round.actions.size(), 1u);
  EXPECT_TRUE(plan->single_arm_fallback);
  EXPECT_FALSE(plan->reason.empty());
  ExpectSafe(plan->trajectory, request);
  const int idle = plan->round.actions[0].arm == "left" ? 1 : 0;
  for (const Eigen::VectorXd& q : plan->trajectory.positions) {
    EXPECT_LT((q.segment(6 * idle, 6) - planner_->park_joints(idle)).norm(), 1e-9);
  }
}

TEST_F(RoundPlannerTest, UnavailableArmNeverMoves) {
  RoundRequest request;
  const robot::BoxObstacle a = Block("a", 0.30, 0.0);
  request.scene_boxes = {a};
  request.subtasks = {Subtask("s1")};
  request.actions = {Action("s1", a, Eigen::Vector3d(0.40, 0.1, 0.05))};
  request.arms = ParkedArms();
  request.arms[0].available = false;
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->round.actions.size(), 1u);
  EXPECT_EQ(plan->round.actions[0].arm, "right");
  for (const Eigen::VectorXd& q : plan->trajectory.positions) {
    EXPECT_LT((q.segment(0, 6) - request.arms[0].joints_rad).norm(), 1e-12);
  }
  ExpectSafe(plan->trajectory, request);
}

// A faulted arm froze where it stopped, and the block it dropped rests against its suction cup: the other
// arm still plans (without that box against the frozen arm, no plan could start), and the frozen arm never
// moves.
TEST_F(RoundPlannerTest, ABoxAgainstAFaultedArmDoesNotBlockTheOtherArm) {
  RoundRequest request;
  request.arms = ParkedArms();
  request.arms[0].available = false;
  const Eigen::Vector3d tip =
      planning_cell_->arms()[0].ToolPoseInWorld(request.arms[0].joints_rad).translation();
  robot::BoxObstacle dropped;
  dropped.name = "dropped";
  dropped.pose_in_world = robot::MakePoseXyzYaw(tip - Eigen::Vector3d(0, 0, 0.015), 0.0);
  dropped.size_m = Eigen::Vector3d(0.04, 0.04, 0.04);  // Overlaps the cup by 5 mm.
  const robot::BoxObstacle a = Block("a", 0.30, -0.10);
  request.scene_boxes = {dropped, a};
  request.subtasks = {Subtask("s1")};
  request.actions = {Action("s1", a, Eigen::Vector3d(0.40, -0.15, 0.04))};
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->round.actions.size(), 1u);
  EXPECT_EQ(plan->round.actions[0].arm, "right");
  for (const Eigen::VectorXd& q : plan->trajectory.positions) {
    EXPECT_LT((q.segment(0, 6) - request.arms[0].joints_rad).norm(), 1e-12);
  }
  RoundRequest without_dropped = request;
  without_dropped.scene_boxes = {a};
  ExpectSafe(plan->trajectory, without_dropped);

  // With both arms available that contact is a real collision of the start state.
  request.arms[0].available = true;
  EXPECT_FALSE(planner_->PlanRound(request).ok());
}

// A plank the faulted arm dropped rests against its suction cup and reaches diagonally across the table: it
// is no collision for the frozen arm, but the working arm must not be planned through it. A place whose hover
// lies inside the plank is refused, naming it, while the same block placed clear of it is planned.
TEST_F(RoundPlannerTest, TheWorkingArmStillAvoidsABoxTheFaultedArmTouches) {
  RoundRequest request;
  request.arms = ParkedArms();
  request.arms[0].available = false;
  const Eigen::Vector3d tip =
      planning_cell_->arms()[0].ToolPoseInWorld(request.arms[0].joints_rad).translation();
  const Eigen::Vector2d far_end(0.40, -0.10);
  const Eigen::Vector2d along = far_end - tip.head<2>();
  robot::BoxObstacle plank;
  plank.name = "plank";
  plank.size_m = Eigen::Vector3d(along.norm() + 0.04, 0.06, 0.02);
  // Its top 5 mm above the tool tip (into the cup), from 2 cm behind the tip to 2 cm past far_end.
  const Eigen::Vector2d centre = 0.5 * (tip.head<2>() + far_end);
  plank.pose_in_world = robot::MakePoseXyzYaw(Eigen::Vector3d(centre.x(), centre.y(), tip.z() - 0.005),
                                              std::atan2(along.y(), along.x()));
  const robot::BoxObstacle a = Block("a", 0.30, -0.25);
  request.scene_boxes = {plank, a};
  request.subtasks = {Subtask("s1")};
  // Released in the air under the plank: the place hover, 0.10 m higher, is inside it.
  const Eigen::Vector2d under = tip.head<2>() + 0.9 * along;
  request.actions = {Action("s1", a, Eigen::Vector3d(under.x(), under.y(), tip.z() - 0.105))};
  absl::StatusOr<RoundPlan> through = planner_->PlanRound(request);
  ASSERT_TRUE(through.ok()) << through.status();
  EXPECT_TRUE(through->round.actions.empty());
  ASSERT_EQ(through->unplannable.size(), 1u);
  EXPECT_EQ(through->unplannable[0].subtask_id, "s1");
  EXPECT_THAT(through->unplannable[0].reason, HasSubstr("plank"));

  request.actions = {Action("s1", a, Eigen::Vector3d(0.40, -0.30, 0.04))};
  absl::StatusOr<RoundPlan> clear = planner_->PlanRound(request);
  ASSERT_TRUE(clear.ok()) << clear.status();
  ASSERT_EQ(clear->round.actions.size(), 1u);
  EXPECT_EQ(clear->round.actions[0].arm, "right");
  for (const Eigen::VectorXd& q : clear->trajectory.positions) {
    EXPECT_LT((q.segment(0, 6) - request.arms[0].joints_rad).norm(), 1e-12);
  }
}

// Perception reads the block's top 0.5 mm low, so at its grasp and release the held box dips into the table.
// Resting on its support is not a collision; without the support clearance the failure names the bodies.
TEST_F(RoundPlannerTest, HeldBoxRestingOnItsSupportIsNotACollision) {
  RoundRequest request;
  robot::BoxObstacle low = Block("low", 0.30, 0.10);
  low.pose_in_world.translation().z() -= 0.0005;
  request.scene_boxes = {low, Block("other", 0.42, -0.10)};
  request.subtasks = {Subtask("s1")};
  request.actions = {Action("s1", low, Eigen::Vector3d(0.40, 0.12, 0.0395))};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ExpectSafe(plan->trajectory, request);

  RoundPlannerOptions options = planner_->options();
  options.support_clearance_m = 0.0;
  absl::StatusOr<std::unique_ptr<RoundPlanner>> strict = RoundPlanner::Create(planning_cell_, options);
  ASSERT_TRUE(strict.ok()) << strict.status();
  // Reported for its subtask, typed (the round itself is not an error).
  plan = (*strict)->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_TRUE(plan->round.actions.empty());
  ASSERT_EQ(plan->unplannable.size(), 1u);
  EXPECT_THAT(plan->unplannable[0].reason, HasSubstr("pick ascent"));
  EXPECT_THAT(plan->unplannable[0].reason, HasSubstr("/held:low / table"));
  ASSERT_TRUE(plan->unplannable[0].failure.has_value());
  EXPECT_EQ(plan->unplannable[0].failure->phase, ActionPhase::kPickAscent);
  EXPECT_EQ(plan->unplannable[0].failure->against, Obstruction::kEnvironment);
  EXPECT_EQ(plan->unplannable[0].failure->obstacle, "table");
}

// Bounding boxes of flat pieces side by side overlap at rest although the pieces do not: the neighbour must
// not block the vertical lift (the arm itself is still kept clear of it), but an object under the place spot
// still blocks the place.
TEST_F(RoundPlannerTest, NeighbourTouchingFromTheSideDoesNotBlockTheLift) {
  RoundRequest request;
  robot::BoxObstacle piece;
  piece.name = "piece";
  piece.pose_in_world = robot::MakePoseXyzYaw(Eigen::Vector3d(0.30, 0.05, 0.01), 0.0);
  piece.size_m = Eigen::Vector3d(0.05, 0.05, 0.02);
  robot::BoxObstacle neighbour = piece;
  neighbour.name = "neighbour";
  neighbour.pose_in_world = robot::MakePoseXyzYaw(Eigen::Vector3d(0.30, 0.05 + 0.045, 0.01), 0.0);
  neighbour.size_m = Eigen::Vector3d(0.05, 0.05, 0.02);  // Overlaps the piece's box by 5 mm.
  request.scene_boxes = {piece, neighbour};
  request.subtasks = {Subtask("s1")};
  request.actions = {Action("s1", piece, Eigen::Vector3d(0.40, -0.10, 0.02))};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  RoundRequest without_neighbour = request;
  without_neighbour.scene_boxes = {piece};
  ExpectSafe(plan->trajectory, without_neighbour);
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> arms_only =
      verifying_cell_->MakeCollisionChecker({neighbour}, {});
  ASSERT_TRUE(arms_only.ok());
  for (double t = 0.0; t <= plan->trajectory.duration_s(); t += 0.002) {
    ASSERT_TRUE((*arms_only)->IsCollisionFree(plan->trajectory.PositionAt(t)))
        << "arm hits neighbour at " << t;
  }

  // The same object released onto an occupied spot.
  robot::BoxObstacle occupied = Block("occupied", 0.40, -0.10, 0.02);
  request.scene_boxes.push_back(occupied);
  plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_TRUE(plan->round.actions.empty());
  ASSERT_EQ(plan->unplannable.size(), 1u);
  EXPECT_THAT(plan->unplannable[0].reason, HasSubstr("place descent"));
  EXPECT_THAT(plan->unplannable[0].reason, HasSubstr("held:piece / occupied"));
  ASSERT_TRUE(plan->unplannable[0].failure.has_value());
  EXPECT_EQ(plan->unplannable[0].failure->phase, ActionPhase::kPlaceDescent);
  EXPECT_EQ(plan->unplannable[0].failure->against, Obstruction::kSceneObject);
  EXPECT_EQ(plan->unplannable[0].failure->obstacle, "occupied");
}

TEST_F(RoundPlannerTest, RejectsMalformedRequests) {
  RoundRequest request;
  request.subtasks = {Subtask("s1")};
  request.arms = ParkedArms();
  EXPECT_THAT(planner_->PlanRound(request).status().message(), HasSubstr("has no action"));
  request.actions = {Action("zz", Block("x", 0.3, 0), Eigen::Vector3d(0.3, 0, 0.05))};
  EXPECT_EQ(planner_->PlanRound(request).status().code(), absl::StatusCode::kInvalidArgument);
  request.actions = {Action("s1", Block("x", 0.3, 0), Eigen::Vector3d(0.3, 0, 0.05))};
  request.arms[1].joints_rad = Eigen::VectorXd::Zero(3);
  EXPECT_THAT(planner_->PlanRound(request).status().message(), HasSubstr("arms[1].joints_rad"));
  // Issue 17 point 10: an unknown arm is NOT_FOUND, as in the arm gateway's RPCs.
  request.arms[1].name = "middle";
  EXPECT_EQ(planner_->PlanRound(request).status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(planner_->PlanRound(request).status().message(), HasSubstr("arms[1].name: unknown arm"));
}

class JointSpacePlannerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cell_ = LoadCell(0.0);
    limits_.lower.resize(12);
    limits_.upper.resize(12);
    for (int k = 0; k < 2; ++k) {
      limits_.lower.segment(6 * k, 6) = cell_->arms()[k].robot->lower_limits();
      limits_.upper.segment(6 * k, 6) = cell_->arms()[k].robot->upper_limits();
    }
    home_.resize(12);
    home_ << cell_->arms()[0].park_joints, cell_->arms()[1].park_joints;
  }
  // A seeded search for a left-arm start and goal, both free, whose straight segment hits the pillar: the
  // planner must then detour (the direct shortcut is not available).
  bool FindBlockedQuery(const robot::CellCollisionChecker& checker, Eigen::VectorXd* start,
                        Eigen::VectorXd* goal) {
    std::mt19937 rng(7);
    bool found = false;
    for (int attempt = 0; attempt < 20000 && !found; ++attempt) {
      Eigen::VectorXd a = home_, b = home_;
      for (int j = 0; j < 6; ++j) {
        std::uniform_real_distribution<double> joint(std::max(limits_.lower[j], home_[j] - 1.5),
                                                     std::min(limits_.upper[j], home_[j] + 1.5));
        a[j] = joint(rng);
        b[j] = joint(rng);
      }
      if (!checker.IsCollisionFree(a.data()) || !checker.IsCollisionFree(b.data())) continue;
      bool blocked = false;
      for (int s = 0; s <= 200 && !blocked; ++s) {
        const Eigen::VectorXd q = a + (s / 200.0) * (b - a);
        absl::StatusOr<robot::CollisionReport> report = checker.Check(q, true);
        for (const robot::CollisionContact& contact : report->contacts) {
          blocked = blocked || contact.body_a == "pillar" || contact.body_b == "pillar";
        }
        if (!report->contacts.empty() && !blocked) break;  // Blocked by something else: try another pair.
      }
      if (blocked) {
        *start = a;
        *goal = b;
        found = true;
      }
    }
    return found;
  }

  static robot::BoxObstacle Pillar() {
    robot::BoxObstacle pillar;
    pillar.name = "pillar";
    pillar.pose_in_world = robot::MakePoseXyzYaw(Eigen::Vector3d(0.32, 0.25, 0.25), 0.0);
    pillar.size_m = Eigen::Vector3d(0.08, 0.08, 0.50);
    return pillar;
  }

  std::shared_ptr<const cell::CellModel> cell_;
  JointLimits limits_;
  Eigen::VectorXd home_;
};

TEST_F(JointSpacePlannerTest, RrtConnectPlansAroundAPillar) {
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker =
      cell_->MakeCollisionChecker({Pillar()});
  ASSERT_TRUE(checker.ok());
  Eigen::VectorXd start, goal;
  const bool found = FindBlockedQuery(**checker, &start, &goal);
  ASSERT_TRUE(found);
  for (const std::string name : {"rrt_connect"}) {
    JointPlannerOptions options;
    options.planner = name;
    options.timeout_s = 5.0;
    absl::StatusOr<std::unique_ptr<JointSpacePlanner>> planner = JointSpacePlanner::Create(limits_, options);
    ASSERT_TRUE(planner.ok()) << planner.status();
    absl::StatusOr<std::vector<Eigen::VectorXd>> path = (*planner)->Plan(**checker, start, goal);
    ASSERT_TRUE(path.ok()) << name << ": " << path.status();
    EXPECT_GT(path->size(), 2u) << name << " must detour";
    EXPECT_EQ((path->front() - start).norm(), 0.0);
    EXPECT_EQ((path->back() - goal).norm(), 0.0);
    for (size_t i = 1; i < path->size(); ++i) {
      const Eigen::VectorXd& a = (*path)[i - 1];
      const Eigen::VectorXd& b = (*path)[i];
      const int steps = std::max(1, static_cast<int>((b - a).cwiseAbs().maxCoeff() / 0.002));
      for (int s = 0; s <= steps; ++s) {
        const Eigen::VectorXd q = a + (static_cast<double>(s) / steps) * (b - a);
        ASSERT_TRUE((*checker)->IsCollisionFree(q.data())) << name << " edge " << i;
      }
    }
  }
}

// A faulted arm cannot be commanded: with its joints frozen, the detour around the pillar moves only the left
// arm (unfrozen, RRTConnect also samples the right arm's joints and the waypoints between move it).
TEST_F(JointSpacePlannerTest, FrozenJointsNeverMoveOnADetour) {
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker =
      cell_->MakeCollisionChecker({Pillar()});
  ASSERT_TRUE(checker.ok());
  Eigen::VectorXd start, goal;
  ASSERT_TRUE(FindBlockedQuery(**checker, &start, &goal));
  JointPlannerOptions options;
  options.timeout_s = 5.0;
  absl::StatusOr<std::unique_ptr<JointSpacePlanner>> planner = JointSpacePlanner::Create(limits_, options);
  ASSERT_TRUE(planner.ok()) << planner.status();
  std::vector<bool> frozen(12, false);
  for (int j = 6; j < 12; ++j) frozen[j] = true;

  absl::StatusOr<std::vector<Eigen::VectorXd>> path = (*planner)->Plan(**checker, start, goal, frozen);
  ASSERT_TRUE(path.ok()) << path.status();
  EXPECT_GT(path->size(), 2u) << "must detour";
  for (const Eigen::VectorXd& q : *path) EXPECT_EQ((q.segment(6, 6) - start.segment(6, 6)).norm(), 0.0);

  Eigen::VectorXd moved = goal;
  moved[8] += 0.1;
  absl::StatusOr<std::vector<Eigen::VectorXd>> refused = (*planner)->Plan(**checker, start, moved, frozen);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(refused.status().message(), HasSubstr("goal[8]: joint is frozen"));
  EXPECT_EQ((*planner)->Plan(**checker, start, goal, std::vector<bool>(3, true)).status().code(),
            absl::StatusCode::kInvalidArgument);
}

// The gateway refuses a waypoint whose tool tip leaves the cell's safety envelope. A seeded left-arm query
// whose direct segment is collision-free but swings the tool out of the envelope: the planner with the
// envelope checker must detour, and a dense re-check (0.002 rad, the gateway's own test on both tool tips)
// finds every state inside.
TEST_F(JointSpacePlannerTest, FreeSpacePathStaysInsideTheSafetyEnvelope) {
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> plain = cell_->MakeCollisionChecker();
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> enveloped =
      cell_->MakeCollisionChecker({}, {}, cell_->WithSafetyEnvelope());
  ASSERT_TRUE(plain.ok() && enveloped.ok());
  const cell::CellConfig& config = cell_->config();
  auto inside = [&](const Eigen::VectorXd& q) {
    for (int k = 0; k < 2; ++k) {
      if (!cell::ToolTipInsideEnvelope(config,
                                       cell_->arms()[k].ToolPoseInWorld(q.segment(6 * k, 6)).translation()))
        return false;
    }
    return true;
  };
  std::mt19937 rng(11);
  Eigen::VectorXd start, goal;
  bool found = false;
  for (int attempt = 0; attempt < 20000 && !found; ++attempt) {
    Eigen::VectorXd a = home_, b = home_;
    for (int j = 0; j < 6; ++j) {
      std::uniform_real_distribution<double> joint(std::max(limits_.lower[j], home_[j] - 1.5),
                                                   std::min(limits_.upper[j], home_[j] + 1.5));
      a[j] = joint(rng);
      b[j] = joint(rng);
    }
    if (!(*enveloped)->IsCollisionFree(a.data()) || !(*enveloped)->IsCollisionFree(b.data())) continue;
    bool collision_free = true;
    bool leaves = false;
    for (int s = 0; s <= 400 && collision_free; ++s) {
      const Eigen::VectorXd q = a + (s / 400.0) * (b - a);
      collision_free = (*plain)->IsCollisionFree(q.data());
      leaves = leaves || !inside(q);
    }
    if (collision_free && leaves) {
      start = a;
      goal = b;
      found = true;
    }
  }
  ASSERT_TRUE(found) << "no query whose direct segment leaves the envelope";
  JointPlannerOptions options;
  options.timeout_s = 5.0;
  absl::StatusOr<std::unique_ptr<JointSpacePlanner>> planner = JointSpacePlanner::Create(limits_, options);
  ASSERT_TRUE(planner.ok());
  // Without the envelope the direct segment is returned as it is.
  absl::StatusOr<std::vector<Eigen::VectorXd>> direct = (*planner)->Plan(**plain, start, goal);
  ASSERT_TRUE(direct.ok()) << direct.status();
  EXPECT_EQ(direct->size(), 2u);
  absl::StatusOr<std::vector<Eigen::VectorXd>> path = (*planner)->Plan(**enveloped, start, goal);
  ASSERT_TRUE(path.ok()) << path.status();
  EXPECT_GT(path->size(), 2u);
  EXPECT_EQ((path->front() - start).norm(), 0.0);
  EXPECT_EQ((path->back() - goal).norm(), 0.0);
  for (size_t i = 1; i < path->size(); ++i) {
    const Eigen::VectorXd& a = (*path)[i - 1];
    const Eigen::VectorXd& b = (*path)[i];
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / 0.002)));
    for (int s = 0; s <= steps; ++s) {
      const Eigen::VectorXd q = a + (static_cast<double>(s) / steps) * (b - a);
      ASSERT_TRUE(inside(q)) << "edge " << i << " step " << s;
      ASSERT_TRUE((*plain)->IsCollisionFree(q.data())) << "edge " << i << " step " << s;
    }
  }
}

TEST_F(RoundPlannerTest, ParkOutsideTheSafetyEnvelopeIsRejected) {
  RoundPlannerOptions options;
  // The left arm turned back (within its joint limits): its tool tip is behind the envelope.
  Eigen::VectorXd behind(6);
  behind << 2.8, -kPi / 2, kPi / 2, -kPi / 2, -kPi / 2, 0;
  options.park_joints["left"] = behind;
  absl::StatusOr<std::unique_ptr<RoundPlanner>> planner = RoundPlanner::Create(planning_cell_, options);
  ASSERT_FALSE(planner.ok());
  EXPECT_EQ(planner.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(planner.status().message(), HasSubstr("options.park_joints[left]"));
  EXPECT_THAT(planner.status().message(), HasSubstr("safety envelope"));
}

TEST_F(RoundPlannerTest, StartOutsideTheSafetyEnvelopeIsAFailedPrecondition) {
  RoundRequest request;
  const robot::BoxObstacle red = Block("red", 0.30, 0.25);
  request.scene_boxes = {red};
  request.subtasks = {Subtask("s1")};
  request.actions = {Action("s1", red, Eigen::Vector3d(0.40, 0.20, 0.05))};
  request.arms = ParkedArms();
  request.arms[1].joints_rad << -2.8, -kPi / 2, kPi / 2, -kPi / 2, -kPi / 2, 0;  // Right arm turned back.
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(plan.status().message(), HasSubstr("arm right"));
  EXPECT_THAT(plan.status().message(), HasSubstr("safety envelope"));
}

TEST_F(JointSpacePlannerTest, RrtStarIsSelectableByName) {
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker = cell_->MakeCollisionChecker();
  ASSERT_TRUE(checker.ok());
  JointPlannerOptions options;
  options.planner = "rrt_star";
  options.timeout_s = 0.2;
  absl::StatusOr<std::unique_ptr<JointSpacePlanner>> planner = JointSpacePlanner::Create(limits_, options);
  ASSERT_TRUE(planner.ok()) << planner.status();
  Eigen::VectorXd goal = home_;
  goal[0] += 0.3;
  absl::StatusOr<std::vector<Eigen::VectorXd>> path = (*planner)->Plan(**checker, home_, goal);
  ASSERT_TRUE(path.ok()) << path.status();
  EXPECT_EQ((path->back() - goal).norm(), 0.0);
}

TEST_F(JointSpacePlannerTest, NoTimeIsDeadlineExceeded) {
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker =
      cell_->MakeCollisionChecker({Pillar()});
  ASSERT_TRUE(checker.ok());
  Eigen::VectorXd start, goal;
  ASSERT_TRUE(FindBlockedQuery(**checker, &start, &goal));
  JointPlannerOptions options;
  options.timeout_s = 1e-9;
  absl::StatusOr<std::unique_ptr<JointSpacePlanner>> planner = JointSpacePlanner::Create(limits_, options);
  ASSERT_TRUE(planner.ok());
  EXPECT_EQ((*planner)->Plan(**checker, start, goal).status().code(), absl::StatusCode::kDeadlineExceeded);
}

TEST_F(JointSpacePlannerTest, MapsFailuresToStatusCodes) {
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker = cell_->MakeCollisionChecker();
  ASSERT_TRUE(checker.ok());
  JointPlannerOptions options;
  options.planner = "prm_nope";
  EXPECT_EQ(JointSpacePlanner::Create(limits_, options).status().code(), absl::StatusCode::kInvalidArgument);
  options.planner = "rrt_connect";
  absl::StatusOr<std::unique_ptr<JointSpacePlanner>> planner = JointSpacePlanner::Create(limits_, options);
  ASSERT_TRUE(planner.ok());
  EXPECT_EQ((*planner)->Plan(**checker, Eigen::VectorXd::Zero(3), home_).status().code(),
            absl::StatusCode::kInvalidArgument);
  // Arm folded into the table.
  Eigen::VectorXd into_table = home_;
  into_table[1] = 0.0;
  into_table[2] = 1.5;
  if ((*checker)->IsCollisionFree(into_table.data())) GTEST_SKIP() << "pose unexpectedly free";
  EXPECT_EQ((*planner)->Plan(**checker, into_table, home_).status().code(),
            absl::StatusCode::kFailedPrecondition);
  absl::StatusOr<std::vector<Eigen::VectorXd>> to_table = (*planner)->Plan(**checker, home_, into_table);
  EXPECT_EQ(to_table.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(to_table.status().message(), HasSubstr("table"));
}

}  // namespace
}  // namespace exs2d::coordinator
