// Entry points of P-DCoord's round scheduler (docs/architecture.md §1 step 3, §6): ready set, whole-schedule
// planning and next-round planning (the closed loop re-plans after every round, so the orchestrator's
// PlanRound calls PlanNextRound with the current done set and end-effector positions).
//
// Thread-safety: the functions are reentrant; they call SchedulingProblem::pair_feasible from the calling
// thread only.
//
// Status codes:
//   INVALID_ARGUMENT  malformed DAG (empty/duplicate ids, unknown predecessor, cycle), unknown done id, no
//   arm
//                     or more than two, empty/duplicate arm name, reachable_by_arm of the wrong size,
//                     non-finite position, more than kMaxSchedulingTasks remaining subtasks (or more than
//                     kMaxOptimalTasks for kOptimal), negative search budget. The message names the field.
//                     Simultaneity groups: the rules of domain::ValidateSubtaskDag, and `done` holding one
//                     member of a group without the other.
//   NOT_FOUND         a remaining subtask that no arm can reach (names the subtask); a simultaneity group
//                     member no arm reaches end to end (never relayed), or a group whose members only one
//                     and the same arm reaches.
//   FAILED_PRECONDITION a remaining simultaneity group with one arm, or in kSequential ("needs two arms");
//                     a group whose every reachable assignment the pair feasibility rejects, so the
//                     remaining DAG can never finish (groups and assignments named). Never a silent split.
#ifndef EXS2D_SERVICES_COORDINATOR_SCHEDULING_SCHEDULER_H_
#define EXS2D_SERVICES_COORDINATOR_SCHEDULING_SCHEDULER_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/domain/subtask.h"
#include "services/coordinator/scheduling/schedule.h"

namespace exs2d::coordinator {

// L = {i : Pre(i) ⊆ done, i ∉ done}, ids in input order; a simultaneity group member only when its partner
// is in L too (the group starts together). INVALID_ARGUMENT also when `done` holds one member of a group
// without the other.
absl::StatusOr<std::vector<std::string>> ReadySet(const std::vector<domain::Subtask>& subtasks,
                                                  const std::vector<std::string>& done);

// Plans every remaining round of `problem` in `options.mode`.
absl::StatusOr<Schedule> PlanSchedule(const SchedulingProblem& problem, const SchedulerOptions& options);

// The first round PlanSchedule would return (cheaper for the greedy modes, which do not plan ahead). An empty
// round when every subtask is done.
absl::StatusOr<ScheduledRound> PlanNextRound(const SchedulingProblem& problem,
                                             const SchedulerOptions& options);

// Rounds lower bounds of the remaining subtasks (see RoundsLowerBound).
absl::StatusOr<RoundsLowerBound> ComputeRoundsLowerBound(const SchedulingProblem& problem);

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_SCHEDULING_SCHEDULER_H_
