// Internal to the scheduler: kOptimal. Two phases over done-subsets of the remaining DAG:
//   1. minimum rounds: memoized search f(D) = 1 + min over feasible rounds r of f(D ∪ r), pruned by the
//      pipelined lower bound (a branch stops as soon as it meets the bound) and by dominance (f is monotone
//      in D, so a single action is only tried for a task that no feasible pair contains);
//   2. minimum cost among schedules of f(∅) rounds: branch and bound over (D, arm locations) with memoized
//      exact values / lower bounds, started from a greedy descent as incumbent and cut off after
//      `max_cost_expansions` expansions (then the incumbent is returned, cost_optimal = false).
// Not thread-safe.
#ifndef EXS2D_SERVICES_COORDINATOR_SCHEDULING_OPTIMAL_ALLOCATOR_H_
#define EXS2D_SERVICES_COORDINATOR_SCHEDULING_OPTIMAL_ALLOCATOR_H_

#include <array>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "services/coordinator/scheduling/compiled_problem.h"

namespace exs2d::coordinator::internal {

struct OptimalResult {
  // No schedule finishes the problem (a simultaneity group has no feasible round); moves is empty.
  bool no_schedule = false;
  std::vector<Move> moves;
  double cost_m = 0.0;
  bool cost_optimal = false;
  int64_t expansions = 0;
};

class OptimalAllocator final {
 public:
  // problem->num_tasks() <= kMaxOptimalTasks.
  // prefer_pair_first: see SchedulerOptions::prefer_pair_first.
  OptimalAllocator(CompiledProblem* problem, int64_t max_cost_expansions, bool prefer_pair_first = false);

  OptimalResult Solve();

 private:
  struct CostMove {
    Move move;
    TaskMask child = 0;
    std::array<int, 2> location = {0, 0};
    double cost = 0.0;
    double bound = 0.0;  // cost + CostLowerBound(child).
  };
  struct CostEntry {
    double value = 0.0;
    bool exact = false;
    Move best;
  };

  int MinRounds(TaskMask done);
  int RoundsBound(TaskMask done);  // Cached PipelinedLowerBound.
  void AllMoves(TaskMask done, std::vector<Move>* moves);
  // Round-optimal moves from (done, location) with their costs, sorted by bound.
  void CostMoves(TaskMask done, const std::array<int, 2>& location,
                 const std::vector<double>& approach_from_places, std::vector<CostMove>* moves);
  // [t]: min over undone tasks j that an arm of t can do of ||T_place_j − T_pick_t|| (infinity if none).
  void ApproachFromPlaces(TaskMask done, std::vector<double>* approach) const;
  // Admissible: sum over undone tasks of their cheapest possible approach plus pick-to-place.
  double CostLowerBound(TaskMask done, const std::array<int, 2>& location,
                        const std::vector<double>& approach_from_places) const;
  // The exact cost-to-go (*exact = true) when it is below `bound`, otherwise a lower bound >= bound.
  // `cost_so_far` (with path_) lets complete schedules be recorded as they are found, so an aborted search
  // still returns its best.
  double Search(TaskMask done, const std::array<int, 2>& location, double bound, double cost_so_far,
                bool* exact);
  void RecordComplete(TaskMask done, const std::array<int, 2>& location, double cost_so_far,
                      double cost_to_go);
  // Appends the exact entries' best moves from (done, location) to the end; false if an entry is missing.
  bool Reconstruct(TaskMask done, std::array<int, 2> location, std::vector<Move>* moves) const;
  static uint64_t Key(TaskMask done, const std::array<int, 2>& location);
  static TaskMask ChildOf(TaskMask done, const Move& move);

  CompiledProblem* problem_;
  int64_t max_cost_expansions_;
  bool prefer_pair_first_ = false;
  int64_t round_expansions_ = 0;
  int64_t cost_expansions_ = 0;
  bool aborted_ = false;
  std::vector<int8_t> min_rounds_;    // Indexed by done mask; -1 unknown.
  std::vector<int8_t> rounds_bound_;  // Indexed by done mask; -1 not computed.
  std::unordered_map<uint64_t, CostEntry> cost_memo_;
  std::vector<Move> path_;  // Moves from the root to the node being searched.
  std::vector<Move> best_complete_;
  double best_complete_cost_ = 0.0;
  std::vector<TaskMask> compatible_;  // [t]: other tasks some arm can do, so one may precede t on that arm.
};

}  // namespace exs2d::coordinator::internal

#endif  // EXS2D_SERVICES_COORDINATOR_SCHEDULING_OPTIMAL_ALLOCATOR_H_
