// Proves kOptimal against an exhaustive search written independently of it (plain enumeration of every
// round sequence, no bounds beyond "tasks left fit in the rounds left"), on hundreds of seeded random DAGs of
// at most 8 subtasks with random reachability and random pair feasibility. Every mode's schedule is also
// re-validated from scratch: one action per arm per round, every subtask once, reachability, precedence (with
// the pipelining rule only where allowed), pair feasibility, and the paper's cost recomputed.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "services/coordinator/scheduling/scheduler.h"

namespace exs2d::coordinator {
namespace {

struct Case {
  SchedulingProblem problem;
  std::vector<std::vector<int>> predecessors;  // By index.
  // feasible[a][b]: task a on arm 0 together with task b on arm 1.
  std::vector<std::vector<bool>> feasible;
  std::string name;
};

Case MakeCase(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Case c;
  const int n = 1 + static_cast<int>(rng() % 8);
  const int arms = (rng() % 10 == 0) ? 1 : 2;
  const double edge_probability = std::vector<double>{0.0, 0.15, 0.35, 0.6, 1.0}[rng() % 5];
  const double infeasible_probability = std::vector<double>{0.0, 0.0, 0.3, 0.7}[rng() % 4];
  const double one_sided_probability = std::vector<double>{0.0, 0.3, 0.6}[rng() % 3];
  c.name = absl::StrCat("seed=", seed, " n=", n, " arms=", arms, " p_edge=", edge_probability,
                        " p_infeasible=", infeasible_probability);
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  c.predecessors.assign(n, {});
  for (int x = 0; x < n; ++x) {
    for (int y = x + 1; y < n; ++y) {
      // A chain-like bias keeps pipelining opportunities frequent.
      const double p = (y == x + 1) ? std::max(edge_probability, 0.0) : edge_probability / 3.0;
      if (unit(rng) < p) c.predecessors[order[y]].push_back(order[x]);
    }
  }
  auto position = [&]() {
    return Eigen::Vector3d(0.14 + 0.35 * unit(rng), -0.45 + 0.9 * unit(rng), 0.02 + 0.1 * unit(rng));
  };
  for (int i = 0; i < n; ++i) {
    SchedulingTask task;
    task.id = absl::StrCat("t", i);
    for (int p : c.predecessors[i]) task.predecessors.push_back(absl::StrCat("t", p));
    task.pick_position_m = position();
    task.place_position_m = position();
    if (arms == 1) {
      task.reachable_by_arm = {true};
    } else if (unit(rng) < one_sided_probability) {
      const bool left = rng() % 2 == 0;
      task.reachable_by_arm = {left, !left};
    } else {
      task.reachable_by_arm = {true, true};
    }
    c.problem.tasks.push_back(task);
  }
  c.problem.arms.push_back({"left", position(), Eigen::Vector3d(0, 0.25, 0)});
  if (arms == 2) c.problem.arms.push_back({"right", position(), Eigen::Vector3d(0, -0.25, 0)});
  c.feasible.assign(n, std::vector<bool>(n, true));
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) c.feasible[a][b] = unit(rng) >= infeasible_probability;
  }
  // A few cases start part-way through: done = a predecessor-closed prefix of the topological order.
  if (rng() % 4 == 0 && n > 2) {
    std::set<int> done;
    for (int step = 0; step < n / 2; ++step) {
      for (int i = 0; i < n; ++i) {
        if (done.count(i)) continue;
        if (std::all_of(c.predecessors[i].begin(), c.predecessors[i].end(),
                        [&](int p) { return done.count(p) > 0; })) {
          done.insert(i);
          break;
        }
      }
    }
    for (int i : done) c.problem.done.push_back(absl::StrCat("t", i));
  }
  return c;
}

int IndexOf(const std::string& id) { return std::stoi(id.substr(1)); }

// Feasibility as the oracle sees it, keyed by (task on arm 0, task on arm 1).
void InstallOracle(Case* c, int* calls) {
  const std::vector<std::vector<bool>>* feasible = &c->feasible;
  const std::vector<SchedulingArm>* arms = &c->problem.arms;
  c->problem.pair_feasible = [feasible, arms, calls](const PairAssignment& pair) {
    ++*calls;
    EXPECT_NE(pair.first.arm, pair.second.arm);
    const bool first_on_arm0 = pair.first.arm == (*arms)[0].name;
    const int a = IndexOf(first_on_arm0 ? pair.first.subtask_id : pair.second.subtask_id);
    const int b = IndexOf(first_on_arm0 ? pair.second.subtask_id : pair.first.subtask_id);
    return (*feasible)[a][b];
  };
}

// ---- The independent exhaustive search. ----
class BruteForce {
 public:
  explicit BruteForce(const Case& c) : c_(c), n_(static_cast<int>(c.problem.tasks.size())) {
    arms_ = static_cast<int>(c.problem.arms.size());
    for (const std::string& id : c.problem.done) initial_done_ |= 1u << IndexOf(id);
  }

  int MinRounds() {
    std::map<uint32_t, int> distance{{initial_done_, 0}};
    std::vector<uint32_t> frontier{initial_done_};
    const uint32_t all = (1u << n_) - 1;
    while (!frontier.empty()) {
      std::vector<uint32_t> next;
      for (uint32_t done : frontier) {
        if (done == all) return distance[done];
        for (const Round& round : Rounds(done)) {
          const uint32_t child = done | round.mask;
          if (distance.emplace(child, distance[done] + 1).second) next.push_back(child);
        }
      }
      frontier = std::move(next);
    }
    return -1;
  }

  double MinCost(int rounds) {
    best_ = std::numeric_limits<double>::infinity();
    std::vector<Eigen::Vector3d> ee;
    for (const SchedulingArm& arm : c_.problem.arms) ee.push_back(arm.end_effector_position_m);
    Enumerate(initial_done_, ee, rounds, 0.0);
    return best_;
  }

 private:
  struct Round {
    int task_on_arm[2] = {-1, -1};
    uint32_t mask = 0;
  };

  bool Ready(uint32_t done, int t) const {
    for (int p : c_.predecessors[t]) {
      if (!(done & (1u << p))) return false;
    }
    return true;
  }
  bool ReadyAfter(uint32_t done, int first, int second) const {
    bool depends = false;
    for (int p : c_.predecessors[second]) {
      if (p == first) {
        depends = true;
      } else if (!(done & (1u << p))) {
        return false;
      }
    }
    return depends;
  }

  std::vector<Round> Rounds(uint32_t done) const {
    std::vector<Round> rounds;
    for (int a = -1; a < n_; ++a) {
      for (int b = -1; b < (arms_ == 2 ? n_ : 0); ++b) {
        if (a < 0 && b < 0) continue;
        if (a >= 0 && b >= 0 && a == b) continue;
        if ((a >= 0 && (done & (1u << a))) || (b >= 0 && (done & (1u << b)))) continue;
        if (a >= 0 && !c_.problem.tasks[a].reachable_by_arm[0]) continue;
        if (b >= 0 && !c_.problem.tasks[b].reachable_by_arm[1]) continue;
        bool allowed;
        if (a < 0 || b < 0) {
          allowed = Ready(done, a < 0 ? b : a);
        } else {
          const bool both_ready = Ready(done, a) && Ready(done, b);
          const bool b_after_a = Ready(done, a) && ReadyAfter(done, a, b);
          const bool a_after_b = Ready(done, b) && ReadyAfter(done, b, a);
          allowed = (both_ready || b_after_a || a_after_b) && c_.feasible[a][b];
        }
        if (!allowed) continue;
        Round round;
        round.task_on_arm[0] = a;
        round.task_on_arm[1] = b;
        if (a >= 0) round.mask |= 1u << a;
        if (b >= 0) round.mask |= 1u << b;
        rounds.push_back(round);
      }
    }
    return rounds;
  }

  void Enumerate(uint32_t done, const std::vector<Eigen::Vector3d>& ee, int rounds_left, double cost) {
    const uint32_t all = (1u << n_) - 1;
    if (done == all) {
      best_ = std::min(best_, cost);
      return;
    }
    const int left = n_ - __builtin_popcount(done);
    if (rounds_left == 0 || left > rounds_left * arms_) return;
    for (const Round& round : Rounds(done)) {
      std::vector<Eigen::Vector3d> next = ee;
      double added = 0.0;
      for (int k = 0; k < arms_; ++k) {
        const int t = round.task_on_arm[k];
        if (t < 0) continue;
        const SchedulingTask& task = c_.problem.tasks[t];
        added +=
            (ee[k] - task.pick_position_m).norm() + (task.pick_position_m - task.place_position_m).norm();
        next[k] = task.place_position_m;
      }
      Enumerate(done | round.mask, next, rounds_left - 1, cost + added);
    }
  }

  const Case& c_;
  int n_;
  int arms_ = 2;
  uint32_t initial_done_ = 0;
  double best_ = 0.0;
};

// ---- Independent validation of a returned schedule. ----
void ExpectValid(const Case& c, const Schedule& schedule, bool allow_pipelining,
                 bool allow_precedence_violation) {
  const int n = static_cast<int>(c.problem.tasks.size());
  uint32_t done = 0;
  for (const std::string& id : c.problem.done) done |= 1u << IndexOf(id);
  std::vector<Eigen::Vector3d> ee;
  for (const SchedulingArm& arm : c.problem.arms) ee.push_back(arm.end_effector_position_m);
  double total = 0.0;
  for (const ScheduledRound& round : schedule.rounds) {
    ASSERT_GE(round.actions.size(), 1u);
    ASSERT_LE(round.actions.size(), c.problem.arms.size());
    std::set<int> arms_used;
    uint32_t added = 0;
    int task_on_arm[2] = {-1, -1};
    for (const ScheduledAction& action : round.actions) {
      ASSERT_GE(action.arm_index, 0);
      ASSERT_LT(action.arm_index, static_cast<int>(c.problem.arms.size()));
      EXPECT_EQ(action.arm, c.problem.arms[action.arm_index].name);
      EXPECT_TRUE(arms_used.insert(action.arm_index).second) << "two actions on one arm";
      const int t = IndexOf(action.subtask_id);
      EXPECT_EQ(action.subtask_index, t);
      EXPECT_FALSE(done & (1u << t)) << action.subtask_id << " scheduled twice";
      EXPECT_TRUE(c.problem.tasks[t].reachable_by_arm[action.arm_index])
          << "unreachable " << action.subtask_id;
      added |= 1u << t;
      task_on_arm[action.arm_index] = t;
      const SchedulingTask& task = c.problem.tasks[t];
      const double cost = (ee[action.arm_index] - task.pick_position_m).norm() +
                          (task.pick_position_m - task.place_position_m).norm();
      EXPECT_NEAR(action.cost_m, cost, 1e-9);
      total += cost;
    }
    for (const ScheduledAction& action : round.actions) {
      const int t = IndexOf(action.subtask_id);
      bool ready = true;
      for (int p : c.predecessors[t]) ready = ready && (done & (1u << p));
      if (action.place_after_subtask_id.empty()) {
        if (!allow_precedence_violation) {
          EXPECT_TRUE(ready) << action.subtask_id << " not ready";
        }
        EXPECT_EQ(action.violates_precedence, !ready);
      } else {
        ASSERT_TRUE(allow_pipelining) << "pipelined round in a mode that must not pipeline";
        const int first = IndexOf(action.place_after_subtask_id);
        ASSERT_TRUE(added & (1u << first)) << "place_after names a subtask outside the round";
        bool depends = false;
        for (int p : c.predecessors[t]) {
          if (p == first) {
            depends = true;
          } else {
            EXPECT_TRUE(done & (1u << p)) << action.subtask_id << " has another undone predecessor";
          }
        }
        EXPECT_TRUE(depends);
        for (int p : c.predecessors[first]) EXPECT_TRUE(done & (1u << p));
      }
    }
    if (round.actions.size() == 2) {
      EXPECT_TRUE(c.feasible[task_on_arm[0]][task_on_arm[1]]) << "infeasible pair";
    }
    for (const ScheduledAction& action : round.actions) {
      ee[action.arm_index] = c.problem.tasks[IndexOf(action.subtask_id)].place_position_m;
    }
    done |= added;
  }
  EXPECT_EQ(done, (1u << n) - 1) << "not every subtask scheduled";
  EXPECT_NEAR(schedule.total_cost_m, total, 1e-9);
}

constexpr int kCases = 400;

TEST(SchedulerBruteForceTest, OptimalReachesTheTrueMinimumRoundsThenCost) {
  int proven = 0;
  int pipelined_cases = 0;
  int refused_cases = 0;
  int saved_rounds_over_greedy = 0;
  for (uint32_t seed = 1; seed <= kCases; ++seed) {
    Case c = MakeCase(seed);
    int calls = 0;
    InstallOracle(&c, &calls);
    SCOPED_TRACE(c.name);
    SchedulerOptions options;
    options.mode = AllocationMode::kOptimal;
    options.max_cost_search_expansions = 10'000'000;
    absl::StatusOr<Schedule> schedule = PlanSchedule(c.problem, options);
    ASSERT_TRUE(schedule.ok()) << schedule.status();
    ExpectValid(c, *schedule, /*allow_pipelining=*/true, /*allow_precedence_violation=*/false);
    BruteForce brute_force(c);
    const int min_rounds = brute_force.MinRounds();
    EXPECT_EQ(static_cast<int>(schedule->rounds.size()), min_rounds);
    EXPECT_TRUE(schedule->rounds_optimal);
    EXPECT_LE(schedule->lower_bound.with_pipelining(), min_rounds);
    EXPECT_TRUE(schedule->cost_optimal);
    EXPECT_NEAR(schedule->total_cost_m, brute_force.MinCost(min_rounds), 1e-9);
    EXPECT_EQ(schedule->pair_feasibility_calls, calls);
    proven += schedule->cost_optimal ? 1 : 0;
    pipelined_cases += std::any_of(schedule->rounds.begin(), schedule->rounds.end(),
                                   [](const ScheduledRound& round) { return round.pipelined(); });
    refused_cases += std::any_of(c.feasible.begin(), c.feasible.end(), [](const std::vector<bool>& row) {
      return std::find(row.begin(), row.end(), false) != row.end();
    });
    absl::StatusOr<Schedule> greedy = PlanSchedule(c.problem, SchedulerOptions{AllocationMode::kPaperGreedy});
    ASSERT_TRUE(greedy.ok());
    saved_rounds_over_greedy += static_cast<int>(greedy->rounds.size() - schedule->rounds.size());
  }
  EXPECT_EQ(proven, kCases);
  // The random cases exercise what they are meant to.
  EXPECT_GT(pipelined_cases, kCases / 5);
  EXPECT_GT(refused_cases, kCases / 4);
  EXPECT_GT(saved_rounds_over_greedy, kCases / 5);
  std::printf("pipelined cases %d, cases with infeasible pairs %d, rounds saved over paper_greedy %d\n",
              pipelined_cases, refused_cases, saved_rounds_over_greedy);
}

TEST(SchedulerBruteForceTest, OptimalWithATinyCostBudgetStillHasMinimumRounds) {
  for (uint32_t seed = 1; seed <= kCases; ++seed) {
    Case c = MakeCase(seed);
    int calls = 0;
    InstallOracle(&c, &calls);
    SCOPED_TRACE(c.name);
    SchedulerOptions options;
    options.mode = AllocationMode::kOptimal;
    options.max_cost_search_expansions = 1;
    absl::StatusOr<Schedule> schedule = PlanSchedule(c.problem, options);
    ASSERT_TRUE(schedule.ok()) << schedule.status();
    ExpectValid(c, *schedule, true, false);
    EXPECT_EQ(static_cast<int>(schedule->rounds.size()), BruteForce(c).MinRounds());
  }
}

TEST(SchedulerBruteForceTest, EveryModeProducesAValidScheduleNoBetterThanOptimal) {
  for (uint32_t seed = 1; seed <= kCases; ++seed) {
    Case c = MakeCase(seed);
    int calls = 0;
    InstallOracle(&c, &calls);
    SCOPED_TRACE(c.name);
    const int min_rounds = BruteForce(c).MinRounds();
    const int remaining = static_cast<int>(c.problem.tasks.size() - c.problem.done.size());
    for (AllocationMode mode :
         {AllocationMode::kPaperGreedy, AllocationMode::kFixed, AllocationMode::kSequential}) {
      for (FixedRule rule : {FixedRule::kBySide, FixedRule::kByIndexParity}) {
        if (mode != AllocationMode::kFixed && rule == FixedRule::kByIndexParity) continue;
        SCOPED_TRACE(AllocationModeName(mode));
        SchedulerOptions options;
        options.mode = mode;
        options.fixed_rule = rule;
        absl::StatusOr<Schedule> schedule = PlanSchedule(c.problem, options);
        ASSERT_TRUE(schedule.ok()) << schedule.status();
        ExpectValid(c, *schedule, /*allow_pipelining=*/false, /*allow_precedence_violation=*/false);
        const int rounds = static_cast<int>(schedule->rounds.size());
        EXPECT_GE(rounds, min_rounds);
        EXPECT_GE(rounds, schedule->lower_bound.no_pipelining());
        if (mode == AllocationMode::kSequential) {
          EXPECT_EQ(rounds, remaining);
        }
      }
    }
    SchedulerOptions options;
    options.mode = AllocationMode::kNoPrecedence;
    absl::StatusOr<Schedule> schedule = PlanSchedule(c.problem, options);
    ASSERT_TRUE(schedule.ok()) << schedule.status();
    ExpectValid(c, *schedule, /*allow_pipelining=*/false, /*allow_precedence_violation=*/true);
  }
}

TEST(SchedulerBruteForceTest, NextRoundOfOptimalStartsAMinimumSchedule) {
  for (uint32_t seed = 1; seed <= 100; ++seed) {
    Case c = MakeCase(seed);
    int calls = 0;
    InstallOracle(&c, &calls);
    SCOPED_TRACE(c.name);
    SchedulerOptions options;
    options.mode = AllocationMode::kOptimal;
    const int before = BruteForce(c).MinRounds();
    absl::StatusOr<ScheduledRound> round = PlanNextRound(c.problem, options);
    ASSERT_TRUE(round.ok()) << round.status();
    for (const ScheduledAction& action : round->actions) c.problem.done.push_back(action.subtask_id);
    EXPECT_EQ(BruteForce(c).MinRounds(), before - 1);
  }
}

}  // namespace
}  // namespace exs2d::coordinator
