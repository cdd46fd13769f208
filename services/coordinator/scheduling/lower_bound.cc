#include "services/coordinator/scheduling/lower_bound.h"

#include <algorithm>
#include <bitset>

namespace exs2d::coordinator::internal {
namespace {

int CeilDiv(int a, int b) { return a <= 0 ? 0 : (a + b - 1) / b; }

int PopCount(TaskMask mask) { return static_cast<int>(std::bitset<64>(mask).count()); }

// Longest paths are static: every descendant of an undone task is undone, because `done` is
// predecessor-closed.
// v shares its round with an ancestor only as the waiting half of a pipelined pair with a direct predecessor,
// and with a successor only as the first half: a relay leg and its final leg never pipeline, so those cases
// are left out when no such partner exists.
int PipelinedPrecedenceBound(int ancestors, int path, bool pair_with_ancestor, bool pair_with_successor) {
  int best = 1 + CeilDiv(ancestors, 2) + CeilDiv(path - 1, 2);
  if (ancestors >= 1 && pair_with_ancestor) {
    best = std::min(best, 1 + CeilDiv(ancestors - 1, 2) + CeilDiv(path - 1, 2));
  }
  if (path >= 2 && pair_with_successor)
    best = std::min(best, 1 + CeilDiv(ancestors, 2) + CeilDiv(path - 2, 2));
  return best;
}

}  // namespace

RoundsLowerBound ComputeLowerBound(const CompiledProblem& problem, TaskMask done) {
  RoundsLowerBound bound;
  const TaskMask remaining = problem.all() & ~done;
  const int arms = problem.num_arms();
  bound.count = CeilDiv(PopCount(remaining), arms);
  for (int t = 0; t < problem.num_tasks(); ++t) {
    if ((remaining & Bit(t)) == 0) continue;
    const int ancestors = PopCount(problem.ancestors(t) & remaining);
    const int path = problem.longest_path(t);
    bound.precedence_no_pipelining =
        std::max(bound.precedence_no_pipelining, CeilDiv(ancestors, arms) + path);
    const bool pair_with_ancestor = (problem.PipelinablePredecessors(t) & remaining) != 0;
    bound.precedence_pipelined =
        std::max(bound.precedence_pipelined,
                 arms == 1 ? ancestors + path
                           : PipelinedPrecedenceBound(ancestors, path, pair_with_ancestor,
                                                      problem.has_pipelinable_successor(t)));
  }
  for (int k = 0; k < arms; ++k) {
    bound.reachability = std::max(bound.reachability, PopCount(problem.only_reachable_by(k) & remaining));
  }
  return bound;
}

int PipelinedLowerBound(const CompiledProblem& problem, TaskMask done) {
  return ComputeLowerBound(problem, done).with_pipelining();
}

}  // namespace exs2d::coordinator::internal
