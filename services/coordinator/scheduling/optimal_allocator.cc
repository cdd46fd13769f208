#include "services/coordinator/scheduling/optimal_allocator.h"

#include <algorithm>
#include <limits>

#include "services/coordinator/scheduling/lower_bound.h"

namespace exs2d::coordinator::internal {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// MinRounds of a state from which no schedule finishes (only infeasible simultaneity groups can cause it).
// Above any real count (at most kMaxOptimalTasks rounds), below int8_t's maximum.
constexpr int kNoSchedule = 100;

}  // namespace

OptimalAllocator::OptimalAllocator(CompiledProblem* problem, int64_t max_cost_expansions,
                                   bool prefer_pair_first)
    : problem_(problem),
      max_cost_expansions_(max_cost_expansions),
      prefer_pair_first_(prefer_pair_first),
      min_rounds_(size_t{1} << problem->num_tasks(), -1),
      rounds_bound_(size_t{1} << problem->num_tasks(), -1),
      compatible_(problem->num_tasks(), 0) {
  for (int t = 0; t < problem->num_tasks(); ++t) {
    for (int j = 0; j < problem->num_tasks(); ++j) {
      for (int k = 0; k < problem->num_arms(); ++k) {
        if (j != t && problem->reachable(t, k) && problem->reachable(j, k)) compatible_[t] |= Bit(j);
      }
    }
  }
}

int OptimalAllocator::RoundsBound(TaskMask done) {
  int8_t& cached = rounds_bound_[done];
  if (cached < 0) cached = static_cast<int8_t>(PipelinedLowerBound(*problem_, done));
  return cached;
}

TaskMask OptimalAllocator::ChildOf(TaskMask done, const Move& move) {
  for (int t : move.task_on_arm) {
    if (t >= 0) done |= Bit(t);
  }
  return done;
}

uint64_t OptimalAllocator::Key(TaskMask done, const std::array<int, 2>& location) {
  return done | (static_cast<uint64_t>(location[0]) << 32) | (static_cast<uint64_t>(location[1]) << 40);
}

void OptimalAllocator::AllMoves(TaskMask done, std::vector<Move>* moves) {
  moves->clear();
  const int n = problem_->num_tasks();
  const TaskMask ready = problem_->Ready(done);
  if (problem_->num_arms() == 2) {
    for (int a = 0; a < n; ++a) {
      if ((ready & Bit(a)) == 0) continue;
      for (int b = 0; b < n; ++b) {
        if (b == a || (ready & Bit(b)) == 0) continue;
        if (problem_->PairFeasible(a, b, -1)) moves->push_back(Move{{a, b}, -1});
      }
    }
    // Pipelined: j is not ready, but its only undone predecessor is the ready i.
    const TaskMask waiting = problem_->all() & ~(done | ready);
    for (TaskMask is = ready; is != 0; is &= is - 1) {
      const int i = __builtin_ctzll(is);
      for (TaskMask js = waiting; js != 0; js &= js - 1) {
        const int j = __builtin_ctzll(js);
        if ((problem_->predecessors(j) & ~(done | Bit(i))) != 0 || !problem_->Pipelinable(i, j)) continue;
        if (problem_->PairFeasible(i, j, 1)) moves->push_back(Move{{i, j}, 1});
        if (problem_->PairFeasible(j, i, 0)) moves->push_back(Move{{j, i}, 0});
      }
    }
  }
  for (int t = 0; t < n; ++t) {
    if ((ready & Bit(t)) == 0 || !problem_->CanRunAlone(t)) continue;
    for (int k = 0; k < problem_->num_arms(); ++k) {
      if (!problem_->reachable(t, k)) continue;
      Move move;
      move.task_on_arm[k] = t;
      moves->push_back(move);
    }
  }
}

int OptimalAllocator::MinRounds(TaskMask done) {
  if (done == problem_->all()) return 0;
  if (min_rounds_[done] >= 0) return min_rounds_[done];
  ++round_expansions_;
  const int n = problem_->num_tasks();
  const int lower_bound = RoundsBound(done);
  int best = kNoSchedule;
  // Children are tried lazily, bigger rounds first, and the search stops once one meets the bound. A child
  // from which nothing finishes (kNoSchedule) never improves best.
  auto try_child = [&](TaskMask child) {
    const int known = min_rounds_[child];
    int rounds = kNoSchedule;
    if (child == problem_->all()) {
      rounds = 0;
    } else if (known >= 0) {
      rounds = known;
    } else if (1 + RoundsBound(child) < best) {
      rounds = MinRounds(child);
    }
    if (rounds < kNoSchedule) best = std::min(best, 1 + rounds);
    return best <= lower_bound;
  };
  auto store = [&]() {
    min_rounds_[done] = static_cast<int8_t>(best);
    return best;
  };
  const TaskMask ready = problem_->Ready(done);
  TaskMask covered = 0;
  if (problem_->num_arms() == 2) {
    for (TaskMask as = ready; as != 0; as &= as - 1) {
      const int a = __builtin_ctzll(as);
      for (TaskMask bs = ready & ~(Bit(a + 1) - 1); bs != 0; bs &= bs - 1) {
        const int b = __builtin_ctzll(bs);
        if (!problem_->PairFeasible(a, b, -1) && !problem_->PairFeasible(b, a, -1)) continue;
        covered |= Bit(a) | Bit(b);
        if (try_child(done | Bit(a) | Bit(b))) return store();
      }
    }
    for (TaskMask is = ready; is != 0; is &= is - 1) {
      const int i = __builtin_ctzll(is);
      for (int j = 0; j < n; ++j) {
        if (((done | ready) & Bit(j)) != 0 || (problem_->predecessors(j) & ~(done | Bit(i))) != 0 ||
            !problem_->Pipelinable(i, j)) {
          continue;
        }
        if (!problem_->PairFeasible(i, j, 1) && !problem_->PairFeasible(j, i, 0)) continue;
        covered |= Bit(i);
        if (try_child(done | Bit(i) | Bit(j))) return store();
      }
    }
  }
  // A single is dominated by any pair containing its task (f is monotone in done).
  for (TaskMask ts = ready & ~covered; ts != 0; ts &= ts - 1) {
    if (!problem_->CanRunAlone(__builtin_ctzll(ts))) continue;
    if (try_child(done | Bit(__builtin_ctzll(ts)))) return store();
  }
  return store();
}

void OptimalAllocator::ApproachFromPlaces(TaskMask done, std::vector<double>* approach) const {
  // An undone task is approached from an arm's current location or from the place of another undone task
  // that one of its arms can do first.
  const TaskMask undone = problem_->all() & ~done;
  approach->assign(problem_->num_tasks(), kInfinity);
  for (TaskMask rest = undone; rest != 0; rest &= rest - 1) {
    const int t = __builtin_ctzll(rest);
    double best = kInfinity;
    for (TaskMask others = undone & compatible_[t]; others != 0; others &= others - 1) {
      best = std::min(best, problem_->LocationToPick(__builtin_ctzll(others), t));
    }
    (*approach)[t] = best;
  }
}

double OptimalAllocator::CostLowerBound(TaskMask done, const std::array<int, 2>& location,
                                        const std::vector<double>& approach_from_places) const {
  double bound = 0.0;
  for (TaskMask rest = problem_->all() & ~done; rest != 0; rest &= rest - 1) {
    const int t = __builtin_ctzll(rest);
    double approach = approach_from_places[t];
    for (int k = 0; k < problem_->num_arms(); ++k) {
      if (problem_->reachable(t, k)) approach = std::min(approach, problem_->LocationToPick(location[k], t));
    }
    bound += approach + problem_->PickToPlace(t);
  }
  return bound;
}

void OptimalAllocator::CostMoves(TaskMask done, const std::array<int, 2>& location,
                                 const std::vector<double>& approach_from_places,
                                 std::vector<CostMove>* out) {
  out->clear();
  const int rounds_to_go = MinRounds(done);
  std::vector<Move> moves;
  AllMoves(done, &moves);
  for (const Move& move : moves) {
    CostMove cost_move;
    cost_move.move = move;
    cost_move.child = ChildOf(done, move);
    // Only round-optimal moves; the bound rules most children out without searching them.
    int child_rounds = 0;
    if (cost_move.child != problem_->all()) {
      child_rounds = min_rounds_[cost_move.child];
      if (child_rounds < 0) {
        child_rounds = RoundsBound(cost_move.child) > rounds_to_go - 1 ? std::numeric_limits<int>::max()
                                                                       : MinRounds(cost_move.child);
      }
    }
    if (child_rounds != rounds_to_go - 1) continue;
    cost_move.location = location;
    for (int k = 0; k < problem_->num_arms(); ++k) {
      const int t = move.task_on_arm[k];
      if (t < 0) continue;
      cost_move.cost += problem_->ActionCost(location[k], t);
      cost_move.location[k] = t;
    }
    // The parent's place minima range over a superset of the child's undone tasks: still a lower bound.
    cost_move.bound =
        cost_move.cost + CostLowerBound(cost_move.child, cost_move.location, approach_from_places);
    out->push_back(cost_move);
  }
  // The root is the only state with done == 0 (every move adds a task).
  if (prefer_pair_first_ && done == 0) {
    auto is_pair = [](const CostMove& m) { return m.move.task_on_arm[0] >= 0 && m.move.task_on_arm[1] >= 0; };
    if (std::any_of(out->begin(), out->end(), is_pair)) {
      out->erase(std::remove_if(out->begin(), out->end(), [&](const CostMove& m) { return !is_pair(m); }),
                 out->end());
    }
  }
  std::stable_sort(out->begin(), out->end(),
                   [](const CostMove& x, const CostMove& y) { return x.bound < y.bound; });
}

void OptimalAllocator::RecordComplete(TaskMask done, const std::array<int, 2>& location, double cost_so_far,
                                      double cost_to_go) {
  if (cost_so_far + cost_to_go >= best_complete_cost_) return;
  std::vector<Move> moves = path_;
  if (!Reconstruct(done, location, &moves)) return;
  best_complete_cost_ = cost_so_far + cost_to_go;
  best_complete_ = std::move(moves);
}

bool OptimalAllocator::Reconstruct(TaskMask done, std::array<int, 2> location,
                                   std::vector<Move>* moves) const {
  while (done != problem_->all()) {
    auto it = cost_memo_.find(Key(done, location));
    if (it == cost_memo_.end() || !it->second.exact || ChildOf(done, it->second.best) == done) return false;
    const Move& best = it->second.best;
    moves->push_back(best);
    for (int k = 0; k < problem_->num_arms(); ++k) {
      if (best.task_on_arm[k] >= 0) location[k] = best.task_on_arm[k];
    }
    done = ChildOf(done, best);
  }
  return true;
}

double OptimalAllocator::Search(TaskMask done, const std::array<int, 2>& location, double bound,
                                double cost_so_far, bool* exact) {
  *exact = false;
  if (done == problem_->all()) {
    *exact = true;
    RecordComplete(done, location, cost_so_far, 0.0);
    return 0.0;
  }
  const uint64_t key = Key(done, location);
  auto it = cost_memo_.find(key);
  if (it != cost_memo_.end() && (it->second.exact || it->second.value >= bound)) {
    *exact = it->second.exact;
    if (*exact) RecordComplete(done, location, cost_so_far, it->second.value);
    return it->second.value;
  }
  std::vector<double> approach_from_places;
  ApproachFromPlaces(done, &approach_from_places);
  const double heuristic = CostLowerBound(done, location, approach_from_places);
  if (heuristic >= bound) return heuristic;
  if (++cost_expansions_ > max_cost_expansions_) {
    aborted_ = true;
    return kInfinity;
  }
  std::vector<CostMove> moves;
  CostMoves(done, location, approach_from_places, &moves);
  double best = kInfinity;
  double lower = kInfinity;
  Move best_move;
  for (const CostMove& move : moves) {
    const double limit = std::min(bound, best);
    if (move.bound >= limit) {
      lower = std::min(lower, move.bound);
      break;
    }
    bool child_exact = false;
    path_.push_back(move.move);
    const double to_go =
        Search(move.child, move.location, limit - move.cost, cost_so_far + move.cost, &child_exact);
    path_.pop_back();
    if (aborted_) return kInfinity;
    const double total = move.cost + to_go;
    if (child_exact && total < limit) {
      best = total;
      best_move = move.move;
    } else {
      lower = std::min(lower, std::max(total, limit));
    }
  }
  CostEntry& entry = cost_memo_[key];
  if (best < kInfinity) {
    entry = CostEntry{best, true, best_move};
    *exact = true;
    return best;
  }
  lower = std::max(lower, bound);
  entry.value = std::max(entry.value, lower);
  return lower;
}

OptimalResult OptimalAllocator::Solve() {
  OptimalResult result;
  if (MinRounds(0) >= kNoSchedule) {
    result.no_schedule = true;
    result.expansions = round_expansions_;
    return result;
  }
  std::array<int, 2> start = {problem_->StartLocation(0),
                              problem_->num_arms() == 2 ? problem_->StartLocation(1) : 0};

  // Incumbent: greedy descent along round-optimal moves by cost + lower bound.
  {
    TaskMask done = 0;
    std::array<int, 2> location = start;
    std::vector<CostMove> moves;
    std::vector<double> approach_from_places;
    while (done != problem_->all()) {
      ApproachFromPlaces(done, &approach_from_places);
      CostMoves(done, location, approach_from_places, &moves);
      // MinRounds(done) is attained by some child, so a round-optimal move always exists.
      const CostMove& pick = moves.front();
      result.moves.push_back(pick.move);
      result.cost_m += pick.cost;
      done = pick.child;
      location = pick.location;
    }
  }
  const double incumbent_bound = result.cost_m - 1e-9 * (1.0 + result.cost_m);
  best_complete_cost_ = result.cost_m;
  bool exact = false;
  Search(0, start, incumbent_bound, 0.0, &exact);
  result.cost_optimal = !aborted_;
  // Every schedule recorded during the search is complete and round-optimal, aborted or not.
  if (!best_complete_.empty() && best_complete_cost_ < result.cost_m) {
    result.moves = best_complete_;
    result.cost_m = 0.0;
    std::array<int, 2> location = start;
    for (const Move& move : result.moves) {
      for (int k = 0; k < problem_->num_arms(); ++k) {
        const int t = move.task_on_arm[k];
        if (t < 0) continue;
        result.cost_m += problem_->ActionCost(location[k], t);
        location[k] = t;
      }
    }
  } else if (exact) {
    // The search proved a cheaper schedule exists but could not rebuild it (an internal invariant broke):
    // keep the incumbent and do not claim optimality.
    result.cost_optimal = false;
  }
  result.expansions = round_expansions_ + cost_expansions_;
  return result;
}

}  // namespace exs2d::coordinator::internal
