// The one place a RoundRequest loses subtasks: those given up (failed), deferred or found unplannable, and
// everything that waits on them (domain::WithoutSubtasksAndDependents, simultaneity partners included), with
// the `done` ids and the actions of whatever left the DAG dropped too, so the rest is a request PlanRound
// accepts (it refuses an action for a subtask that is not a remaining one). Used by RoundRequestFromProto
// (failed and deferred subtasks of a PlanRound call) and RoundPlanner::PlanWithout (unplannable ones).
//
// Pure function; ids in `removed` that name no subtask are ignored; input order is kept. Expects a valid DAG.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_ROUND_REQUEST_PRUNING_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_ROUND_REQUEST_PRUNING_H_

#include <set>
#include <string>

#include "services/coordinator/motion/round_planner.h"

namespace exs2d::coordinator {

RoundRequest WithoutSubtasksAndDependents(const RoundRequest& request, const std::set<std::string>& removed);

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_ROUND_REQUEST_PRUNING_H_
