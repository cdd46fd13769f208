// Internal to the scheduler: the one-round-at-a-time allocators (paper_greedy, fixed, no_precedence,
// sequential). Each round looks only at the current state: candidates are ranked by the paper's cost
// ||e_k − T_pick_i|| + ||T_pick_i − T_place_i|| and the cheapest feasible pair wins, else the cheapest single
// action. None of them pipelines. Not thread-safe (uses the problem's feasibility cache).
#ifndef EXS2D_SERVICES_COORDINATOR_SCHEDULING_GREEDY_ALLOCATOR_H_
#define EXS2D_SERVICES_COORDINATOR_SCHEDULING_GREEDY_ALLOCATOR_H_

#include <array>
#include <vector>

#include "services/coordinator/scheduling/compiled_problem.h"

namespace exs2d::coordinator::internal {

struct GreedyRules {
  // false: every remaining task counts as ready (kNoPrecedence), except a final leg before its relay leg.
  bool respect_precedence = true;
  bool allow_pairs = true;  // false: one action per round (kSequential).
  // allowed[task][arm] (kFixed's assignment); empty: any arm that can reach the task.
  std::vector<std::array<bool, 2>> allowed;
};

class GreedyAllocator final {
 public:
  GreedyAllocator(CompiledProblem* problem, GreedyRules rules);

  // The round chosen at state (`done`, arm locations as CompiledProblem locations). `done` != all. An empty
  // move (no task on either arm) when nothing can run: only simultaneity groups are left, none feasible.
  Move NextMove(TaskMask done, const std::array<int, 2>& location_of_arm);

 private:
  bool Allowed(int task, int arm) const;

  CompiledProblem* problem_;
  GreedyRules rules_;
};

}  // namespace exs2d::coordinator::internal

#endif  // EXS2D_SERVICES_COORDINATOR_SCHEDULING_GREEDY_ALLOCATOR_H_
