#include "services/coordinator/scheduling/greedy_allocator.h"

#include <algorithm>
#include <limits>
#include <tuple>
#include <utility>

namespace exs2d::coordinator::internal {

GreedyAllocator::GreedyAllocator(CompiledProblem* problem, GreedyRules rules)
    : problem_(problem), rules_(std::move(rules)) {}

bool GreedyAllocator::Allowed(int task, int arm) const {
  if (!problem_->reachable(task, arm)) return false;
  return rules_.allowed.empty() || rules_.allowed[task][arm];
}

Move GreedyAllocator::NextMove(TaskMask done, const std::array<int, 2>& location_of_arm) {
  const int n = problem_->num_tasks();
  TaskMask candidates = problem_->Ready(done);
  if (!rules_.respect_precedence) {
    // Pre is ignored, but a final leg still needs its relay leg executed first: that is physics, not the DAG.
    candidates = 0;
    for (int t = 0; t < n; ++t) {
      if ((done & Bit(t)) == 0 && (problem_->hard_predecessors(t) & ~done) == 0) candidates |= Bit(t);
    }
  }
  if (rules_.allow_pairs && problem_->num_arms() == 2) {
    std::vector<std::tuple<double, int, int>> pairs;
    for (int a = 0; a < n; ++a) {
      if ((candidates & Bit(a)) == 0 || !Allowed(a, 0)) continue;
      for (int b = 0; b < n; ++b) {
        if (b == a || (candidates & Bit(b)) == 0 || !Allowed(b, 1)) continue;
        pairs.emplace_back(
            problem_->ActionCost(location_of_arm[0], a) + problem_->ActionCost(location_of_arm[1], b), a, b);
      }
    }
    std::stable_sort(pairs.begin(), pairs.end(),
                     [](const auto& x, const auto& y) { return std::get<0>(x) < std::get<0>(y); });
    for (const auto& [cost, a, b] : pairs) {
      if (problem_->PairFeasible(a, b, /*waiting_arm=*/-1)) {
        Move move;
        move.task_on_arm = {a, b};
        return move;
      }
    }
  }
  Move best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int t = 0; t < n; ++t) {
    if ((candidates & Bit(t)) == 0 || !problem_->CanRunAlone(t)) continue;
    for (int k = 0; k < problem_->num_arms(); ++k) {
      if (!Allowed(t, k)) continue;
      const double cost = problem_->ActionCost(location_of_arm[k], t);
      if (cost < best_cost) {
        best_cost = cost;
        best = Move{};
        best.task_on_arm[k] = t;
      }
    }
  }
  return best;
}

}  // namespace exs2d::coordinator::internal
