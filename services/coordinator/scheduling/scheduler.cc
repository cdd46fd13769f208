#include "services/coordinator/scheduling/scheduler.h"

#include <array>
#include <map>
#include <set>
#include <utility>

#include "absl/strings/str_cat.h"
#include "services/coordinator/scheduling/compiled_problem.h"
#include "services/coordinator/scheduling/greedy_allocator.h"
#include "services/coordinator/scheduling/lower_bound.h"
#include "services/coordinator/scheduling/optimal_allocator.h"

namespace exs2d::coordinator {
namespace {

using internal::Bit;
using internal::CompiledProblem;
using internal::GreedyAllocator;
using internal::GreedyRules;
using internal::Move;
using internal::TaskMask;

absl::Status ValidateOptions(const CompiledProblem& problem, const SchedulerOptions& options) {
  if (options.max_cost_search_expansions < 0) {
    return absl::InvalidArgumentError("options.max_cost_search_expansions must be >= 0");
  }
  if (options.mode == AllocationMode::kSequential && !problem.groups().empty()) {
    return absl::FailedPreconditionError(
        absl::StrCat("options.mode: sequential runs one arm at a time, but simultaneity group ",
                     problem.DescribeGroup(problem.groups().front()[0]), " needs two arms at once"));
  }
  if (options.mode == AllocationMode::kOptimal && problem.num_tasks() > kMaxOptimalTasks) {
    return absl::InvalidArgumentError(absl::StrCat("options.mode: optimal supports at most ",
                                                   kMaxOptimalTasks, " remaining subtasks, got ",
                                                   problem.num_tasks()));
  }
  return absl::OkStatus();
}

GreedyRules RulesFor(const SchedulingProblem& input, const CompiledProblem& problem,
                     const SchedulerOptions& options) {
  GreedyRules rules;
  switch (options.mode) {
    case AllocationMode::kNoPrecedence:
      rules.respect_precedence = false;
      break;
    case AllocationMode::kSequential:
      rules.allow_pairs = false;
      break;
    case AllocationMode::kFixed:
      if (problem.num_arms() == 2) {
        for (int t = 0; t < problem.num_tasks(); ++t) {
          const int original = problem.original_index(t);
          int arm = 0;
          if (options.fixed_rule == FixedRule::kByIndexParity) {
            arm = original % 2;
          } else {
            const Eigen::Vector2d pick = input.tasks[original].pick_position_m.head<2>();
            const double d0 = (input.arms[0].base_position_m.head<2>() - pick).norm();
            const double d1 = (input.arms[1].base_position_m.head<2>() - pick).norm();
            arm = d1 < d0 ? 1 : 0;
          }
          if (!problem.reachable(t, arm)) arm = 1 - arm;
          std::array<bool, 2> allowed = {false, false};
          allowed[arm] = true;
          // A group takes both arms, either way round: fixing its members' sides could make it impossible.
          if (problem.partner(t) >= 0) allowed = {true, true};
          rules.allowed.push_back(allowed);
        }
      }
      break;
    case AllocationMode::kPaperGreedy:
    case AllocationMode::kOptimal:
      break;
  }
  return rules;
}

// Appends `move` to `schedule`, moving the arms' locations to the places of their tasks.
void AppendRound(const CompiledProblem& problem, const Move& move, bool flag_precedence, TaskMask* done,
                 std::array<int, 2>* location, Schedule* schedule) {
  ScheduledRound round = problem.ToRound(move, *location);
  for (ScheduledAction& action : round.actions) {
    schedule->total_cost_m += action.cost_m;
    const int t = move.task_on_arm[action.arm_index];
    if (flag_precedence) action.violates_precedence = (problem.own_predecessors(t) & ~*done) != 0;
  }
  for (int k = 0; k < problem.num_arms(); ++k) {
    if (move.task_on_arm[k] >= 0) {
      *done |= Bit(move.task_on_arm[k]);
      (*location)[k] = move.task_on_arm[k];
    }
  }
  schedule->rounds.push_back(std::move(round));
}

absl::StatusOr<Schedule> Plan(const SchedulingProblem& input, const SchedulerOptions& options,
                              bool only_first) {
  absl::StatusOr<CompiledProblem> compiled = CompiledProblem::Compile(input);
  if (!compiled.ok()) return compiled.status();
  CompiledProblem& problem = *compiled;
  if (absl::Status status = ValidateOptions(problem, options); !status.ok()) return status;

  Schedule schedule;
  schedule.mode = options.mode;
  schedule.lower_bound = internal::ComputeLowerBound(problem, 0);
  schedule.levels = problem.levels();
  TaskMask done = 0;
  std::array<int, 2> location = {problem.StartLocation(0),
                                 problem.num_arms() == 2 ? problem.StartLocation(1) : 0};

  if (options.mode == AllocationMode::kOptimal) {
    internal::OptimalAllocator allocator(&problem, options.max_cost_search_expansions,
                                         options.prefer_pair_first);
    internal::OptimalResult result = allocator.Solve();
    if (result.no_schedule) return problem.InfeasibleGroupsError();
    for (const Move& move : result.moves) {
      AppendRound(problem, move, /*flag_precedence=*/false, &done, &location, &schedule);
      if (only_first) break;
    }
    schedule.rounds_optimal = true;
    schedule.cost_optimal = result.cost_optimal;
    schedule.search_expansions = result.expansions;
  } else {
    GreedyAllocator allocator(&problem, RulesFor(input, problem, options));
    const bool flag_precedence = options.mode == AllocationMode::kNoPrecedence;
    while (done != problem.all()) {
      const Move move = allocator.NextMove(done, location);
      if (move.task_on_arm[0] < 0 && move.task_on_arm[1] < 0) return problem.InfeasibleGroupsError();
      AppendRound(problem, move, flag_precedence, &done, &location, &schedule);
      if (only_first) break;
    }
    // One arm: one action per round over a DAG is always the minimum.
    schedule.rounds_optimal = options.mode == AllocationMode::kSequential && problem.num_arms() == 1;
  }
  schedule.pair_feasibility_calls = problem.pair_feasibility_calls();
  return schedule;
}

}  // namespace

absl::StatusOr<std::vector<std::string>> ReadySet(const std::vector<domain::Subtask>& subtasks,
                                                  const std::vector<std::string>& done) {
  if (absl::Status status = domain::ValidateSubtaskDag(subtasks); !status.ok()) return status;
  std::set<std::string> ids;
  for (const domain::Subtask& subtask : subtasks) ids.insert(subtask.id);
  std::set<std::string> done_set;
  for (const std::string& id : done) {
    if (ids.count(id) == 0)
      return absl::InvalidArgumentError(absl::StrCat("done names unknown subtask \"", id, "\""));
    done_set.insert(id);
  }
  std::map<std::string, std::string> partner;
  for (const auto& [group, members] : domain::SimultaneityGroups(subtasks)) {
    if ((done_set.count(members[0]) > 0) != (done_set.count(members[1]) > 0)) {
      const bool first_done = done_set.count(members[0]) > 0;
      return absl::InvalidArgumentError(absl::StrCat(
          "done names \"", members[first_done ? 0 : 1], "\" but not \"", members[first_done ? 1 : 0],
          "\" of the same simultaneity group \"", group, "\"; a group's members are done together"));
    }
    partner[members[0]] = members[1];
    partner[members[1]] = members[0];
  }
  std::set<std::string> predecessors_done;
  for (const domain::Subtask& subtask : subtasks) {
    if (done_set.count(subtask.id) > 0) continue;
    bool all_done = true;
    for (const std::string& predecessor : subtask.predecessors)
      all_done = all_done && done_set.count(predecessor) > 0;
    if (all_done) predecessors_done.insert(subtask.id);
  }
  // A simultaneity group member is ready only together with its partner.
  std::vector<std::string> ready;
  for (const domain::Subtask& subtask : subtasks) {
    if (predecessors_done.count(subtask.id) == 0) continue;
    auto it = partner.find(subtask.id);
    if (it == partner.end() || predecessors_done.count(it->second) > 0) ready.push_back(subtask.id);
  }
  return ready;
}

absl::StatusOr<Schedule> PlanSchedule(const SchedulingProblem& problem, const SchedulerOptions& options) {
  return Plan(problem, options, /*only_first=*/false);
}

absl::StatusOr<ScheduledRound> PlanNextRound(const SchedulingProblem& problem,
                                             const SchedulerOptions& options) {
  absl::StatusOr<Schedule> schedule = Plan(problem, options, /*only_first=*/true);
  if (!schedule.ok()) return schedule.status();
  if (schedule->rounds.empty()) return ScheduledRound{};
  return std::move(schedule->rounds.front());
}

absl::StatusOr<RoundsLowerBound> ComputeRoundsLowerBound(const SchedulingProblem& problem) {
  absl::StatusOr<CompiledProblem> compiled = CompiledProblem::Compile(problem);
  if (!compiled.ok()) return compiled.status();
  return internal::ComputeLowerBound(*compiled, 0);
}

}  // namespace exs2d::coordinator
