// Relay (handoff) points, relay rounds (a ready subtask, and a pipelined stack block) and staggered pairs on
// the default simulated cell (deploy/cells/sim_default.yaml). Every trajectory is re-checked as in
// round_planner_test.cc: a separate cell model WITHOUT the planner's collision padding, sampled every 0.002
// rad, with the held objects the gripper events imply, joint and speed limits.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/robot/pose_utils.h"
#include "services/coordinator/motion/relay_point.h"
#include "services/coordinator/motion/round_planner.h"
#include "services/coordinator/motion/test/motion_test_helpers.h"

namespace exs2d::coordinator {
namespace {

using ::testing::HasSubstr;

using testing::Action;
using testing::Block;
using testing::LoadCell;
using testing::SourcePath;
using testing::Subtask;

// Footprints (xy, axis-aligned boxes here) overlap, grown by `margin`.
bool FootprintsOverlap(const robot::BoxObstacle& box, const Eigen::Vector3d& centre,
                       const Eigen::Vector3d& size, double margin) {
  const Eigen::Vector3d d = box.pose_in_world.translation() - centre;
  return std::abs(d.x()) < 0.5 * (box.size_m.x() + size.x()) + margin &&
         std::abs(d.y()) < 0.5 * (box.size_m.y() + size.y()) + margin;
}

class RelayRoundTest : public testing::RoundPlannerFixture {
 protected:
  // Reachability of a top-down pose (hover 0.10 m above and at it) by one arm, with an IK filter of the arm's
  // own links and the table only (no other arm).
  bool Reaches(int arm, const Eigen::Vector3d& position) const {
    absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker =
        verifying_cell_->MakeCollisionChecker();
    EXPECT_TRUE(checker.ok());
    std::shared_ptr<const robot::CellCollisionChecker> shared(std::move(*checker));
    Eigen::VectorXd start(12);
    start << planner_->park_joints(0), planner_->park_joints(1);
    const int offset = 6 * arm;
    robot::IkAcceptFn accept = [shared, start, offset](const Eigen::VectorXd& q) {
      Eigen::VectorXd state = start;
      state.segment(offset, 6) = q;
      return shared->IsCollisionFree(state.data());
    };
    return ReachesTopDown(verifying_cell_->arms()[arm], position, 0.0, 0.10, planner_->park_joints(arm),
                          accept);
  }
};

// The block at the far left edge, its place at the far right edge.
constexpr double kPickY = 0.42;
constexpr double kPlaceY = -0.42;

TEST_F(RelayRoundTest, SceneNeedsAHandoff) {
  const Eigen::Vector3d pick(0.30, kPickY, 0.04);
  const Eigen::Vector3d place(0.30, kPlaceY, 0.05);
  EXPECT_TRUE(Reaches(0, pick));
  EXPECT_FALSE(Reaches(1, pick));
  EXPECT_FALSE(Reaches(0, place));
  EXPECT_TRUE(Reaches(1, place));
}

TEST_F(RelayRoundTest, RelayLegOnTheGiverThenFinalLegOnTheTaker) {
  const robot::BoxObstacle red = Block("red", 0.30, kPickY);
  const robot::BoxObstacle bowl = Block("bowl", 0.30, kPlaceY, 0.03);
  // A box in the middle of the band: the relay point must avoid it.
  const robot::BoxObstacle middle = Block("middle", 0.30, 0.0, 0.06);
  RoundRequest request;
  request.scene_boxes = {red, bowl, middle};
  request.subtasks = {Subtask("s1")};
  request.actions = {Action("s1", red, Eigen::Vector3d(0.30, kPlaceY, 0.07), "bowl")};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->round.actions.size(), 1u);
  const ScheduledAction& leg = plan->round.actions[0];
  EXPECT_EQ(leg.arm, "left");
  EXPECT_TRUE(leg.relay());
  EXPECT_FALSE(plan->single_arm_fallback) << plan->reason;
  EXPECT_EQ(plan->planned_rounds, 2);
  EXPECT_EQ(plan->lower_bound.with_pipelining(), 2);
  ASSERT_EQ(plan->relay_actions.count("s1"), 1u);
  const PickPlaceAction& relay = plan->relay_actions.at("s1");
  const Eigen::Vector3d point = relay.place_position_m;
  // On the table with the tool at the block's top, same yaw as the pick, both arms reach it, free of boxes.
  EXPECT_NEAR(point.z(), 0.04, 1e-9);
  EXPECT_NEAR(relay.place_yaw_rad, request.actions[0].pick_yaw_rad, 1e-12);
  EXPECT_TRUE(Reaches(0, point));
  EXPECT_TRUE(Reaches(1, point));
  for (const robot::BoxObstacle& box : {bowl, middle}) {
    EXPECT_FALSE(FootprintsOverlap(box, point, red.size_m, 0.0)) << box.name;
  }
  EXPECT_GT(point.x(), 0.14);
  EXPECT_LT(point.x(), 0.49);
  // Close to the segment pick -> place (x = 0.30): the detour around the middle box is short.
  EXPECT_LT(std::abs(point.x() - 0.30), 0.10);
  const GripperEvent* release = Event(plan->trajectory, "s1", GripperAction::kRelease);
  ASSERT_NE(release, nullptr);
  EXPECT_EQ(release->arm, "left");
  EXPECT_LT((ToolAt(plan->trajectory, "left", release->time_s) - point).norm(), 1e-3);
  RoundRequest executed = request;
  executed.actions = {relay};
  ExpectSafe(plan->trajectory, executed);

  // Deterministic.
  absl::StatusOr<RoundPlan> again = planner_->PlanRound(request);
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ((again->relay_actions.at("s1").place_position_m - point).norm(), 0.0);

  // Next observation: the block rests at the relay point; the same subtask is an ordinary one for right.
  const robot::BoxObstacle moved = Block("red", point.x(), point.y());
  RoundRequest second = request;
  second.scene_boxes = {moved, bowl, middle};
  second.actions = {Action("s1", moved, request.actions[0].place_position_m, "bowl")};
  absl::StatusOr<RoundPlan> final_plan = planner_->PlanRound(second);
  ASSERT_TRUE(final_plan.ok()) << final_plan.status();
  ASSERT_EQ(final_plan->round.actions.size(), 1u);
  EXPECT_EQ(final_plan->round.actions[0].arm, "right");
  EXPECT_FALSE(final_plan->round.actions[0].relay());
  EXPECT_TRUE(final_plan->relay_actions.empty());
  EXPECT_EQ(final_plan->planned_rounds, 1);
  ExpectSafe(final_plan->trajectory, second);
}

TEST_F(RelayRoundTest, RelayLegPairsWithTheOtherArmsSubtask) {
  const robot::BoxObstacle red = Block("red", 0.30, kPickY);
  const robot::BoxObstacle blue = Block("blue", 0.25, -0.30);
  RoundRequest request;
  request.scene_boxes = {red, blue};
  request.subtasks = {Subtask("s1"), Subtask("s2")};
  request.actions = {Action("s1", red, Eigen::Vector3d(0.30, kPlaceY, 0.05)),
                     Action("s2", blue, Eigen::Vector3d(0.40, -0.25, 0.05))};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->round.actions.size(), 2u) << plan->reason;
  EXPECT_EQ(plan->round.actions[0].arm, "left");
  EXPECT_TRUE(plan->round.actions[0].relay());
  EXPECT_EQ(plan->round.actions[1].subtask_id, "s2");
  EXPECT_FALSE(plan->round.actions[1].relay());
  RoundRequest executed = request;
  executed.actions[0] = plan->relay_actions.at("s1");
  ExpectSafe(plan->trajectory, executed);
}

// A stack on the far right: s1 (right only) puts the base, s2's block lies on the far left. s2 is not ready,
// but its relay leg runs now on left, pipelined after s1 (its release waits for s1's).
TEST_F(RelayRoundTest, RelayLegOfTheNextStackBlockIsPipelined) {
  const robot::BoxObstacle base = Block("base", 0.25, -0.30);
  const robot::BoxObstacle top = Block("top", 0.30, kPickY);
  RoundRequest request;
  request.scene_boxes = {base, top};
  request.subtasks = {Subtask("s1"), Subtask("s2", {"s1"})};
  request.actions = {Action("s1", base, Eigen::Vector3d(0.30, kPlaceY, 0.045)),
                     Action("s2", top, Eigen::Vector3d(0.30, kPlaceY, 0.085), "base")};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->round.actions.size(), 2u) << plan->reason;
  const ScheduledAction* relay = nullptr;
  for (const ScheduledAction& action : plan->round.actions) {
    if (action.relay()) relay = &action;
  }
  ASSERT_NE(relay, nullptr);
  EXPECT_EQ(relay->subtask_id, "s2");
  EXPECT_EQ(relay->arm, "left");
  EXPECT_EQ(relay->place_after_subtask_id, "s1");
  EXPECT_EQ(plan->planned_rounds, 2);
  RoundRequest executed = request;
  executed.actions[1] = plan->relay_actions.at("s2");
  ExpectSafe(plan->trajectory, executed);
  const GripperEvent* base_release = Event(plan->trajectory, "s1", GripperAction::kRelease);
  const GripperEvent* relay_release = Event(plan->trajectory, "s2", GripperAction::kRelease);
  ASSERT_TRUE(base_release && relay_release);
  EXPECT_GT(relay_release->time_s, base_release->time_s);
}

TEST_F(RelayRoundTest, NoFreeRelayPointMakesTheSubtaskUnplannableWithAClearMessage) {
  const robot::BoxObstacle red = Block("red", 0.30, kPickY);
  // A slab over the whole band both arms reach (0.04 m high, a block cannot be put on the table there).
  robot::BoxObstacle slab;
  slab.name = "slab";
  slab.pose_in_world = robot::MakePoseXyzYaw(Eigen::Vector3d(0.315, 0.0, 0.005), 0.0);
  slab.size_m = Eigen::Vector3d(0.40, 0.60, 0.01);
  RoundRequest request;
  request.scene_boxes = {red, slab};
  request.subtasks = {Subtask("s1")};
  request.actions = {Action("s1", red, Eigen::Vector3d(0.30, kPlaceY, 0.05))};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_TRUE(plan->round.actions.empty());
  EXPECT_TRUE(plan->trajectory.times_s.empty());
  ASSERT_EQ(plan->unplannable.size(), 1u);
  EXPECT_EQ(plan->unplannable[0].subtask_id, "s1");
  EXPECT_THAT(plan->unplannable[0].reason, HasSubstr("is unreachable"));
  EXPECT_THAT(plan->unplannable[0].reason, HasSubstr("no relay point for a handoff from left to right"));
  EXPECT_THAT(plan->unplannable[0].reason, HasSubstr("0 reached by both arms"));
}

TEST(RelayPointTest, RejectsBadRequests) {
  std::shared_ptr<const cell::CellModel> cell = LoadCell(0.0);
  RelayPointRequest request;
  request.giver_arm = 0;
  request.taker_arm = 0;
  EXPECT_THAT(FindRelayPoint(*cell, request).status().message(), HasSubstr("giver_arm"));
  request.taker_arm = 1;
  EXPECT_THAT(FindRelayPoint(*cell, request).status().message(), HasSubstr("seeds"));
  request.seeds = {cell->arms()[0].park_joints, cell->arms()[1].park_joints};
  request.held_size_m = Eigen::Vector3d(0.04, 0.0, 0.04);
  EXPECT_EQ(FindRelayPoint(*cell, request).status().code(), absl::StatusCode::kInvalidArgument);
}

// Two independent blocks released 5 cm apart in one zone: one round with both arms, the second place
// staggered, and the tools never within the stagger distance of each other at the same time.
TEST_F(RelayRoundTest, ClosePlacesRunStaggeredInOneRound) {
  const robot::BoxObstacle a = Block("a", 0.25, 0.30);
  const robot::BoxObstacle b = Block("b", 0.25, -0.30);
  RoundRequest request;
  request.scene_boxes = {a, b};
  request.subtasks = {Subtask("s1"), Subtask("s2")};
  request.actions = {Action("s1", a, Eigen::Vector3d(0.40, 0.025, 0.05)),
                     Action("s2", b, Eigen::Vector3d(0.40, -0.025, 0.05))};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->round.actions.size(), 2u) << plan->reason;
  EXPECT_FALSE(plan->single_arm_fallback);
  EXPECT_FALSE(plan->round.pipelined());
  const int staggered = std::count_if(plan->round.actions.begin(), plan->round.actions.end(),
                                      [](const ScheduledAction& action) { return action.staggered; });
  EXPECT_EQ(staggered, 1);
  ExpectSafe(plan->trajectory, request);
  const GripperEvent* r1 = Event(plan->trajectory, "s1", GripperAction::kRelease);
  const GripperEvent* r2 = Event(plan->trajectory, "s2", GripperAction::kRelease);
  ASSERT_TRUE(r1 && r2);
  EXPECT_NE(r1->time_s, r2->time_s);
  const double conflict = planner_->options().stagger_distance_m;
  double closest = 1e9;
  for (double t = 0.0; t <= plan->trajectory.duration_s(); t += 0.002) {
    closest = std::min(closest,
                       (ToolAt(plan->trajectory, "left", t) - ToolAt(plan->trajectory, "right", t)).norm());
  }
  EXPECT_GE(closest, conflict);
}

// A block beside the right arm's base whose place only the left arm reaches: the left arm passes IK there
// (the IK filter ignores the other arm), but every motion to it runs into the parked right arm's shoulder.
// After that motion failure the subtask is handed over: the right arm carries it to a relay point.
TEST_F(RelayRoundTest, AMotionBlockedByTheOtherArmFallsBackToAHandoff) {
  const robot::BoxObstacle block = Block("block", 0.14, -0.24);
  const Eigen::Vector3d place(0.42, 0.40, 0.04);
  ASSERT_FALSE(Reaches(1, place));
  RoundRequest request;
  request.scene_boxes = {block};
  request.subtasks = {Subtask("s1")};
  request.actions = {Action("s1", block, place)};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->round.actions.size(), 1u);
  const ScheduledAction& leg = plan->round.actions[0];
  EXPECT_TRUE(leg.relay());
  EXPECT_EQ(leg.arm, "right");
  ASSERT_FALSE(plan->rejected_pairs.empty());
  EXPECT_THAT(plan->rejected_pairs[0], HasSubstr("s1@left"));
  EXPECT_THAT(plan->rejected_pairs[0], HasSubstr("right/link"));
  ASSERT_EQ(plan->relay_actions.count("s1"), 1u);
  // The taker reaches the relay point.
  EXPECT_TRUE(Reaches(0, plan->relay_actions.at("s1").place_position_m));
  ExpectSafe(plan->trajectory, request);
  // (A place descent blocked by a scene object is not handed over: coordinator.motion's
  // NeighbourTouchingFromTheSideDoesNotBlockTheLift reports it for its subtask, against that object.)
}

// The same motion with no relay point anywhere (a 2 m relay grid: one spot, which the arms do not both
// reach): no arm can run it on this observation, and that is the subtask's outcome, typed (the left arm at
// its pick hover against the parked right arm), not the round's error (before: NOT_FOUND "move to pick
// hover: goal configuration in collision: left/link... - right/link..." for the whole round).
TEST_F(RelayRoundTest, AMotionNoArmCanRunIsReportedForItsSubtaskTyped) {
  RoundPlannerOptions options = planner_->options();
  options.relay.grid_step_m = 2.0;
  absl::StatusOr<std::unique_ptr<RoundPlanner>> planner = RoundPlanner::Create(planning_cell_, options);
  ASSERT_TRUE(planner.ok()) << planner.status();
  const robot::BoxObstacle block = Block("block", 0.14, -0.24);
  RoundRequest request;
  request.scene_boxes = {block};
  request.subtasks = {Subtask("s1")};
  request.actions = {Action("s1", block, Eigen::Vector3d(0.42, 0.40, 0.04))};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = (*planner)->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_TRUE(plan->round.actions.empty());
  EXPECT_TRUE(plan->trajectory.times_s.empty());
  ASSERT_EQ(plan->unplannable.size(), 1u);
  const UnplannableSubtask& left_out = plan->unplannable[0];
  EXPECT_EQ(left_out.subtask_id, "s1");
  EXPECT_THAT(left_out.reason, HasSubstr("no motion for ready subtask \"s1\" could be planned"));
  ASSERT_TRUE(left_out.failure.has_value());
  EXPECT_EQ(left_out.failure->subtask_id, "s1");
  EXPECT_EQ(left_out.failure->arm, "left");
  EXPECT_TRUE(left_out.failure->at_pick()) << PhaseName(left_out.failure->phase);
  EXPECT_EQ(left_out.failure->against, Obstruction::kOtherArm);
  EXPECT_THAT(left_out.failure->obstacle, ::testing::StartsWith("right/"));
}

}  // namespace
}  // namespace exs2d::coordinator
