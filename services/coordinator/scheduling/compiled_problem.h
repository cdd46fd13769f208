// Internal to the scheduler: a validated SchedulingProblem reduced to its remaining actions, with bitmask
// precedence, precomputed distances (meters) and a cached pair-feasibility oracle. Indices here are compact
// ("task" = position among the remaining actions: one per remaining subtask, two for a relay task, its relay
// leg then its final leg); original_index maps back to SchedulingProblem::tasks, leg says which part.
//
// Not thread-safe (the feasibility cache is mutable state); one instance per scheduling call.
#ifndef EXS2D_SERVICES_COORDINATOR_SCHEDULING_COMPILED_PROBLEM_H_
#define EXS2D_SERVICES_COORDINATOR_SCHEDULING_COMPILED_PROBLEM_H_

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/coordinator/scheduling/schedule.h"

namespace exs2d::coordinator::internal {

using TaskMask = uint64_t;

inline TaskMask Bit(int task) { return TaskMask{1} << task; }

// One round as indices: the task on each arm (-1: idle) and which arm's place waits for the other's.
struct Move {
  std::array<int, 2> task_on_arm = {-1, -1};
  int waiting_arm = -1;  // Pipelined: this arm's task depends on the other arm's task.
};

class CompiledProblem final {
 public:
  // Validates and compiles. Status codes as in scheduler.h.
  static absl::StatusOr<CompiledProblem> Compile(const SchedulingProblem& problem);

  int num_tasks() const { return num_tasks_; }
  int num_arms() const { return num_arms_; }
  TaskMask all() const { return num_tasks_ == 64 ? ~TaskMask{0} : Bit(num_tasks_) - 1; }
  int original_index(int task) const { return original_index_[task]; }
  ActionLeg leg(int task) const { return leg_[task]; }
  // What `task` waits for: its own predecessors and, for a simultaneity group member, its partner's; and
  // both members of any group among those (a group is one node).
  TaskMask predecessors(int task) const { return predecessors_[task]; }
  // The task's own predecessors (its subtask's Pre, as actions), without the group closure.
  TaskMask own_predecessors(int task) const { return own_predecessors_[task]; }
  // Predecessors that may not be pipelined with `task` (its relay leg: B picks what A puts down).
  TaskMask hard_predecessors(int task) const { return hard_predecessors_[task]; }
  // Whether `second` may be the waiting half of a pipelined pair with `first` (first is a predecessor).
  // Never for a simultaneity group member (its round holds its group only).
  bool Pipelinable(int first, int second) const {
    return (hard_predecessors_[second] & Bit(first)) == 0 && partner_[first] < 0 && partner_[second] < 0;
  }
  // Predecessors of `task` that may share its round as the first half of a pipelined pair.
  TaskMask PipelinablePredecessors(int task) const {
    return partner_[task] >= 0 ? 0 : predecessors_[task] & ~hard_predecessors_[task] & ~group_members_;
  }
  // The other member of `task`'s simultaneity group, -1 when it has none.
  int partner(int task) const { return partner_[task]; }
  // A round may hold `a` and `b` (on different arms): both outside any group, or the two members of one.
  bool Pairable(int a, int b) const { return partner_[a] == b || (partner_[a] < 0 && partner_[b] < 0); }
  // A round may hold `task` alone (it is in no simultaneity group).
  bool CanRunAlone(int task) const { return partner_[task] < 0; }
  // Remaining simultaneity groups, each as (lower member, higher member).
  const std::vector<std::array<int, 2>>& groups() const { return groups_; }
  // The group's name and members, for messages: "\"fold\" (s3, s4)".
  std::string DescribeGroup(int member) const;
  // The error for a problem that can never finish because a simultaneity group has no feasible assignment
  // (FAILED_PRECONDITION naming the groups and the assignments tried). Call only when that is so.
  absl::Status InfeasibleGroupsError();
  // Some successor of `task` may be pipelined with it (the lower bound's "v paired with its successor").
  bool has_pipelinable_successor(int task) const { return pipelinable_successor_[task]; }
  TaskMask ancestors(int task) const { return ancestors_[task]; }
  int longest_path(int task) const { return longest_path_[task]; }
  bool reachable(int task, int arm) const { return reachable_[task][arm]; }
  TaskMask only_reachable_by(int arm) const { return only_reachable_by_[arm]; }
  const std::vector<std::vector<std::string>>& levels() const { return levels_; }

  // Locations a cost is measured from: 0..N-1 are the tasks' place positions, N + k is arm k's current EE.
  int StartLocation(int arm) const { return num_tasks_ + arm; }
  double LocationToPick(int location, int task) const {
    return location_to_pick_[location * num_tasks_ + task];
  }
  double PickToPlace(int task) const { return pick_to_place_[task]; }
  // The paper's per-action cost from `location`.
  double ActionCost(int location, int task) const {
    return LocationToPick(location, task) + PickToPlace(task);
  }
  // min over other tasks j of ||T_place_j − T_pick_task|| (infinity when there is no other task).
  double MinPlaceToPick(int task) const { return min_place_to_pick_[task]; }

  TaskMask Ready(TaskMask done) const;
  // True when `move` may run as one round: reachability, and the (cached) feasibility callback for pairs.
  bool PairFeasible(int task_on_arm0, int task_on_arm1, int waiting_arm);
  int pair_feasibility_calls() const { return pair_feasibility_calls_; }

  // Builds the public round for `move`, arms at `location_of_arm`.
  ScheduledRound ToRound(const Move& move, const std::array<int, 2>& location_of_arm) const;

 private:
  CompiledProblem() = default;

  const SchedulingProblem* problem_ = nullptr;
  int num_tasks_ = 0;
  int num_arms_ = 0;
  std::vector<int> original_index_;
  std::vector<ActionLeg> leg_;
  std::vector<Eigen::Vector3d> pick_;
  std::vector<Eigen::Vector3d> place_;
  std::vector<TaskMask> predecessors_;
  std::vector<TaskMask> own_predecessors_;
  std::vector<TaskMask> hard_predecessors_;
  std::vector<bool> pipelinable_successor_;
  std::vector<TaskMask> ancestors_;
  std::vector<int> longest_path_;
  std::vector<std::array<bool, 2>> reachable_;
  std::vector<int> partner_;
  TaskMask group_members_ = 0;
  std::vector<std::array<int, 2>> groups_;
  std::array<TaskMask, 2> only_reachable_by_ = {0, 0};
  std::vector<double> location_to_pick_;
  std::vector<double> pick_to_place_;
  std::vector<double> min_place_to_pick_;
  std::vector<std::vector<std::string>> levels_;
  std::vector<int8_t> pair_cache_;  // [task_on_arm0 * N + task_on_arm1]: -1 unknown, 0 no, 1 yes.
  int pair_feasibility_calls_ = 0;
};

}  // namespace exs2d::coordinator::internal

#endif  // EXS2D_SERVICES_COORDINATOR_SCHEDULING_COMPILED_PROBLEM_H_
