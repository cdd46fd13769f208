// The rounds lower bound of a whole task from its geometry: the physical limit of the cell's arms for it.
//
// RoundsLowerBound (schedule.h) counts actions and precedence. The DAG alone cannot say that a zone only one
// arm reaches makes every block of a stack that arm's, or that a pick on one side and a place on the other
// take two actions (a handoff). Given an action for every subtask (ground truth: the sim's scripted
// demonstrator; the benchmark's "physical" bound), this marks, per arm, whether it reaches each pick and each
// place top-down from its park configuration (ReachesTopDown: the hover and the straight vertical path, at
// the nominal yaw or a quarter or half turn, IK solutions clear of its own links, the table and the static
// obstacles, tool tip inside the safety envelope; arm-arm contacts are ignored, the other arm can always move
// away), and computes the same bound with that reachability.
//
// It stays a lower bound for any schedule and any motion: every test is permissive (any yaw at either end,
// no relay point needed, no collision with the other arm or the scene). A subtask no arm reaches at all
// counts as reachable by every arm (it cannot be done; the bound does not pretend to know how many rounds
// the attempt takes) and is listed in `unreachable`. A simultaneity group counts as one round on both arms
// (schedule.h); a group whose members no assignment of one per arm reaches counts as reachable by every arm
// (it cannot run; not a relay either). A cell with one arm and a group is FAILED_PRECONDITION.
//
// Frames and units: world frame, meters, radians. Thread-safety: a pure function.
// Status codes: INVALID_ARGUMENT when a subtask has no action, an action names no subtask, the DAG is
// malformed or a pose is not finite (the field is named).
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_REACH_BOUND_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_REACH_BOUND_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"
#include "common/domain/subtask.h"
#include "services/coordinator/motion/cartesian_path.h"
#include "services/coordinator/motion/round_planner.h"
#include "services/coordinator/scheduling/schedule.h"

namespace exs2d::coordinator {

struct ReachBoundOptions {
  double approach_height_m = 0.10;  // Hover above pick and place, as the round planner's.
  CartesianPathOptions cartesian;
};

struct SubtaskReach {
  std::string subtask_id;
  std::vector<bool> pick;   // Per cell arm, in cell order.
  std::vector<bool> place;  // Per cell arm, in cell order.
};

struct ReachAwareBound {
  RoundsLowerBound bound;                // bound.with_pipelining() is the figure.
  std::vector<SubtaskReach> reach;       // In `subtasks` order.
  std::vector<std::string> relays;       // Subtasks no arm does end to end but one picks and another places.
  std::vector<std::string> unreachable;  // Subtasks whose pick or place no arm reaches.
};

absl::StatusOr<ReachAwareBound> ComputeReachAwareBound(const cell::CellModel& cell,
                                                       const std::vector<domain::Subtask>& subtasks,
                                                       const std::vector<PickPlaceAction>& actions,
                                                       const ReachBoundOptions& options = {});

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_REACH_BOUND_H_
