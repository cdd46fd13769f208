#include "tools/bench/reach_bound_analytic.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/robot/pose_utils.h"
#include "services/coordinator/scheduling/scheduler.h"

namespace exs2d::bench {

absl::StatusOr<std::unique_ptr<AnalyticReachBound>> AnalyticReachBound::Create(
    std::shared_ptr<const cell::CellModel> cell, const AnalyticReachOptions& options) {
  if (cell == nullptr) return absl::InvalidArgumentError("cell: null");
  if (!(options.yaw_step_rad > 0 && options.yaw_step_rad <= M_PI)) {
    return absl::InvalidArgumentError("options.yaw_step_rad: must be in (0, pi]");
  }
  if (!(options.path_step_m > 0)) return absl::InvalidArgumentError("options.path_step_m: must be > 0");
  if (options.approach_heights_m.empty()) return absl::InvalidArgumentError("options.approach_heights_m: empty");
  for (double h : options.approach_heights_m) {
    if (!(h >= 0)) return absl::InvalidArgumentError("options.approach_heights_m: must be >= 0");
  }
  std::vector<std::unique_ptr<robot::AnalyticIk>> ik;
  for (const cell::CellArm& arm : cell->arms()) {
    absl::StatusOr<std::unique_ptr<robot::AnalyticIk>> solver = robot::AnalyticIk::Create(arm.robot);
    if (!solver.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("arm ", arm.name, ": ", solver.status().message()));
    }
    ik.push_back(*std::move(solver));
  }
  return std::unique_ptr<AnalyticReachBound>(new AnalyticReachBound(std::move(cell), options, std::move(ik)));
}

bool AnalyticReachBound::Reaches(int arm, const Eigen::Vector3d& position_m, double yaw_rad) const {
  const cell::CellArm& cell_arm = cell_->arms()[arm];
  const Eigen::Isometry3d world_to_base = cell_arm.base_in_world.inverse();
  std::vector<double> yaws = {yaw_rad, yaw_rad + M_PI / 2, yaw_rad - M_PI / 2, yaw_rad + M_PI};
  const int grid = static_cast<int>(std::ceil(2 * M_PI / options_.yaw_step_rad - 1e-9));
  for (int k = 0; k < grid; ++k) yaws.push_back(-M_PI + k * options_.yaw_step_rad);
  for (double height : options_.approach_heights_m) {
    const int steps = std::max(1, static_cast<int>(std::ceil(height / options_.path_step_m - 1e-9)));
    for (const double yaw : yaws) {
      bool all = true;
      // The point first (most often the hard end), then the hover, then the samples between.
      for (int s = 0; s <= steps && all; ++s) {
        const int i = s == 0 ? 0 : (s == 1 ? steps : s - 1);
        const double z = height * i / steps;
        const Eigen::Isometry3d tool =
            world_to_base * robot::TopDownToolPose(position_m + Eigen::Vector3d(0, 0, z), yaw);
        all = ik_[arm]->Reaches(tool);
      }
      if (all) return true;
    }
  }
  return false;
}

absl::StatusOr<AnalyticBoundResult> AnalyticReachBound::Compute(
    const std::vector<domain::Subtask>& subtasks, const std::vector<coordinator::PickPlaceAction>& actions) const {
  if (absl::Status status = domain::ValidateSubtaskDag(subtasks); !status.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("subtasks: ", status.message()));
  }
  std::map<std::string, const coordinator::PickPlaceAction*> action_of;
  for (const coordinator::PickPlaceAction& action : actions) action_of[action.subtask_id] = &action;
  const int arms = static_cast<int>(cell_->arms().size());
  coordinator::SchedulingProblem problem;
  for (const cell::CellArm& arm : cell_->arms()) {
    problem.arms.push_back(coordinator::SchedulingArm{
        arm.name, arm.ToolPoseInWorld(arm.park_joints).translation(), arm.base_in_world.translation()});
  }
  AnalyticBoundResult result;
  for (const domain::Subtask& subtask : subtasks) {
    auto it = action_of.find(subtask.id);
    if (it == action_of.end()) {
      return absl::InvalidArgumentError(absl::StrCat("actions: subtask \"", subtask.id, "\" has no action"));
    }
    const coordinator::PickPlaceAction& action = *it->second;
    std::vector<bool> pick(arms), place(arms), whole(arms);
    for (int k = 0; k < arms; ++k) {
      pick[k] = Reaches(k, action.pick_position_m, action.pick_yaw_rad);
      place[k] = Reaches(k, action.place_position_m, action.place_yaw_rad);
      whole[k] = pick[k] && place[k];
    }
    coordinator::SchedulingTask task;
    task.id = subtask.id;
    task.predecessors = subtask.predecessors;
    task.pick_position_m = action.pick_position_m;
    task.place_position_m = action.place_position_m;
    task.reachable_by_arm = whole;
    const bool any_pick = std::find(pick.begin(), pick.end(), true) != pick.end();
    const bool any_place = std::find(place.begin(), place.end(), true) != place.end();
    if (!any_pick || !any_place) {
      result.unreachable.push_back(subtask.id);
      task.reachable_by_arm.assign(arms, true);
    } else if (std::find(whole.begin(), whole.end(), true) == whole.end()) {
      result.relays.push_back(subtask.id);
      task.pick_reachable_by_arm = pick;
      task.place_reachable_by_arm = place;
    }
    problem.tasks.push_back(std::move(task));
    result.pick_reach.push_back(std::move(pick));
    result.place_reach.push_back(std::move(place));
  }
  absl::StatusOr<coordinator::RoundsLowerBound> bound = coordinator::ComputeRoundsLowerBound(problem);
  if (!bound.ok()) return bound.status();
  result.rounds = bound->with_pipelining();
  return result;
}

}  // namespace exs2d::bench
