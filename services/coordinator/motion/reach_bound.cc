#include "services/coordinator/motion/reach_bound.h"

#include <algorithm>
#include <map>
#include <memory>
#include <utility>

#include "absl/strings/str_cat.h"
#include "services/coordinator/motion/ik_acceptor.h"
#include "services/coordinator/motion/relay_point.h"
#include "services/coordinator/scheduling/scheduler.h"

namespace exs2d::coordinator {

absl::StatusOr<ReachAwareBound> ComputeReachAwareBound(const cell::CellModel& cell,
                                                       const std::vector<domain::Subtask>& subtasks,
                                                       const std::vector<PickPlaceAction>& actions,
                                                       const ReachBoundOptions& options) {
  if (absl::Status status = domain::ValidateSubtaskDag(subtasks); !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("subtasks: ", status.message()));
  }
  if (!(options.approach_height_m > 0.0)) {
    return absl::InvalidArgumentError("options.approach_height_m must be > 0");
  }
  std::map<std::string, const PickPlaceAction*> action_of;
  for (size_t i = 0; i < actions.size(); ++i) {
    const PickPlaceAction& action = actions[i];
    const bool known = std::any_of(subtasks.begin(), subtasks.end(),
                                   [&](const domain::Subtask& s) { return s.id == action.subtask_id; });
    if (!known || !action_of.emplace(action.subtask_id, &action).second) {
      return absl::InvalidArgumentError(absl::StrCat("actions[", i, "].subtask_id: \"", action.subtask_id,
                                                     "\" is not a subtask, or has a second action"));
    }
    if (!action.pick_position_m.allFinite() || !action.place_position_m.allFinite() ||
        !std::isfinite(action.pick_yaw_rad) || !std::isfinite(action.place_yaw_rad)) {
      return absl::InvalidArgumentError(absl::StrCat("actions[", i, "]: pick or place pose is not finite"));
    }
  }

  // The round planner's IK filter, the other arm parked (it ignores arm-arm contacts anyway).
  absl::StatusOr<IkAcceptor> acceptor = IkAcceptor::Create(cell);
  if (!acceptor.ok()) return acceptor.status();
  Eigen::VectorXd parked(cell.total_dof());
  std::vector<int> offsets;
  int offset = 0;
  for (const cell::CellArm& arm : cell.arms()) {
    parked.segment(offset, arm.robot->dof()) = arm.park_joints;
    offsets.push_back(offset);
    offset += arm.robot->dof();
  }

  ReachAwareBound result;
  SchedulingProblem problem;
  for (const cell::CellArm& arm : cell.arms()) {
    problem.arms.push_back(SchedulingArm{arm.name, arm.ToolPoseInWorld(arm.park_joints).translation(),
                                         arm.base_in_world.translation()});
  }
  for (const domain::Subtask& subtask : subtasks) {
    auto it = action_of.find(subtask.id);
    if (it == action_of.end()) {
      return absl::InvalidArgumentError(absl::StrCat("actions: subtask \"", subtask.id, "\" has no action"));
    }
    const PickPlaceAction& action = *it->second;
    SubtaskReach reach{subtask.id, {}, {}};
    for (size_t k = 0; k < cell.arms().size(); ++k) {
      const cell::CellArm& arm = cell.arms()[k];
      const robot::IkAcceptFn accept = acceptor->For(parked, offsets[k]);
      reach.pick.push_back(ReachesTopDown(arm, action.pick_position_m, action.pick_yaw_rad,
                                          options.approach_height_m, arm.park_joints, accept,
                                          options.cartesian));
      reach.place.push_back(ReachesTopDown(arm, action.place_position_m, action.place_yaw_rad,
                                           options.approach_height_m, arm.park_joints, accept,
                                           options.cartesian));
    }
    SchedulingTask task;
    task.id = subtask.id;
    task.predecessors = subtask.predecessors;
    task.simultaneity_group = subtask.simultaneity_group;
    task.pick_position_m = action.pick_position_m;
    task.place_position_m = action.place_position_m;
    const bool any_pick = std::find(reach.pick.begin(), reach.pick.end(), true) != reach.pick.end();
    const bool any_place = std::find(reach.place.begin(), reach.place.end(), true) != reach.place.end();
    for (size_t k = 0; k < cell.arms().size(); ++k)
      task.reachable_by_arm.push_back(reach.pick[k] && reach.place[k]);
    if (!any_pick || !any_place) {
      result.unreachable.push_back(subtask.id);
      task.reachable_by_arm.assign(cell.arms().size(), true);
    } else if (std::find(task.reachable_by_arm.begin(), task.reachable_by_arm.end(), true) ==
               task.reachable_by_arm.end()) {
      result.relays.push_back(subtask.id);
      task.pick_reachable_by_arm = reach.pick;
      task.place_reachable_by_arm = reach.place;
    }
    problem.tasks.push_back(std::move(task));
    result.reach.push_back(std::move(reach));
  }
  // A simultaneity group member is never relayed and needs the other arm free for its partner. Where reach
  // allows no assignment of one member per arm, the bound stays permissive: both members count as reachable
  // by every arm (the group cannot run; the bound does not pretend to know how long the attempt takes).
  for (const auto& [group, members] : domain::SimultaneityGroups(subtasks)) {
    if (members.size() != 2) continue;  // Malformed: ComputeRoundsLowerBound names it.
    SchedulingTask* a = nullptr;
    SchedulingTask* b = nullptr;
    for (SchedulingTask& task : problem.tasks) {
      if (task.id == members[0]) a = &task;
      if (task.id == members[1]) b = &task;
    }
    const std::vector<bool>& ra = a->reachable_by_arm;
    const std::vector<bool>& rb = b->reachable_by_arm;
    const bool assignable = ra.size() == 2 && ((ra[0] && rb[1]) || (ra[1] && rb[0]));
    if (assignable) continue;
    for (SchedulingTask* task : {a, b}) {
      task->reachable_by_arm.assign(cell.arms().size(), true);
      task->pick_reachable_by_arm.clear();
      task->place_reachable_by_arm.clear();
      result.relays.erase(std::remove(result.relays.begin(), result.relays.end(), task->id),
                          result.relays.end());
    }
  }
  absl::StatusOr<RoundsLowerBound> bound = ComputeRoundsLowerBound(problem);
  if (!bound.ok()) return bound.status();
  result.bound = *bound;
  return result;
}

}  // namespace exs2d::coordinator
