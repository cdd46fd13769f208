#include "services/coordinator/scheduling/scheduler.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"

namespace exs2d::coordinator {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

SchedulingTask Task(std::string id, std::vector<std::string> predecessors, Eigen::Vector3d pick,
                    Eigen::Vector3d place, std::vector<bool> reachable = {true, true}) {
  SchedulingTask task;
  task.id = std::move(id);
  task.predecessors = std::move(predecessors);
  task.pick_position_m = pick;
  task.place_position_m = place;
  task.reachable_by_arm = std::move(reachable);
  return task;
}

std::vector<SchedulingArm> TwoArms() {
  return {{"left", Eigen::Vector3d(0.3, 0.25, 0.3), Eigen::Vector3d(0, 0.25, 0)},
          {"right", Eigen::Vector3d(0.3, -0.25, 0.3), Eigen::Vector3d(0, -0.25, 0)}};
}

// Family (a): block i goes onto block i-1 (the first into the zone).
SchedulingProblem Chain(int n) {
  SchedulingProblem problem;
  problem.arms = TwoArms();
  for (int i = 0; i < n; ++i) {
    std::vector<std::string> predecessors;
    if (i > 0) predecessors.push_back(absl::StrCat("s", i - 1));
    const double y = (i % 2 == 0 ? 0.2 : -0.2);
    problem.tasks.push_back(Task(absl::StrCat("s", i), predecessors, Eigen::Vector3d(0.25, y, 0.02),
                                 Eigen::Vector3d(0.4, 0.0, 0.02 + 0.04 * i)));
  }
  return problem;
}

SchedulingProblem Independent(int n) {
  SchedulingProblem problem;
  problem.arms = TwoArms();
  for (int i = 0; i < n; ++i) {
    const double y = -0.4 + 0.8 * i / std::max(1, n - 1);
    problem.tasks.push_back(
        Task(absl::StrCat("s", i), {}, Eigen::Vector3d(0.2, y, 0.02), Eigen::Vector3d(0.4, -y, 0.02)));
  }
  return problem;
}

SchedulerOptions Mode(AllocationMode mode) {
  SchedulerOptions options;
  options.mode = mode;
  return options;
}

TEST(AllocationModeTest, NamesRoundTripAndUnknownIsInvalid) {
  for (AllocationMode mode : {AllocationMode::kPaperGreedy, AllocationMode::kOptimal, AllocationMode::kFixed,
                              AllocationMode::kNoPrecedence, AllocationMode::kSequential}) {
    absl::StatusOr<AllocationMode> parsed = ParseAllocationMode(AllocationModeName(mode));
    ASSERT_TRUE(parsed.ok());
    EXPECT_EQ(*parsed, mode);
  }
  absl::StatusOr<AllocationMode> bad = ParseAllocationMode("random");
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(bad.status().message(), HasSubstr("random"));
}

TEST(SchedulerTest, ChainIsPipelinedIntoHalfTheRoundsByOptimal) {
  absl::StatusOr<Schedule> schedule = PlanSchedule(Chain(4), Mode(AllocationMode::kOptimal));
  ASSERT_TRUE(schedule.ok()) << schedule.status();
  ASSERT_EQ(schedule->rounds.size(), 2u);
  for (const ScheduledRound& round : schedule->rounds) {
    ASSERT_EQ(round.actions.size(), 2u);
    EXPECT_TRUE(round.pipelined());
    EXPECT_NE(round.actions[0].arm, round.actions[1].arm);
  }
  // The waiting action names the other action of its round.
  const ScheduledRound& first = schedule->rounds[0];
  const ScheduledAction& waiting =
      first.actions[0].place_after_subtask_id.empty() ? first.actions[1] : first.actions[0];
  const ScheduledAction& leading =
      first.actions[0].place_after_subtask_id.empty() ? first.actions[0] : first.actions[1];
  EXPECT_EQ(leading.subtask_id, "s0");
  EXPECT_EQ(waiting.subtask_id, "s1");
  EXPECT_EQ(waiting.place_after_subtask_id, "s0");
  EXPECT_EQ(schedule->lower_bound.count, 2);
  EXPECT_EQ(schedule->lower_bound.precedence_no_pipelining, 4);
  EXPECT_EQ(schedule->lower_bound.precedence_pipelined, 2);
  EXPECT_EQ(schedule->lower_bound.no_pipelining(), 4);
  EXPECT_EQ(schedule->lower_bound.with_pipelining(), 2);
  EXPECT_TRUE(schedule->rounds_optimal);
  EXPECT_TRUE(schedule->cost_optimal);
  EXPECT_THAT(schedule->levels,
              ElementsAre(ElementsAre("s0"), ElementsAre("s1"), ElementsAre("s2"), ElementsAre("s3")));
}

TEST(SchedulerTest, OptimalBeatsPaperGreedyOnChains) {
  for (int n = 2; n <= 6; ++n) {
    absl::StatusOr<Schedule> optimal = PlanSchedule(Chain(n), Mode(AllocationMode::kOptimal));
    absl::StatusOr<Schedule> greedy = PlanSchedule(Chain(n), Mode(AllocationMode::kPaperGreedy));
    ASSERT_TRUE(optimal.ok() && greedy.ok());
    EXPECT_EQ(static_cast<int>(optimal->rounds.size()), (n + 1) / 2) << n;
    EXPECT_EQ(static_cast<int>(greedy->rounds.size()), n) << n;
    for (const ScheduledRound& round : greedy->rounds) EXPECT_FALSE(round.pipelined());
  }
}

TEST(SchedulerTest, InfeasiblePipelinedPairsForceOneRoundPerChainLink) {
  SchedulingProblem problem = Chain(4);
  int calls = 0;
  problem.pair_feasible = [&calls](const PairAssignment& pair) {
    ++calls;
    return !pair.pipelined;
  };
  absl::StatusOr<Schedule> schedule = PlanSchedule(problem, Mode(AllocationMode::kOptimal));
  ASSERT_TRUE(schedule.ok());
  EXPECT_EQ(schedule->rounds.size(), 4u);
  EXPECT_GT(calls, 0);
  EXPECT_EQ(schedule->pair_feasibility_calls, calls);
}

TEST(SchedulerTest, PipelinedPairNamesPredecessorAsFirst) {
  SchedulingProblem problem = Chain(2);
  std::vector<PairAssignment> asked;
  problem.pair_feasible = [&asked](const PairAssignment& pair) {
    asked.push_back(pair);
    return true;
  };
  ASSERT_TRUE(PlanSchedule(problem, Mode(AllocationMode::kOptimal)).ok());
  ASSERT_FALSE(asked.empty());
  for (const PairAssignment& pair : asked) {
    EXPECT_TRUE(pair.pipelined);
    EXPECT_EQ(pair.first.subtask_id, "s0");
    EXPECT_EQ(pair.second.subtask_id, "s1");
  }
}

TEST(SchedulerTest, SequentialUsesOneRoundPerSubtask) {
  for (const SchedulingProblem& problem : {Chain(5), Independent(6)}) {
    absl::StatusOr<Schedule> schedule = PlanSchedule(problem, Mode(AllocationMode::kSequential));
    ASSERT_TRUE(schedule.ok());
    EXPECT_EQ(schedule->rounds.size(), problem.tasks.size());
    for (const ScheduledRound& round : schedule->rounds) EXPECT_EQ(round.actions.size(), 1u);
  }
}

TEST(SchedulerTest, IndependentTasksMeetTheCountBound) {
  for (int n = 1; n <= 9; ++n) {
    for (AllocationMode mode : {AllocationMode::kOptimal, AllocationMode::kPaperGreedy}) {
      absl::StatusOr<Schedule> schedule = PlanSchedule(Independent(n), Mode(mode));
      ASSERT_TRUE(schedule.ok());
      EXPECT_EQ(static_cast<int>(schedule->rounds.size()), (n + 1) / 2);
      EXPECT_EQ(schedule->lower_bound.count, (n + 1) / 2);
    }
  }
}

TEST(SchedulerTest, PaperGreedyTakesTheCheapestPair) {
  SchedulingProblem problem;
  problem.arms = TwoArms();
  // a is near the left arm, b near the right arm, c far from both.
  problem.tasks.push_back(Task("a", {}, Eigen::Vector3d(0.3, 0.25, 0.3), Eigen::Vector3d(0.3, 0.25, 0.2)));
  problem.tasks.push_back(Task("b", {}, Eigen::Vector3d(0.3, -0.25, 0.3), Eigen::Vector3d(0.3, -0.25, 0.2)));
  problem.tasks.push_back(Task("c", {}, Eigen::Vector3d(0.3, 0.0, 1.0), Eigen::Vector3d(0.3, 0.0, 0.9)));
  absl::StatusOr<Schedule> schedule = PlanSchedule(problem, Mode(AllocationMode::kPaperGreedy));
  ASSERT_TRUE(schedule.ok());
  ASSERT_EQ(schedule->rounds.size(), 2u);
  ASSERT_EQ(schedule->rounds[0].actions.size(), 2u);
  EXPECT_EQ(schedule->rounds[0].actions[0].subtask_id, "a");
  EXPECT_EQ(schedule->rounds[0].actions[0].arm, "left");
  EXPECT_EQ(schedule->rounds[0].actions[1].subtask_id, "b");
  EXPECT_EQ(schedule->rounds[0].actions[1].arm, "right");
  EXPECT_NEAR(schedule->rounds[0].actions[0].cost_m, 0.1, 1e-12);
  EXPECT_NEAR(schedule->rounds[0].actions[1].cost_m, 0.1, 1e-12);
  // Round 2: c from a's place (0.3,0.25,0.2) or b's place; both are equally far, the cheaper wins.
  ASSERT_EQ(schedule->rounds[1].actions.size(), 1u);
  const double expected = std::sqrt(0.25 * 0.25 + 0.8 * 0.8) + 0.1;
  EXPECT_NEAR(schedule->rounds[1].actions[0].cost_m, expected, 1e-12);
  EXPECT_NEAR(schedule->total_cost_m, 0.2 + expected, 1e-12);
}

TEST(SchedulerTest, PaperGreedyFallsBackToOneArmWhenNoPairIsFeasible) {
  SchedulingProblem problem = Independent(3);
  problem.pair_feasible = [](const PairAssignment&) { return false; };
  absl::StatusOr<Schedule> schedule = PlanSchedule(problem, Mode(AllocationMode::kPaperGreedy));
  ASSERT_TRUE(schedule.ok());
  EXPECT_EQ(schedule->rounds.size(), 3u);
}

TEST(SchedulerTest, ReachabilityIsRespectedAndBoundsTheRounds) {
  SchedulingProblem problem = Independent(4);
  for (SchedulingTask& task : problem.tasks) task.reachable_by_arm = {true, false};
  for (AllocationMode mode : {AllocationMode::kOptimal, AllocationMode::kPaperGreedy, AllocationMode::kFixed,
                              AllocationMode::kSequential, AllocationMode::kNoPrecedence}) {
    absl::StatusOr<Schedule> schedule = PlanSchedule(problem, Mode(mode));
    ASSERT_TRUE(schedule.ok());
    EXPECT_EQ(schedule->rounds.size(), 4u) << AllocationModeName(mode);
    EXPECT_EQ(schedule->lower_bound.reachability, 4);
    for (const ScheduledRound& round : schedule->rounds) {
      for (const ScheduledAction& action : round.actions) EXPECT_EQ(action.arm, "left");
    }
  }
}

TEST(SchedulerTest, FixedBySideGivesEachArmItsHalf) {
  SchedulingProblem problem = Independent(6);  // y from -0.4 to 0.4.
  SchedulerOptions options = Mode(AllocationMode::kFixed);
  options.fixed_rule = FixedRule::kBySide;
  absl::StatusOr<Schedule> schedule = PlanSchedule(problem, options);
  ASSERT_TRUE(schedule.ok());
  for (const ScheduledRound& round : schedule->rounds) {
    for (const ScheduledAction& action : round.actions) {
      const double y = problem.tasks[action.subtask_index].pick_position_m.y();
      EXPECT_EQ(action.arm, y > 0 ? "left" : "right") << action.subtask_id;
    }
  }
}

TEST(SchedulerTest, FixedByParityAlternatesArms) {
  SchedulerOptions options = Mode(AllocationMode::kFixed);
  options.fixed_rule = FixedRule::kByIndexParity;
  absl::StatusOr<Schedule> schedule = PlanSchedule(Independent(5), options);
  ASSERT_TRUE(schedule.ok());
  for (const ScheduledRound& round : schedule->rounds) {
    for (const ScheduledAction& action : round.actions) EXPECT_EQ(action.arm_index, action.subtask_index % 2);
  }
}

TEST(SchedulerTest, NoPrecedencePairsAChainAndFlagsTheViolation) {
  absl::StatusOr<Schedule> schedule = PlanSchedule(Chain(2), Mode(AllocationMode::kNoPrecedence));
  ASSERT_TRUE(schedule.ok());
  ASSERT_EQ(schedule->rounds.size(), 1u);
  ASSERT_EQ(schedule->rounds[0].actions.size(), 2u);
  EXPECT_FALSE(schedule->rounds[0].pipelined());
  int violations = 0;
  for (const ScheduledAction& action : schedule->rounds[0].actions) {
    violations += action.violates_precedence;
    if (action.violates_precedence) {
      EXPECT_EQ(action.subtask_id, "s1");
    }
  }
  EXPECT_EQ(violations, 1);
}

TEST(SchedulerTest, OneArmIsSequential) {
  SchedulingProblem problem = Chain(3);
  problem.arms.pop_back();
  for (SchedulingTask& task : problem.tasks) task.reachable_by_arm = {true};
  absl::StatusOr<Schedule> schedule = PlanSchedule(problem, Mode(AllocationMode::kOptimal));
  ASSERT_TRUE(schedule.ok()) << schedule.status();
  EXPECT_EQ(schedule->rounds.size(), 3u);
  EXPECT_EQ(schedule->lower_bound.count, 3);
  EXPECT_EQ(schedule->lower_bound.with_pipelining(), 3);
}

TEST(SchedulerTest, NextRoundStartsFromTheDoneSet) {
  SchedulingProblem problem = Chain(5);
  problem.done = {"s0", "s1"};
  absl::StatusOr<ScheduledRound> round = PlanNextRound(problem, Mode(AllocationMode::kOptimal));
  ASSERT_TRUE(round.ok());
  ASSERT_FALSE(round->actions.empty());
  // s2 is the only ready subtask; s3 may join it pipelined (or s4 joins s3 in the second round).
  EXPECT_EQ(round->actions[0].subtask_id == "s2" || round->actions.back().subtask_id == "s2", true);
  absl::StatusOr<Schedule> schedule = PlanSchedule(problem, Mode(AllocationMode::kOptimal));
  ASSERT_TRUE(schedule.ok());
  EXPECT_EQ(schedule->rounds.size(), 2u);
  absl::StatusOr<ScheduledRound> greedy = PlanNextRound(problem, Mode(AllocationMode::kPaperGreedy));
  ASSERT_TRUE(greedy.ok());
  ASSERT_EQ(greedy->actions.size(), 1u);
  EXPECT_EQ(greedy->actions[0].subtask_id, "s2");

  problem.done = {"s0", "s1", "s2", "s3", "s4"};
  absl::StatusOr<ScheduledRound> none = PlanNextRound(problem, Mode(AllocationMode::kOptimal));
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->actions.empty());
}

TEST(SchedulerTest, CostBudgetExhaustionIsReported) {
  SchedulerOptions options = Mode(AllocationMode::kOptimal);
  options.max_cost_search_expansions = 0;
  absl::StatusOr<Schedule> schedule = PlanSchedule(Independent(8), options);
  ASSERT_TRUE(schedule.ok());
  EXPECT_FALSE(schedule->cost_optimal);
  EXPECT_TRUE(schedule->rounds_optimal);
  EXPECT_EQ(schedule->rounds.size(), 4u);
}

TEST(SchedulerTest, RejectsBadInputNamingTheField) {
  auto expect_invalid = [](const SchedulingProblem& problem, const std::string& needle,
                           absl::StatusCode code = absl::StatusCode::kInvalidArgument) {
    absl::StatusOr<Schedule> schedule = PlanSchedule(problem, SchedulerOptions{});
    EXPECT_EQ(schedule.status().code(), code) << needle << ": " << schedule.status();
    EXPECT_THAT(schedule.status().message(), HasSubstr(needle));
  };
  SchedulingProblem no_arms = Chain(2);
  no_arms.arms.clear();
  expect_invalid(no_arms, "arms");
  SchedulingProblem three_arms = Chain(2);
  three_arms.arms.push_back(three_arms.arms[0]);
  expect_invalid(three_arms, "arms");
  SchedulingProblem same_name = Chain(2);
  same_name.arms[1].name = "left";
  expect_invalid(same_name, "duplicate arm name");
  SchedulingProblem wrong_reach = Chain(2);
  wrong_reach.tasks[1].reachable_by_arm = {true};
  expect_invalid(wrong_reach, "tasks[1].reachable_by_arm");
  SchedulingProblem unknown_done = Chain(2);
  unknown_done.done = {"zz"};
  expect_invalid(unknown_done, "zz");
  SchedulingProblem cycle = Chain(2);
  cycle.tasks[0].predecessors = {"s1"};
  expect_invalid(cycle, "cycle");
  SchedulingProblem not_finite = Chain(2);
  not_finite.tasks[0].pick_position_m.x() = std::nan("");
  expect_invalid(not_finite, "non-finite");
  SchedulingProblem unreachable = Chain(2);
  unreachable.tasks[1].reachable_by_arm = {false, false};
  expect_invalid(unreachable, "s1", absl::StatusCode::kNotFound);

  absl::StatusOr<Schedule> too_big =
      PlanSchedule(Independent(kMaxOptimalTasks + 1), Mode(AllocationMode::kOptimal));
  EXPECT_EQ(too_big.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(too_big.status().message(), HasSubstr("options.mode"));
  EXPECT_TRUE(PlanSchedule(Independent(kMaxOptimalTasks + 1), Mode(AllocationMode::kPaperGreedy)).ok());
}

// Pick only left-reachable, place only right-reachable: a relay leg on left, then the final leg on right.
SchedulingTask RelayTask(std::string id, std::vector<std::string> predecessors = {}) {
  SchedulingTask task = Task(std::move(id), std::move(predecessors), Eigen::Vector3d(0.3, 0.4, 0.02),
                             Eigen::Vector3d(0.3, -0.4, 0.02), {false, false});
  task.pick_reachable_by_arm = {true, false};
  task.place_reachable_by_arm = {false, true};
  task.relay_position_m = Eigen::Vector3d(0.3, 0.0, 0.04);
  return task;
}

TEST(SchedulerTest, RelayTaskTakesTwoRoundsInEveryModeAndTheBoundCountsBothLegs) {
  for (AllocationMode mode : {AllocationMode::kOptimal, AllocationMode::kPaperGreedy, AllocationMode::kFixed,
                              AllocationMode::kNoPrecedence, AllocationMode::kSequential}) {
    SCOPED_TRACE(AllocationModeName(mode));
    SchedulingProblem problem;
    problem.arms = TwoArms();
    problem.tasks = {RelayTask("s1")};
    absl::StatusOr<Schedule> schedule = PlanSchedule(problem, Mode(mode));
    ASSERT_TRUE(schedule.ok()) << schedule.status();
    ASSERT_EQ(schedule->rounds.size(), 2u);
    ASSERT_EQ(schedule->rounds[0].actions.size(), 1u);
    const ScheduledAction& relay = schedule->rounds[0].actions[0];
    EXPECT_EQ(relay.arm, "left");
    EXPECT_TRUE(relay.relay());
    const Eigen::Vector3d pick(0.3, 0.4, 0.02);
    const Eigen::Vector3d relay_point(0.3, 0.0, 0.04);
    EXPECT_NEAR(relay.cost_m,
                (TwoArms()[0].end_effector_position_m - pick).norm() + (pick - relay_point).norm(), 1e-9);
    EXPECT_NEAR(schedule->rounds[1].actions[0].cost_m,
                (TwoArms()[1].end_effector_position_m - relay_point).norm() +
                    (relay_point - Eigen::Vector3d(0.3, -0.4, 0.02)).norm(),
                1e-9);
    ASSERT_EQ(schedule->rounds[1].actions.size(), 1u);
    EXPECT_EQ(schedule->rounds[1].actions[0].arm, "right");
    EXPECT_EQ(schedule->rounds[1].actions[0].leg, ActionLeg::kFromRelay);
    EXPECT_TRUE(schedule->rounds[1].actions[0].place_after_subtask_id.empty());
    EXPECT_EQ(schedule->lower_bound.with_pipelining(), 2);
    EXPECT_EQ(schedule->lower_bound.no_pipelining(), 2);
  }
}

TEST(SchedulerTest, RelayLegPairsWithAnotherSubtaskAndItsSuccessorWaitsForTheFinalLeg) {
  SchedulingProblem problem;
  problem.arms = TwoArms();
  // s1 needs a relay; s2 is independent (right only); s3 goes on s1 once it is finished.
  problem.tasks = {
      RelayTask("s1"),
      Task("s2", {}, Eigen::Vector3d(0.3, -0.2, 0.02), Eigen::Vector3d(0.4, -0.2, 0.02), {false, true}),
      Task("s3", {"s1"}, Eigen::Vector3d(0.2, 0.3, 0.02), Eigen::Vector3d(0.3, -0.4, 0.06))};
  absl::StatusOr<Schedule> schedule = PlanSchedule(problem, Mode(AllocationMode::kOptimal));
  ASSERT_TRUE(schedule.ok()) << schedule.status();
  // Four actions in two rounds: {relay leg of s1 on left, s2 on right}, then {final leg of s1 on right, s3 on
  // left pipelined after it}: s3 depends on the final leg, an ordinary (pipelinable) edge.
  ASSERT_EQ(schedule->rounds.size(), 2u);
  ASSERT_EQ(schedule->rounds[0].actions.size(), 2u);
  EXPECT_TRUE(schedule->rounds[0].actions[0].relay());
  EXPECT_EQ(schedule->rounds[0].actions[1].subtask_id, "s2");
  ASSERT_EQ(schedule->rounds[1].actions.size(), 2u);
  EXPECT_TRUE(schedule->rounds[1].pipelined());
  absl::StatusOr<ScheduledRound> next = PlanNextRound(problem, Mode(AllocationMode::kOptimal));
  ASSERT_TRUE(next.ok());
  ASSERT_EQ(next->actions.size(), 2u);
  EXPECT_TRUE(next->actions[0].relay());
}

TEST(SchedulerTest, RelayLegIsPipelinedAfterItsPredecessor) {
  // A stack on the right: s1 puts the base there (right only), s2's block is on the left (a relay task).
  SchedulingProblem problem;
  problem.arms = TwoArms();
  problem.tasks = {
      Task("s1", {}, Eigen::Vector3d(0.3, -0.2, 0.02), Eigen::Vector3d(0.3, -0.4, 0.02), {false, true}),
      RelayTask("s2", {"s1"})};
  problem.tasks[1].place_position_m = Eigen::Vector3d(0.3, -0.4, 0.06);
  absl::StatusOr<Schedule> schedule = PlanSchedule(problem, Mode(AllocationMode::kOptimal));
  ASSERT_TRUE(schedule.ok()) << schedule.status();
  ASSERT_EQ(schedule->rounds.size(), 2u);
  ASSERT_EQ(schedule->rounds[0].actions.size(), 2u);
  EXPECT_TRUE(schedule->rounds[0].actions[0].relay());
  EXPECT_EQ(schedule->rounds[0].actions[0].place_after_subtask_id, "s1");
  EXPECT_EQ(schedule->rounds[1].actions[0].leg, ActionLeg::kFromRelay);
  EXPECT_EQ(schedule->lower_bound.with_pipelining(), 2);
  // Without pipelining the relay leg waits a round for s1.
  absl::StatusOr<Schedule> greedy = PlanSchedule(problem, Mode(AllocationMode::kPaperGreedy));
  ASSERT_TRUE(greedy.ok());
  EXPECT_EQ(greedy->rounds.size(), 3u);
  EXPECT_EQ(greedy->lower_bound.no_pipelining(), 3);
}

TEST(SchedulerTest, NoRelayWhenTheSameArmIsTheOnlyOneForBothEndsOrWithOneArm) {
  SchedulingProblem problem;
  problem.arms = TwoArms();
  SchedulingTask task = RelayTask("s1");
  task.place_reachable_by_arm = {true, false};  // Left reaches both ends separately, yet not end to end.
  problem.tasks = {task};
  absl::StatusOr<Schedule> schedule = PlanSchedule(problem, Mode(AllocationMode::kOptimal));
  EXPECT_EQ(schedule.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(schedule.status().message(), HasSubstr("\"s1\" is reachable by no arm"));
  problem.tasks = {RelayTask("s1")};
  problem.arms.pop_back();
  problem.tasks[0].reachable_by_arm = {false};
  problem.tasks[0].pick_reachable_by_arm = {true};
  problem.tasks[0].place_reachable_by_arm = {false};
  EXPECT_EQ(PlanSchedule(problem, Mode(AllocationMode::kOptimal)).status().code(),
            absl::StatusCode::kNotFound);
  problem.arms = TwoArms();
  problem.tasks = {RelayTask("s1")};
  problem.tasks[0].place_reachable_by_arm = {true};
  EXPECT_THAT(PlanSchedule(problem, Mode(AllocationMode::kOptimal)).status().message(),
              HasSubstr("tasks[0].place_reachable_by_arm"));
}

TEST(ReadySetTest, ReturnsSubtasksWhosePredecessorsAreDone) {
  std::vector<domain::Subtask> subtasks(4);
  subtasks[0].id = "a";
  subtasks[1].id = "b";
  subtasks[1].predecessors = {"a"};
  subtasks[2].id = "c";
  subtasks[2].predecessors = {"a", "b"};
  subtasks[3].id = "d";
  absl::StatusOr<std::vector<std::string>> ready = ReadySet(subtasks, {});
  ASSERT_TRUE(ready.ok());
  EXPECT_THAT(*ready, ElementsAre("a", "d"));
  ready = ReadySet(subtasks, {"a"});
  ASSERT_TRUE(ready.ok());
  EXPECT_THAT(*ready, ElementsAre("b", "d"));
  EXPECT_EQ(ReadySet(subtasks, {"x"}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(LowerBoundTest, DiamondNeedsThreeRoundsWithoutPipeliningAndTwoWith) {
  SchedulingProblem problem;
  problem.arms = TwoArms();
  const Eigen::Vector3d p(0.3, 0.0, 0.02);
  problem.tasks = {Task("a", {}, p, p), Task("b", {"a"}, p, p), Task("c", {"a"}, p, p),
                   Task("d", {"b", "c"}, p, p)};
  absl::StatusOr<RoundsLowerBound> bound = ComputeRoundsLowerBound(problem);
  ASSERT_TRUE(bound.ok());
  EXPECT_EQ(bound->no_pipelining(), 3);
  EXPECT_EQ(bound->with_pipelining(), 2);
  absl::StatusOr<Schedule> optimal = PlanSchedule(problem, Mode(AllocationMode::kOptimal));
  ASSERT_TRUE(optimal.ok());
  EXPECT_EQ(optimal->rounds.size(), 2u);
  absl::StatusOr<Schedule> greedy = PlanSchedule(problem, Mode(AllocationMode::kPaperGreedy));
  ASSERT_TRUE(greedy.ok());
  EXPECT_EQ(greedy->rounds.size(), 3u);
}

}  // namespace
}  // namespace exs2d::coordinator
