// PlanRound for a simultaneity group (two subtasks that must run together, one per arm): both arms' phases
// (hover, descend, grasp, lift, transport, descend_to_place, release, retreat, park) start and end at the
// same times on the shared clock, the pair is re-checked densely by the fixture's independent check (no
// padding, 0.002 rad, held objects from the events), and an infeasible group is refused with its typed
// reason (which phase, which arm, against what) instead of running one member alone or relaying it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "services/coordinator/motion/group_motion_failure.h"
#include "services/coordinator/motion/round_planner.h"
#include "services/coordinator/motion/test/motion_test_helpers.h"

namespace exs2d::coordinator {
namespace {

using testing::Action;
using ::testing::AnyOf;
using testing::Block;
using ::testing::HasSubstr;
using ::testing::StartsWith;

domain::Subtask Member(const std::string& id, const std::string& group,
                       std::vector<std::string> predecessors = {}) {
  domain::Subtask subtask = testing::Subtask(id, std::move(predecessors));
  subtask.simultaneity_group = group;
  return subtask;
}

class SimultaneousRoundTest : public testing::RoundPlannerFixture {
 protected:
  // Two corners lifted and carried together: different distances, so the arms' free moves differ.
  RoundRequest FoldRequest() {
    RoundRequest request;
    const robot::BoxObstacle near_left = Block("corner_l", 0.28, 0.22, 0.02);
    const robot::BoxObstacle near_right = Block("corner_r", 0.33, -0.18, 0.02);
    request.scene_boxes = {near_left, near_right, Block("other", 0.45, 0.0)};
    request.subtasks = {Member("g1", "fold"), Member("g2", "fold"), testing::Subtask("x")};
    request.actions = {Action("g1", near_left, Eigen::Vector3d(0.42, 0.22, 0.03)),
                       Action("g2", near_right, Eigen::Vector3d(0.46, -0.24, 0.03)),
                       Action("x", Block("other", 0.45, 0.0), Eigen::Vector3d(0.30, 0.0, 0.05))};
    request.arms = ParkedArms();
    return request;
  }

  // Per arm, the first and last times its joints move within [start, end].
  static std::pair<double, double> MotionSpan(const DualArmTrajectory& trajectory, int arm, double start,
                                              double end) {
    double first = -1.0;
    double last = -1.0;
    for (size_t i = 1; i < trajectory.times_s.size(); ++i) {
      if (trajectory.times_s[i - 1] < start - 1e-12 || trajectory.times_s[i] > end + 1e-12) continue;
      const Eigen::VectorXd delta =
          (trajectory.positions[i] - trajectory.positions[i - 1]).segment(6 * arm, 6);
      if (delta.cwiseAbs().maxCoeff() < 1e-9) continue;
      if (first < 0) first = trajectory.times_s[i - 1];
      last = trajectory.times_s[i];
    }
    return {first, last};
  }
};

TEST_F(SimultaneousRoundTest, EveryPhaseStartsAndEndsTogetherForBothArms) {
  const RoundRequest request = FoldRequest();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_TRUE(plan->round.simultaneous());
  ASSERT_EQ(plan->round.actions.size(), 2u);
  EXPECT_FALSE(plan->single_arm_fallback);
  for (const ScheduledAction& action : plan->round.actions) {
    EXPECT_TRUE(action.place_after_subtask_id.empty());
    EXPECT_FALSE(action.staggered);
    EXPECT_FALSE(action.waits_at_park);
    EXPECT_FALSE(action.picks_second);
  }
  ExpectSafe(plan->trajectory, request);  // Dense, unpadded, with the held corners.

  const DualArmTrajectory& trajectory = plan->trajectory;
  std::vector<std::string> names;
  for (const MotionPhase& phase : trajectory.phases) names.push_back(phase.name);
  EXPECT_EQ(names, (std::vector<std::string>{"hover", "descend", "grasp", "lift", "transport",
                                             "descend_to_place", "release", "retreat", "park"}));
  for (size_t p = 1; p < trajectory.phases.size(); ++p) {
    EXPECT_EQ(trajectory.phases[p].start_s, trajectory.phases[p - 1].end_s) << trajectory.phases[p].name;
  }
  for (const MotionPhase& phase : trajectory.phases) {
    SCOPED_TRACE(phase.name);
    ASSERT_GT(phase.end_s, phase.start_s);
    const auto [left_start, left_end] = MotionSpan(trajectory, 0, phase.start_s, phase.end_s);
    const auto [right_start, right_end] = MotionSpan(trajectory, 1, phase.start_s, phase.end_s);
    if (phase.name == "grasp" || phase.name == "release") {
      // Both arms hold still for the dwell.
      EXPECT_LT(left_start, 0.0);
      EXPECT_LT(right_start, 0.0);
      continue;
    }
    // Each arm moves from the phase's first instant to its last: neither waits for the other.
    EXPECT_DOUBLE_EQ(left_start, phase.start_s);
    EXPECT_DOUBLE_EQ(right_start, phase.start_s);
    EXPECT_DOUBLE_EQ(left_end, phase.end_s);
    EXPECT_DOUBLE_EQ(right_end, phase.end_s);
  }
  // Both grasp, both release, at the same instants.
  const GripperEvent* grasp_1 = Event(trajectory, "g1", GripperAction::kGrasp);
  const GripperEvent* grasp_2 = Event(trajectory, "g2", GripperAction::kGrasp);
  const GripperEvent* release_1 = Event(trajectory, "g1", GripperAction::kRelease);
  const GripperEvent* release_2 = Event(trajectory, "g2", GripperAction::kRelease);
  ASSERT_TRUE(grasp_1 && grasp_2 && release_1 && release_2);
  EXPECT_EQ(grasp_1->time_s, grasp_2->time_s);
  EXPECT_EQ(release_1->time_s, release_2->time_s);
  EXPECT_NE(grasp_1->arm, grasp_2->arm);
  // The tools are at their grasp and release points at those instants.
  for (const GripperEvent* event : {grasp_1, grasp_2, release_1, release_2}) {
    const PickPlaceAction& action = event->subtask_id == "g1" ? request.actions[0] : request.actions[1];
    const Eigen::Vector3d target =
        event->action == GripperAction::kGrasp ? action.pick_position_m : action.place_position_m;
    EXPECT_LT((ToolAt(trajectory, event->arm, event->time_s) - target).norm(), 2e-3) << event->subtask_id;
  }
}

TEST_F(SimultaneousRoundTest, AGroupWaitsForItsLaterMemberWithoutSplitting) {
  // g1 waits for a: this round runs a only, although g2 is free; g2 is not even ready.
  RoundRequest request;
  const robot::BoxObstacle block = Block("block", 0.30, 0.22);
  request.scene_boxes = {block, Block("corner_r", 0.33, -0.18, 0.02)};
  request.subtasks = {testing::Subtask("a"), Member("g1", "fold", {"a"}), Member("g2", "fold")};
  request.actions = {Action("a", block, Eigen::Vector3d(0.42, 0.22, 0.05))};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_TRUE(plan.ok()) << plan.status();
  ASSERT_EQ(plan->round.actions.size(), 1u);
  EXPECT_EQ(plan->round.actions[0].subtask_id, "a");
  EXPECT_EQ(plan->planned_rounds, 2);
  EXPECT_EQ(plan->lower_bound.with_pipelining(), 2);
}

TEST_F(SimultaneousRoundTest, CollidingMembersAreRefusedWithTheirTypedReason) {
  // The two grasps 3 cm apart: the arms collide however the members are assigned.
  RoundRequest request;
  const robot::BoxObstacle a = Block("corner_a", 0.36, 0.015, 0.02);
  const robot::BoxObstacle b = Block("corner_b", 0.36, -0.015, 0.02);
  request.scene_boxes = {a, b};
  request.subtasks = {Member("g1", "fold"), Member("g2", "fold")};
  request.actions = {Action("g1", a, Eigen::Vector3d(0.30, 0.20, 0.03)),
                     Action("g2", b, Eigen::Vector3d(0.30, -0.20, 0.03))};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_FALSE(plan.ok()) << "a group must never run as single actions";
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition) << plan.status();
  EXPECT_THAT(plan.status().message(), HasSubstr("simultaneity group \"fold\""));
  EXPECT_THAT(plan.status().message(), HasSubstr("never split"));
  std::optional<GroupMotionFailure> failure = GroupMotionFailureFromStatus(plan.status());
  ASSERT_TRUE(failure.has_value()) << plan.status();
  EXPECT_EQ(failure->group, "fold");
  ASSERT_EQ(failure->assignment.size(), 2u);
  std::printf("%s\n", std::string(plan.status().message()).c_str());
  EXPECT_THAT(failure->phase, AnyOf("hover", "grasp"));
  EXPECT_THAT(failure->arm, AnyOf("left", "right"));
  // Against the other arm (a link, its tool or what it holds).
  EXPECT_THAT(failure->against, StartsWith(failure->arm == "left" ? "right/" : "left/"));
}

TEST_F(SimultaneousRoundTest, AMotionFailureInEveryAssignmentIsRefusedWithItsPhaseAndObstacle) {
  // g1's release spot is on top of a post (not its target): the held corner hits it on the way down,
  // whichever arm carries it. The round fails; g2 does not run alone.
  RoundRequest request = FoldRequest();
  robot::BoxObstacle post = Block("post", 0.42, 0.22, 0.04);
  post.size_m.z() = 0.08;
  post.pose_in_world.translation().z() = 0.04;
  request.scene_boxes.push_back(post);
  request.subtasks.pop_back();
  request.actions.pop_back();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition) << plan.status();
  std::optional<GroupMotionFailure> failure = GroupMotionFailureFromStatus(plan.status());
  ASSERT_TRUE(failure.has_value()) << plan.status();
  std::printf("%s\n", std::string(plan.status().message()).c_str());
  EXPECT_EQ(failure->phase, "descend_to_place");
  EXPECT_EQ(failure->against, "post");
  EXPECT_THAT(failure->arm, AnyOf("left", "right"));
  EXPECT_THAT(failure->detail, HasSubstr("place descent"));
}

TEST_F(SimultaneousRoundTest, AnUnreachableMemberIsRefusedNotRelayed) {
  RoundRequest request;
  const robot::BoxObstacle near = Block("corner_l", 0.30, 0.20, 0.02);
  const robot::BoxObstacle far = Block("corner_far", 0.95, -0.90, 0.02);
  request.scene_boxes = {near};
  request.subtasks = {Member("g1", "fold"), Member("g2", "fold")};
  request.actions = {Action("g1", near, Eigen::Vector3d(0.40, 0.20, 0.03)),
                     Action("g2", far, Eigen::Vector3d(0.40, -0.20, 0.03))};
  request.arms = ParkedArms();
  absl::StatusOr<RoundPlan> plan = planner_->PlanRound(request);
  ASSERT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition) << plan.status();
  std::optional<GroupMotionFailure> failure = GroupMotionFailureFromStatus(plan.status());
  ASSERT_TRUE(failure.has_value());
  EXPECT_EQ(failure->against, "unreachable");
  EXPECT_EQ(failure->phase, "hover");
  EXPECT_EQ(failure->arm, "left+right");
  EXPECT_THAT(failure->detail, HasSubstr("\"g2\""));
}

TEST_F(SimultaneousRoundTest, OneArmOrSequentialModeNeedsTwoArms) {
  RoundRequest request = FoldRequest();
  request.arms[1].available = false;
  absl::StatusOr<RoundPlan> one_arm = planner_->PlanRound(request);
  ASSERT_EQ(one_arm.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(one_arm.status().message(), HasSubstr("needs two arms"));
  RoundPlannerOptions options = planner_->options();
  options.scheduler.mode = AllocationMode::kSequential;
  absl::StatusOr<std::unique_ptr<RoundPlanner>> sequential = RoundPlanner::Create(planning_cell_, options);
  ASSERT_TRUE(sequential.ok());
  absl::StatusOr<RoundPlan> plan = (*sequential)->PlanRound(FoldRequest());
  ASSERT_EQ(plan.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(plan.status().message(), HasSubstr("needs two arms"));
}

TEST(GroupMotionFailureTest, RoundTripsThroughTheStatusPayload) {
  GroupMotionFailure failure{"fold", {"g1@left", "g2@right"}, "lift", "right", "left/link6", "line\nbreak"};
  const absl::Status status = GroupMotionError(failure);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(status.message(), HasSubstr("(g1@left + g2@right) cannot run together: phase lift, arm right "
                                          "against left/link6"));
  std::optional<GroupMotionFailure> back = GroupMotionFailureFromStatus(status);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->group, "fold");
  EXPECT_EQ(back->assignment, failure.assignment);
  EXPECT_EQ(back->phase, "lift");
  EXPECT_EQ(back->arm, "right");
  EXPECT_EQ(back->against, "left/link6");
  EXPECT_EQ(back->detail, "line break");
  EXPECT_FALSE(GroupMotionFailureFromStatus(absl::FailedPreconditionError("other")).has_value());
}

}  // namespace
}  // namespace exs2d::coordinator
