#include "services/coordinator/scheduling/compiled_problem.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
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
    subtask.simultaneity_group = task.simultaneity_group;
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
  // Simultaneity groups (shape already validated: two members, independent, no circle between groups).
  std::vector<int> partner_of(problem.tasks.size(), -1);
  for (const auto& [group, ids] : domain::SimultaneityGroups(subtasks)) {
    const int a = index_of.at(ids[0]);
    const int b = index_of.at(ids[1]);
    partner_of[a] = b;
    partner_of[b] = a;
    if ((done.count(a) > 0) != (done.count(b) > 0)) {
      const bool a_done = done.count(a) > 0;
      return absl::InvalidArgumentError(absl::StrCat(
          "done names \"", ids[a_done ? 0 : 1], "\" but not \"", ids[a_done ? 1 : 0],
          "\" of the same simultaneity group \"", group, "\"; a group's members are done together"));
    }
    if (done.count(a) > 0) continue;
    if (num_arms < 2) {
      return absl::FailedPreconditionError(absl::StrCat("simultaneity group \"", group, "\" (", ids[0], ", ",
                                                        ids[1], ") needs two arms; only \"",
                                                        problem.arms[0].name, "\" is available"));
    }
    const SchedulingTask& ta = problem.tasks[a];
    const SchedulingTask& tb = problem.tasks[b];
    if (static_cast<int>(ta.reachable_by_arm.size()) == 2 &&
        static_cast<int>(tb.reachable_by_arm.size()) == 2) {
      for (int m : {a, b}) {
        const SchedulingTask& task = problem.tasks[m];
        if (!task.reachable_by_arm[0] && !task.reachable_by_arm[1]) {
          return absl::NotFoundError(absl::StrCat("subtask \"", task.id, "\" of simultaneity group \"", group,
                                                  "\" is reachable by no arm end to end (a group member is "
                                                  "never handed over)"));
        }
      }
      const bool straight = ta.reachable_by_arm[0] && tb.reachable_by_arm[1];
      const bool swapped = ta.reachable_by_arm[1] && tb.reachable_by_arm[0];
      if (!straight && !swapped) {
        const std::string only = problem.arms[ta.reachable_by_arm[0] ? 0 : 1].name;
        return absl::NotFoundError(absl::StrCat("simultaneity group \"", group, "\" (", ids[0], ", ", ids[1],
                                                "): no assignment of one member per arm is reachable (both "
                                                "are reached by \"",
                                                only, "\" only)"));
      }
    }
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
  compiled.partner_.assign(n, -1);
  for (int t = 0; t < n; ++t) {
    const int other = partner_of[compiled.original_index_[t]];
    if (other < 0) continue;
    compiled.partner_[t] = first_of[other];
    compiled.group_members_ |= Bit(t);
    if (t < first_of[other]) compiled.groups_.push_back({t, first_of[other]});
  }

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
  compiled.own_predecessors_ = compiled.predecessors_;
  // A group is one node: each member waits for its partner's predecessors, and whoever waits for a member
  // waits for its partner (done in the same round). Closed to a fixed point; acyclic by the DAG validation.
  for (bool changed = true; changed;) {
    changed = false;
    for (int t = 0; t < n; ++t) {
      TaskMask predecessors = compiled.predecessors_[t];
      if (compiled.partner_[t] >= 0) predecessors |= compiled.predecessors_[compiled.partner_[t]];
      for (TaskMask ps = predecessors & compiled.group_members_; ps != 0; ps &= ps - 1) {
        predecessors |= Bit(compiled.partner_[__builtin_ctzll(ps)]);
      }
      if (predecessors != compiled.predecessors_[t]) {
        compiled.predecessors_[t] = predecessors;
        changed = true;
      }
    }
  }
  for (int t = 0; t < n; ++t) {
    if (compiled.partner_[t] >= 0 &&
        (compiled.predecessors_[t] & (Bit(t) | Bit(compiled.partner_[t]))) != 0) {
      return absl::InternalError(absl::StrCat("simultaneity group of \"",
                                              compiled.problem_->tasks[compiled.original_index_[t]].id,
                                              "\" waits for itself after validation"));
    }
  }
  compiled.pipelinable_successor_.assign(n, false);
  for (int s = 0; s < n; ++s) {
    for (TaskMask ps = compiled.PipelinablePredecessors(s); ps != 0; ps &= ps - 1) {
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
  if (!Pairable(task_on_arm0, task_on_arm1)) return false;
  if (waiting_arm >= 0 && partner_[task_on_arm0] >= 0) return false;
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
    action.simultaneity_group = problem_->tasks[action.subtask_index].simultaneity_group;
    if (move.waiting_arm == k) {
      action.place_after_subtask_id = problem_->tasks[original_index_[move.task_on_arm[1 - k]]].id;
    }
    round.actions.push_back(std::move(action));
  }
  return round;
}

std::string CompiledProblem::DescribeGroup(int member) const {
  const int other = partner_[member];
  const int a = std::min(member, other);
  const int b = std::max(member, other);
  return absl::StrCat("\"", problem_->tasks[original_index_[a]].simultaneity_group, "\" (",
                      problem_->tasks[original_index_[a]].id, ", ", problem_->tasks[original_index_[b]].id,
                      ")");
}

absl::Status CompiledProblem::InfeasibleGroupsError() {
  std::vector<std::string> blocked;
  for (const std::array<int, 2>& group : groups_) {
    if (PairFeasible(group[0], group[1], -1) || PairFeasible(group[1], group[0], -1)) continue;
    std::vector<std::string> tried;
    for (int swap = 0; swap < 2; ++swap) {
      const int on0 = group[swap];
      const int on1 = group[1 - swap];
      if (!reachable_[on0][0] || !reachable_[on1][1]) continue;
      tried.push_back(absl::StrCat(problem_->tasks[original_index_[on0]].id, " on ", problem_->arms[0].name,
                                   " with ", problem_->tasks[original_index_[on1]].id, " on ",
                                   problem_->arms[1].name));
    }
    blocked.push_back(absl::StrCat(DescribeGroup(group[0]), ": ",
                                   tried.empty() ? "no reachable assignment" : absl::StrJoin(tried, " and "),
                                   " infeasible"));
  }
  return absl::FailedPreconditionError(
      absl::StrCat("simultaneity group cannot run together (a group is never split into single actions): ",
                   blocked.empty() ? std::string("no schedule") : absl::StrJoin(blocked, "; ")));
}

}  // namespace exs2d::coordinator::internal
