#include "services/coordinator/scheduling/compiled_problem.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "absl/strings/str_cat.h"
#include "common/domain/subtask.h"

namespace exs2d::coordinator::internal {
namespace {

bool IsFinite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

absl::StatusOr<CompiledProblem> CompiledProblem::Compile(const SchedulingProblem& problem) {
  const int num_arms = static_cast<int>(problem.arms.size());
  if (num_arms < 1 || num_arms > 2) {
    return absl::InvalidArgumentError(absl::StrCat("arms: expected 1 or 2 arms, got ", num_arms));
  }
  for (int k = 0; k < num_arms; ++k) {
    if (problem.arms[k].name.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("arms[", k, "].name is empty"));
    }
    if (!IsFinite(problem.arms[k].end_effector_position_m) || !IsFinite(problem.arms[k].base_position_m)) {
      return absl::InvalidArgumentError(absl::StrCat("arms[", k, "] has a non-finite position"));
    }
  }
  if (num_arms == 2 && problem.arms[0].name == problem.arms[1].name) {
    return absl::InvalidArgumentError(
        absl::StrCat("arms: duplicate arm name \"", problem.arms[0].name, "\""));
  }

  std::vector<domain::Subtask> subtasks;
  subtasks.reserve(problem.tasks.size());
  for (const SchedulingTask& task : problem.tasks) {
    domain::Subtask subtask;
    subtask.id = task.id;
    subtask.predecessors = task.predecessors;
    subtasks.push_back(std::move(subtask));
  }
  absl::StatusOr<std::vector<std::vector<std::string>>> all_levels = domain::ComputeLevels(subtasks);
  if (!all_levels.ok()) return all_levels.status();

  std::map<std::string, int> index_of;
  for (int i = 0; i < static_cast<int>(problem.tasks.size()); ++i) index_of[problem.tasks[i].id] = i;
  std::set<int> done;
  for (const std::string& id : problem.done) {
    auto it = index_of.find(id);
    if (it == index_of.end()) {
      return absl::InvalidArgumentError(absl::StrCat("done names unknown subtask \"", id, "\""));
    }
    done.insert(it->second);
  }

  CompiledProblem compiled;
  compiled.problem_ = &problem;
  compiled.num_arms_ = num_arms;
  // Per original subtask: its compact actions (the relay leg first) and the one that completes it.
  std::vector<int> first_of(problem.tasks.size(), -1);
  std::vector<int> last_of(problem.tasks.size(), -1);
  std::vector<std::array<bool, 2>> reach;
  for (int i = 0; i < static_cast<int>(problem.tasks.size()); ++i) {
    const SchedulingTask& task = problem.tasks[i];
    if (static_cast<int>(task.reachable_by_arm.size()) != num_arms) {
      return absl::InvalidArgumentError(absl::StrCat("tasks[", i, "].reachable_by_arm has ",
                                                     task.reachable_by_arm.size(), " entries, expected ",
                                                     num_arms));
    }
    for (const auto* endpoint : {&task.pick_reachable_by_arm, &task.place_reachable_by_arm}) {
      if (!endpoint->empty() && static_cast<int>(endpoint->size()) != num_arms) {
        return absl::InvalidArgumentError(
            absl::StrCat("tasks[", i, "].", endpoint == &task.pick_reachable_by_arm ? "pick" : "place",
                         "_reachable_by_arm has ", endpoint->size(), " entries, expected 0 or ", num_arms));
      }
    }
    if (!IsFinite(task.pick_position_m) || !IsFinite(task.place_position_m) ||
        (task.relay_position_m.has_value() && !IsFinite(*task.relay_position_m))) {
      return absl::InvalidArgumentError(
          absl::StrCat("tasks[", i, "] (\"", task.id, "\") has a non-finite position"));
    }
    if (done.count(i) > 0) continue;
    auto add = [&](ActionLeg leg, std::array<bool, 2> reachable, const Eigen::Vector3d& pick,
                   const Eigen::Vector3d& place) {
      const int t = static_cast<int>(compiled.original_index_.size());
      compiled.original_index_.push_back(i);
      compiled.leg_.push_back(leg);
      compiled.pick_.push_back(pick);
      compiled.place_.push_back(place);
      reach.push_back(reachable);
      if (first_of[i] < 0) first_of[i] = t;
      last_of[i] = t;
    };
    std::array<bool, 2> whole = {false, false};
    bool any = false;
    for (int k = 0; k < num_arms; ++k) {
      whole[k] = task.reachable_by_arm[k];
      any = any || whole[k];
    }
    if (any) {
      add(ActionLeg::kWhole, whole, task.pick_position_m, task.place_position_m);
      continue;
    }
    // No arm end to end: a relay task if one arm reaches the pick and the other the place.
    int giver = -1;
    if (num_arms == 2 && !task.pick_reachable_by_arm.empty() && !task.place_reachable_by_arm.empty()) {
      for (int k = 0; k < 2 && giver < 0; ++k) {
        if (task.pick_reachable_by_arm[k] && task.place_reachable_by_arm[1 - k]) giver = k;
      }
    }
    if (giver < 0) {
      return absl::NotFoundError(absl::StrCat("subtask \"", task.id, "\" is reachable by no arm",
                                              num_arms == 2 ? " (no arm reaches both its pick and its place, "
                                                              "and no relay: the pick and the place are not "
                                                              "reached by different arms)"
                                                            : ""));
    }
    const Eigen::Vector3d relay =
        task.relay_position_m.value_or(0.5 * (task.pick_position_m + task.place_position_m));
    std::array<bool, 2> relay_arm = {false, false};
    relay_arm[giver] = true;
    std::array<bool, 2> final_arm = {false, false};
    final_arm[1 - giver] = true;
    add(ActionLeg::kToRelay, relay_arm, task.pick_position_m, relay);
    add(ActionLeg::kFromRelay, final_arm, relay, task.place_position_m);
  }
  const int n = static_cast<int>(compiled.original_index_.size());
  if (n > kMaxSchedulingTasks) {
    return absl::InvalidArgumentError(absl::StrCat("tasks: ", n,
                                                   " remaining actions (relay legs included), at most ",
                                                   kMaxSchedulingTasks, " supported"));
  }
  compiled.num_tasks_ = n;

  compiled.predecessors_.assign(n, 0);
  compiled.hard_predecessors_.assign(n, 0);
  compiled.reachable_.assign(n, {false, false});
  compiled.pick_to_place_.assign(n, 0.0);
  for (int t = 0; t < n; ++t) {
    const int original = compiled.original_index_[t];
    const SchedulingTask& task = problem.tasks[original];
    if (compiled.leg_[t] == ActionLeg::kFromRelay) {
      compiled.predecessors_[t] = Bit(first_of[original]);
      compiled.hard_predecessors_[t] = Bit(first_of[original]);
    } else {
      for (const std::string& predecessor : task.predecessors) {
        const int p = last_of[index_of.at(predecessor)];
        if (p >= 0) compiled.predecessors_[t] |= Bit(p);
      }
    }
    compiled.reachable_[t] = reach[t];
    compiled.pick_to_place_[t] = (compiled.pick_[t] - compiled.place_[t]).norm();
  }
  compiled.pipelinable_successor_.assign(n, false);
  for (int s = 0; s < n; ++s) {
    for (TaskMask ps = compiled.predecessors_[s] & ~compiled.hard_predecessors_[s]; ps != 0; ps &= ps - 1) {
      compiled.pipelinable_successor_[__builtin_ctzll(ps)] = true;
    }
  }
  for (int k = 0; k < num_arms; ++k) {
    for (int t = 0; t < n; ++t) {
      if (compiled.reachable_[t][k] && (num_arms == 1 || !compiled.reachable_[t][1 - k])) {
        compiled.only_reachable_by_[k] |= Bit(t);
      }
    }
  }

  // Kahn order over the remaining tasks for ancestor closure and longest paths.
  std::vector<int> order;
  {
    TaskMask placed = 0;
    while (static_cast<int>(order.size()) < n) {
      for (int t = 0; t < n; ++t) {
        if ((placed & Bit(t)) == 0 && (compiled.predecessors_[t] & ~placed) == 0) {
          order.push_back(t);
          placed |= Bit(t);
        }
      }
    }
  }
  compiled.ancestors_.assign(n, 0);
  for (int t : order) {
    TaskMask ancestors = compiled.predecessors_[t];
    for (int p = 0; p < n; ++p) {
      if (compiled.predecessors_[t] & Bit(p)) ancestors |= compiled.ancestors_[p];
    }
    compiled.ancestors_[t] = ancestors;
  }
  compiled.longest_path_.assign(n, 1);
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    const int t = *it;
    for (int s = 0; s < n; ++s) {
      if (compiled.predecessors_[s] & Bit(t)) {
        compiled.longest_path_[t] = std::max(compiled.longest_path_[t], 1 + compiled.longest_path_[s]);
      }
    }
  }

  const int num_locations = n + num_arms;
  compiled.location_to_pick_.assign(static_cast<size_t>(num_locations) * n, 0.0);
  for (int location = 0; location < num_locations; ++location) {
    const Eigen::Vector3d from =
        location < n ? compiled.place_[location] : problem.arms[location - n].end_effector_position_m;
    for (int t = 0; t < n; ++t)
      compiled.location_to_pick_[location * n + t] = (from - compiled.pick_[t]).norm();
  }
  compiled.min_place_to_pick_.assign(n, std::numeric_limits<double>::infinity());
  for (int t = 0; t < n; ++t) {
    for (int j = 0; j < n; ++j) {
      if (j != t)
        compiled.min_place_to_pick_[t] =
            std::min(compiled.min_place_to_pick_[t], compiled.LocationToPick(j, t));
    }
  }

  for (const std::vector<std::string>& level : *all_levels) {
    std::vector<std::string> remaining;
    for (const std::string& id : level) {
      if (last_of[index_of.at(id)] >= 0) remaining.push_back(id);
    }
    if (!remaining.empty()) compiled.levels_.push_back(std::move(remaining));
  }
  compiled.pair_cache_.assign(static_cast<size_t>(n) * n, -1);
  return compiled;
}

TaskMask CompiledProblem::Ready(TaskMask done) const {
  TaskMask ready = 0;
  for (int t = 0; t < num_tasks_; ++t) {
    if ((done & Bit(t)) == 0 && (predecessors_[t] & ~done) == 0) ready |= Bit(t);
  }
  return ready;
}

bool CompiledProblem::PairFeasible(int task_on_arm0, int task_on_arm1, int waiting_arm) {
  if (!reachable_[task_on_arm0][0] || !reachable_[task_on_arm1][1]) return false;
  int8_t& cached = pair_cache_[task_on_arm0 * num_tasks_ + task_on_arm1];
  if (cached >= 0) return cached == 1;
  bool feasible = true;
  if (problem_->pair_feasible) {
    const std::array<int, 2> task_on_arm = {task_on_arm0, task_on_arm1};
    const int first_arm = waiting_arm == 0 ? 1 : 0;
    const int second_arm = 1 - first_arm;
    PairAssignment assignment;
    assignment.first = {problem_->tasks[original_index_[task_on_arm[first_arm]]].id,
                        problem_->arms[first_arm].name, leg_[task_on_arm[first_arm]]};
    assignment.second = {problem_->tasks[original_index_[task_on_arm[second_arm]]].id,
                         problem_->arms[second_arm].name, leg_[task_on_arm[second_arm]]};
    assignment.pipelined = waiting_arm >= 0;
    ++pair_feasibility_calls_;
    feasible = problem_->pair_feasible(assignment);
  }
  cached = feasible ? 1 : 0;
  return feasible;
}

ScheduledRound CompiledProblem::ToRound(const Move& move, const std::array<int, 2>& location_of_arm) const {
  ScheduledRound round;
  for (int k = 0; k < num_arms_; ++k) {
    const int t = move.task_on_arm[k];
    if (t < 0) continue;
    ScheduledAction action;
    action.subtask_index = original_index_[t];
    action.subtask_id = problem_->tasks[action.subtask_index].id;
    action.arm_index = k;
    action.arm = problem_->arms[k].name;
    action.cost_m = ActionCost(location_of_arm[k], t);
    action.leg = leg_[t];
    if (move.waiting_arm == k) {
      action.place_after_subtask_id = problem_->tasks[original_index_[move.task_on_arm[1 - k]]].id;
    }
    round.actions.push_back(std::move(action));
  }
  return round;
}

}  // namespace exs2d::coordinator::internal
