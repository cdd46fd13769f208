// Simultaneity groups in the scheduler: a group is one round holding both members, one per arm, in every
// allocation mode; it waits until both members are ready, follows reach when choosing which arm takes which
// member, is never pipelined, staggered or split, and is refused with one arm or in sequential mode. The
// exhaustive cross-check on random DAGs with groups is in scheduler_brute_force_test.cc.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "services/coordinator/scheduling/scheduler.h"

namespace exs2d::coordinator {
namespace {

using ::testing::HasSubstr;
using ::testing::UnorderedElementsAre;

SchedulingTask Task(std::string id, std::vector<std::string> predecessors, double y, std::string group = "",
                    std::vector<bool> reachable = {true, true}) {
  SchedulingTask task;
  task.id = std::move(id);
  task.predecessors = std::move(predecessors);
  task.pick_position_m = Eigen::Vector3d(0.25, y, 0.02);
  task.place_position_m = Eigen::Vector3d(0.40, -y, 0.02);
  task.reachable_by_arm = std::move(reachable);
  task.simultaneity_group = std::move(group);
  return task;
}

std::vector<SchedulingArm> TwoArms() {
  return {{"left", Eigen::Vector3d(0.3, 0.25, 0.3), Eigen::Vector3d(0, 0.25, 0)},
          {"right", Eigen::Vector3d(0.3, -0.25, 0.3), Eigen::Vector3d(0, -0.25, 0)}};
}

SchedulerOptions Mode(AllocationMode mode, FixedRule rule = FixedRule::kBySide) {
  SchedulerOptions options;
  options.mode = mode;
  options.fixed_rule = rule;
  return options;
}

std::vector<SchedulerOptions> TwoArmModes() {
  return {Mode(AllocationMode::kOptimal), Mode(AllocationMode::kPaperGreedy), Mode(AllocationMode::kFixed),
          Mode(AllocationMode::kFixed, FixedRule::kByIndexParity), Mode(AllocationMode::kNoPrecedence)};
}

std::vector<std::string> Ids(const ScheduledRound& round) {
  std::vector<std::string> ids;
  for (const ScheduledAction& action : round.actions) ids.push_back(action.subtask_id);
  return ids;
}

// The group's members share one round and nothing else does; returns that round's index (-1: none).
int GroupRound(const Schedule& schedule, const std::string& a, const std::string& b) {
  int found = -1;
  for (int r = 0; r < static_cast<int>(schedule.rounds.size()); ++r) {
    const ScheduledRound& round = schedule.rounds[r];
    int members = 0;
    for (const ScheduledAction& action : round.actions)
      members += action.subtask_id == a || action.subtask_id == b;
    if (members == 0) continue;
    EXPECT_EQ(members, 2) << "round " << r << " holds one member only";
    EXPECT_EQ(round.actions.size(), 2u);
    EXPECT_TRUE(round.simultaneous());
    EXPECT_FALSE(round.pipelined());
    if (round.actions.size() == 2) {
      EXPECT_NE(round.actions[0].arm_index, round.actions[1].arm_index);
    }
    EXPECT_EQ(found, -1) << "members in two rounds";
    found = r;
  }
  return found;
}

TEST(SchedulerSimultaneityTest, AGroupIsOneRoundOnBothArmsInEveryMode) {
  SchedulingProblem problem;
  problem.arms = TwoArms();
  // x and y have indices 0 and 1 and lie on the two sides, so both fixed rules pair them.
  problem.tasks = {Task("x", {}, 0.1), Task("y", {}, -0.3), Task("g1", {}, 0.2, "fold"),
                   Task("g2", {}, -0.2, "fold")};
  for (const SchedulerOptions& options : TwoArmModes()) {
    SCOPED_TRACE(AllocationModeName(options.mode));
    absl::StatusOr<Schedule> schedule = PlanSchedule(problem, options);
    ASSERT_TRUE(schedule.ok()) << schedule.status();
    const int r = GroupRound(*schedule, "g1", "g2");
    ASSERT_GE(r, 0);
    for (const ScheduledAction& action : schedule->rounds[r].actions)
      EXPECT_EQ(action.simultaneity_group, "fold");
    EXPECT_EQ(schedule->rounds.size(), 2u);  // {x, y} and {g1, g2}.
  }
}

TEST(SchedulerSimultaneityTest, AGroupStartsOnlyWhenBothMembersAreReady) {
  // g2 is ready at once, g1 waits for a: the group runs after a, and g2 never runs beside a.
  SchedulingProblem problem;
  problem.arms = TwoArms();
  problem.tasks = {Task("a", {}, 0.1), Task("g1", {"a"}, 0.2, "fold"), Task("g2", {}, -0.2, "fold"),
                   Task("z", {"g2"}, -0.1)};
  std::vector<domain::Subtask> subtasks(4);
  for (int i = 0; i < 4; ++i) {
    subtasks[i].id = problem.tasks[i].id;
    subtasks[i].predecessors = problem.tasks[i].predecessors;
    subtasks[i].simultaneity_group = problem.tasks[i].simultaneity_group;
  }
  absl::StatusOr<std::vector<std::string>> ready = ReadySet(subtasks, {});
  ASSERT_TRUE(ready.ok()) << ready.status();
  EXPECT_THAT(*ready, UnorderedElementsAre("a"));
  ready = ReadySet(subtasks, {"a"});
  ASSERT_TRUE(ready.ok());
  EXPECT_THAT(*ready, UnorderedElementsAre("g1", "g2"));
  for (const SchedulerOptions& options : TwoArmModes()) {
    if (options.mode == AllocationMode::kNoPrecedence) continue;  // Ignores Pre by design.
    SCOPED_TRACE(AllocationModeName(options.mode));
    absl::StatusOr<Schedule> schedule = PlanSchedule(problem, options);
    ASSERT_TRUE(schedule.ok()) << schedule.status();
    ASSERT_EQ(schedule->rounds.size(), 3u);
    EXPECT_THAT(Ids(schedule->rounds[0]), UnorderedElementsAre("a"));
    EXPECT_EQ(GroupRound(*schedule, "g1", "g2"), 1);
    EXPECT_THAT(Ids(schedule->rounds[2]), UnorderedElementsAre("z"));
  }
  // Without the group, optimal pipelines a with g1 and g2 with z: 2 rounds. With it, 3 is the minimum and
  // the bound knows it (z's ancestors are g1, g2 and a; no member pipelines).
  absl::StatusOr<RoundsLowerBound> bound = ComputeRoundsLowerBound(problem);
  ASSERT_TRUE(bound.ok());
  EXPECT_EQ(bound->with_pipelining(), 3);
  EXPECT_EQ(bound->no_pipelining(), 3);
  for (SchedulingTask& task : problem.tasks) task.simultaneity_group.clear();
  absl::StatusOr<Schedule> free = PlanSchedule(problem, Mode(AllocationMode::kOptimal));
  ASSERT_TRUE(free.ok());
  EXPECT_EQ(free->rounds.size(), 2u);
}

TEST(SchedulerSimultaneityTest, TheGroupsArmAssignmentFollowsReach) {
  SchedulingProblem problem;
  problem.arms = TwoArms();
  // g1 (on the left side) only the right arm reaches: g1 goes right, g2 left, in every mode.
  problem.tasks = {Task("g1", {}, 0.2, "fold", {false, true}), Task("g2", {}, -0.2, "fold")};
  for (const SchedulerOptions& options : TwoArmModes()) {
    SCOPED_TRACE(AllocationModeName(options.mode));
    absl::StatusOr<Schedule> schedule = PlanSchedule(problem, options);
    ASSERT_TRUE(schedule.ok()) << schedule.status();
    ASSERT_EQ(schedule->rounds.size(), 1u);
    for (const ScheduledAction& action : schedule->rounds[0].actions) {
      EXPECT_EQ(action.arm, action.subtask_id == "g1" ? "right" : "left");
    }
  }
  // The pair feasibility callback can also rule one way round out.
  problem.tasks = {Task("g1", {}, 0.2, "fold"), Task("g2", {}, -0.2, "fold")};
  problem.pair_feasible = [](const PairAssignment& pair) {
    return !(pair.first.subtask_id == "g1" && pair.first.arm == "left");
  };
  for (const SchedulerOptions& options : TwoArmModes()) {
    SCOPED_TRACE(AllocationModeName(options.mode));
    absl::StatusOr<Schedule> schedule = PlanSchedule(problem, options);
    ASSERT_TRUE(schedule.ok()) << schedule.status();
    ASSERT_EQ(schedule->rounds.size(), 1u);
    EXPECT_EQ(schedule->rounds[0].actions[0].subtask_id, "g2");  // Arm order: left first.
  }
}

TEST(SchedulerSimultaneityTest, AnInfeasibleGroupFailsInsteadOfSplitting) {
  SchedulingProblem problem;
  problem.arms = TwoArms();
  problem.tasks = {Task("x", {}, 0.1), Task("g1", {}, 0.2, "fold"), Task("g2", {}, -0.2, "fold")};
  problem.pair_feasible = [](const PairAssignment& pair) {
    return pair.first.subtask_id[0] != 'g' || pair.second.subtask_id[0] != 'g';
  };
  for (const SchedulerOptions& options : TwoArmModes()) {
    SCOPED_TRACE(AllocationModeName(options.mode));
    absl::StatusOr<Schedule> schedule = PlanSchedule(problem, options);
    ASSERT_EQ(schedule.status().code(), absl::StatusCode::kFailedPrecondition) << schedule.status();
    EXPECT_THAT(schedule.status().message(), HasSubstr("\"fold\" (g1, g2)"));
    EXPECT_THAT(schedule.status().message(),
                HasSubstr("g1 on left with g2 on right and g2 on left with g1 on right infeasible"));
    EXPECT_THAT(schedule.status().message(), HasSubstr("never split"));
  }
}

TEST(SchedulerSimultaneityTest, OneArmOrSequentialModeNeedsTwoArms) {
  SchedulingProblem problem;
  problem.arms = TwoArms();
  problem.tasks = {Task("g1", {}, 0.2, "fold"), Task("g2", {}, -0.2, "fold"), Task("x", {}, 0.0)};
  absl::StatusOr<Schedule> sequential = PlanSchedule(problem, Mode(AllocationMode::kSequential));
  ASSERT_EQ(sequential.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(sequential.status().message(), HasSubstr("needs two arms"));
  EXPECT_THAT(sequential.status().message(), HasSubstr("\"fold\" (g1, g2)"));
  problem.arms.pop_back();
  for (SchedulingTask& task : problem.tasks) task.reachable_by_arm = {true};
  for (AllocationMode mode :
       {AllocationMode::kOptimal, AllocationMode::kPaperGreedy, AllocationMode::kSequential}) {
    absl::StatusOr<Schedule> schedule = PlanSchedule(problem, Mode(mode));
    ASSERT_EQ(schedule.status().code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_THAT(schedule.status().message(), HasSubstr("needs two arms"));
  }
  // Once the group is done, one arm finishes the rest.
  problem.done = {"g1", "g2"};
  absl::StatusOr<Schedule> rest = PlanSchedule(problem, Mode(AllocationMode::kSequential));
  ASSERT_TRUE(rest.ok()) << rest.status();
  EXPECT_EQ(rest->rounds.size(), 1u);
}

TEST(SchedulerSimultaneityTest, UnreachableMembersAreNotFoundAndNeverRelayed) {
  SchedulingProblem problem;
  problem.arms = TwoArms();
  problem.tasks = {Task("g1", {}, 0.2, "fold", {true, false}), Task("g2", {}, -0.2, "fold", {true, false})};
  absl::StatusOr<Schedule> same_arm = PlanSchedule(problem, Mode(AllocationMode::kOptimal));
  ASSERT_EQ(same_arm.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(same_arm.status().message(), HasSubstr("no assignment of one member per arm is reachable"));
  // g1 could be a relay task (pick by left, place by right), but a member must be done whole by one arm.
  problem.tasks[0].reachable_by_arm = {false, false};
  problem.tasks[0].pick_reachable_by_arm = {true, false};
  problem.tasks[0].place_reachable_by_arm = {false, true};
  problem.tasks[1].reachable_by_arm = {true, true};
  absl::StatusOr<Schedule> relay = PlanSchedule(problem, Mode(AllocationMode::kOptimal));
  ASSERT_EQ(relay.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(relay.status().message(), HasSubstr("\"g1\" of simultaneity group \"fold\""));
  EXPECT_THAT(relay.status().message(), HasSubstr("never handed over"));
}

TEST(SchedulerSimultaneityTest, MalformedGroupsAreInvalidArgumentNamingTheFieldAndIds) {
  SchedulingProblem problem;
  problem.arms = TwoArms();
  problem.tasks = {Task("g1", {}, 0.2, "fold"), Task("g2", {"g1"}, -0.2, "fold")};
  absl::StatusOr<Schedule> dependent = PlanSchedule(problem, Mode(AllocationMode::kOptimal));
  ASSERT_EQ(dependent.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(dependent.status().message(),
              HasSubstr("subtasks[1].simultaneity_group: \"g2\" depends directly on \"g1\""));
  problem.tasks = {Task("g1", {}, 0.2, "fold"), Task("g2", {}, -0.2, "fold"), Task("g3", {}, 0.0, "fold")};
  absl::StatusOr<Schedule> three = PlanSchedule(problem, Mode(AllocationMode::kPaperGreedy));
  ASSERT_EQ(three.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(three.status().message(), HasSubstr("has 3 members (g1, g2, g3)"));
  problem.tasks = {Task("g1", {}, 0.2, "fold"), Task("x", {}, -0.2)};
  absl::StatusOr<Schedule> one = PlanSchedule(problem, Mode(AllocationMode::kFixed));
  ASSERT_EQ(one.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(one.status().message(), HasSubstr("has 1 member (g1)"));
  problem.tasks = {Task("g1", {}, 0.2, "fold"), Task("g2", {}, -0.2, "fold")};
  problem.done = {"g2"};
  absl::StatusOr<Schedule> half = PlanSchedule(problem, Mode(AllocationMode::kOptimal));
  ASSERT_EQ(half.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(half.status().message(), HasSubstr("done names \"g2\" but not \"g1\""));
}

TEST(SchedulerSimultaneityTest, NextRoundOfOptimalIsTheGroupWhenItIsReady) {
  SchedulingProblem problem;
  problem.arms = TwoArms();
  problem.tasks = {Task("g1", {}, 0.2, "fold"), Task("g2", {}, -0.2, "fold"), Task("x", {"g1"}, 0.1),
                   Task("y", {}, -0.1)};
  absl::StatusOr<ScheduledRound> round = PlanNextRound(problem, Mode(AllocationMode::kOptimal));
  ASSERT_TRUE(round.ok()) << round.status();
  // {g1, g2} first lets x pair with y next: 2 rounds; {y} or a pipelined pair cannot beat that.
  EXPECT_THAT(Ids(*round), UnorderedElementsAre("g1", "g2"));
  EXPECT_TRUE(round->simultaneous());
}

}  // namespace
}  // namespace exs2d::coordinator
