// ComputeReachAwareBound: the DAG bound where both arms reach everything, more rounds where only one arm
// reaches the places, handoff legs where the pick and the place lie on opposite sides, and errors naming the
// field.
#include "services/coordinator/motion/reach_bound.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "services/coordinator/motion/test/motion_test_helpers.h"

namespace exs2d::coordinator {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing::LoadCell;

domain::Subtask Step(const std::string& id, std::vector<std::string> predecessors = {}) {
  domain::Subtask subtask;
  subtask.id = id;
  subtask.predecessors = std::move(predecessors);
  return subtask;
}

PickPlaceAction Move(const std::string& id, const Eigen::Vector3d& pick, const Eigen::Vector3d& place) {
  PickPlaceAction action;
  action.subtask_id = id;
  action.pick_position_m = pick;
  action.place_position_m = place;
  return action;
}

// A chain of three blocks stacked at `zone`, picked from the front edge of the table's middle.
void StackAt(const Eigen::Vector3d& zone, std::vector<domain::Subtask>* subtasks,
             std::vector<PickPlaceAction>* actions) {
  *subtasks = {Step("s1"), Step("s2", {"s1"}), Step("s3", {"s2"})};
  *actions = {Move("s1", {0.30, -0.05, 0.04}, zone + Eigen::Vector3d(0, 0, 0.04)),
              Move("s2", {0.30, 0.00, 0.04}, zone + Eigen::Vector3d(0, 0, 0.08)),
              Move("s3", {0.30, 0.05, 0.04}, zone + Eigen::Vector3d(0, 0, 0.12))};
}

TEST(ReachBoundTest, AStackBothArmsReachPipelinesToTheDagBound) {
  std::vector<domain::Subtask> subtasks;
  std::vector<PickPlaceAction> actions;
  StackAt({0.32, 0.0, 0.0}, &subtasks, &actions);
  absl::StatusOr<ReachAwareBound> bound = ComputeReachAwareBound(*LoadCell(0.0), subtasks, actions);
  ASSERT_TRUE(bound.ok()) << bound.status();
  EXPECT_EQ(bound->bound.with_pipelining(), 2);  // (s1, s2 pipelined), s3.
  EXPECT_EQ(bound->bound.reachability, 0);
  ASSERT_EQ(bound->reach.size(), 3u);
  EXPECT_THAT(bound->reach[0].pick, ElementsAre(true, true));
  EXPECT_THAT(bound->reach[0].place, ElementsAre(true, true));
  EXPECT_TRUE(bound->relays.empty());
  EXPECT_TRUE(bound->unreachable.empty());
}

TEST(ReachBoundTest, AStackOnlyTheLeftArmReachesTakesOneRoundPerBlock) {
  std::vector<domain::Subtask> subtasks;
  std::vector<PickPlaceAction> actions;
  // The far left corner: 0.66 m from the right arm's base (y = -0.25), beyond the Pro 630's reach.
  StackAt({0.40, 0.42, 0.0}, &subtasks, &actions);
  absl::StatusOr<ReachAwareBound> bound = ComputeReachAwareBound(*LoadCell(0.0), subtasks, actions);
  ASSERT_TRUE(bound.ok()) << bound.status();
  for (const SubtaskReach& reach : bound->reach) {
    EXPECT_THAT(reach.place, ElementsAre(true, false)) << reach.subtask_id;
  }
  EXPECT_EQ(bound->bound.reachability, 3);
  EXPECT_EQ(bound->bound.with_pipelining(), 3);
}

TEST(ReachBoundTest, APickOnOneSideAndAPlaceOnTheOtherCountsTwoLegs) {
  const std::vector<domain::Subtask> subtasks = {Step("s1")};
  const std::vector<PickPlaceAction> actions = {Move("s1", {0.40, 0.42, 0.02}, {0.40, -0.42, 0.02})};
  absl::StatusOr<ReachAwareBound> bound = ComputeReachAwareBound(*LoadCell(0.0), subtasks, actions);
  ASSERT_TRUE(bound.ok()) << bound.status();
  EXPECT_THAT(bound->relays, ElementsAre("s1"));
  EXPECT_EQ(bound->bound.with_pipelining(), 2);  // Relay leg, then the final leg.
}

TEST(ReachBoundTest, ASubtaskNoArmReachesIsListedAndDoesNotInflateTheBound) {
  const std::vector<domain::Subtask> subtasks = {Step("s1")};
  const std::vector<PickPlaceAction> actions = {Move("s1", {0.30, 0.0, 0.02}, {1.5, 0.0, 0.02})};
  absl::StatusOr<ReachAwareBound> bound = ComputeReachAwareBound(*LoadCell(0.0), subtasks, actions);
  ASSERT_TRUE(bound.ok()) << bound.status();
  EXPECT_THAT(bound->unreachable, ElementsAre("s1"));
  EXPECT_EQ(bound->bound.with_pipelining(), 1);
}

TEST(ReachBoundTest, ASimultaneityGroupIsOneRoundOnBothArms) {
  // a -> g1; {g1, g2} a group; g2 -> x. Without the group: (a, g1) and (g2, x) pipelined, 2 rounds. With
  // it: a, then the group, then x.
  std::vector<domain::Subtask> subtasks = {Step("a"), Step("g1", {"a"}), Step("g2"), Step("x", {"g2"})};
  const std::vector<PickPlaceAction> actions = {Move("a", {0.30, 0.10, 0.02}, {0.38, 0.10, 0.02}),
                                                Move("g1", {0.30, 0.05, 0.02}, {0.38, 0.05, 0.02}),
                                                Move("g2", {0.30, -0.05, 0.02}, {0.38, -0.05, 0.02}),
                                                Move("x", {0.30, -0.10, 0.02}, {0.38, -0.10, 0.02})};
  std::shared_ptr<const cell::CellModel> cell = LoadCell(0.0);
  absl::StatusOr<ReachAwareBound> free = ComputeReachAwareBound(*cell, subtasks, actions);
  ASSERT_TRUE(free.ok()) << free.status();
  EXPECT_EQ(free->bound.with_pipelining(), 2);
  subtasks[1].simultaneity_group = "fold";
  subtasks[2].simultaneity_group = "fold";
  absl::StatusOr<ReachAwareBound> grouped = ComputeReachAwareBound(*cell, subtasks, actions);
  ASSERT_TRUE(grouped.ok()) << grouped.status();
  EXPECT_EQ(grouped->bound.with_pipelining(), 3);
  // Members only the same arm reaches: permissive (no relay, no error), still a bound.
  std::vector<PickPlaceAction> far = actions;
  far[1] = Move("g1", {0.40, 0.42, 0.02}, {0.40, 0.36, 0.02});
  far[2] = Move("g2", {0.38, 0.44, 0.02}, {0.36, 0.38, 0.02});
  absl::StatusOr<ReachAwareBound> one_side = ComputeReachAwareBound(*cell, subtasks, far);
  ASSERT_TRUE(one_side.ok()) << one_side.status();
  EXPECT_EQ(one_side->bound.with_pipelining(), 3);
  EXPECT_TRUE(one_side->relays.empty());
}

TEST(ReachBoundTest, MissingOrStrayActionsAndBadPosesAreInvalidArguments) {
  std::shared_ptr<const cell::CellModel> cell = LoadCell(0.0);
  const std::vector<domain::Subtask> subtasks = {Step("s1"), Step("s2", {"s1"})};
  const PickPlaceAction s1 = Move("s1", {0.30, 0.0, 0.02}, {0.35, 0.0, 0.02});
  absl::StatusOr<ReachAwareBound> missing = ComputeReachAwareBound(*cell, subtasks, {s1});
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(missing.status().message()), HasSubstr("\"s2\" has no action"));
  absl::StatusOr<ReachAwareBound> stray =
      ComputeReachAwareBound(*cell, subtasks,
                             {s1, Move("s2", {0.30, 0.0, 0.02}, {0.35, 0.0, 0.02}),
                              Move("s9", {0.30, 0.0, 0.02}, {0.35, 0.0, 0.02})});
  EXPECT_EQ(stray.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(stray.status().message()), HasSubstr("actions[2].subtask_id"));
  PickPlaceAction bad = Move("s2", {0.30, 0.0, 0.02}, {0.35, 0.0, 0.02});
  bad.place_position_m.z() = std::nan("");
  absl::StatusOr<ReachAwareBound> nan = ComputeReachAwareBound(*cell, subtasks, {s1, bad});
  EXPECT_EQ(nan.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(nan.status().message()), HasSubstr("actions[1]"));
  absl::StatusOr<ReachAwareBound> cycle =
      ComputeReachAwareBound(*cell, {Step("s1", {"s2"}), Step("s2", {"s1"})}, {s1, bad});
  EXPECT_EQ(cycle.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(cycle.status().message()), HasSubstr("subtasks"));
}

}  // namespace
}  // namespace exs2d::coordinator
