// Internal to the scheduler: the rounds lower bounds of RoundsLowerBound (docs/architecture.md §6) for the tasks of a
// CompiledProblem that are not in `done`. `done` must be closed under predecessors (every search state is).
// Pure functions, thread-safe.
#ifndef EXS2D_SERVICES_COORDINATOR_SCHEDULING_LOWER_BOUND_H_
#define EXS2D_SERVICES_COORDINATOR_SCHEDULING_LOWER_BOUND_H_

#include "services/coordinator/scheduling/compiled_problem.h"
#include "services/coordinator/scheduling/schedule.h"

namespace exs2d::coordinator::internal {

RoundsLowerBound ComputeLowerBound(const CompiledProblem& problem, TaskMask done);

// RoundsLowerBound::with_pipelining() of ComputeLowerBound, the admissible bound the optimal search prunes
// with.
int PipelinedLowerBound(const CompiledProblem& problem, TaskMask done);

}  // namespace exs2d::coordinator::internal

#endif  // EXS2D_SERVICES_COORDINATOR_SCHEDULING_LOWER_BOUND_H_
