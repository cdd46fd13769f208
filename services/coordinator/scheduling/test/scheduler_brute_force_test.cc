// Proves kOptimal against an exhaustive search written independently of it (plain enumeration of every
// round sequence, no bounds beyond "tasks left fit in the rounds left"), on hundreds of seeded random DAGs of
// at most 8 subtasks with random reachability (including relay tasks: pick reached by one arm only, place by
// the other only, so two legs) and random pair feasibility. Every mode's schedule is also re-validated from
// scratch: one action per arm per round, every action once, reachability, precedence (with the pipelining
// rule only where allowed; a final leg never with or before its relay leg), pair feasibility, and the
// paper's cost recomputed. A second family of cases adds simultaneity groups (pairs of independent subtasks
// that must share a round, one per arm): the enumeration only allows a member in a round with its partner,
// both ready, never pipelined, and the scheduler must match its minimum rounds and cost, or fail with
// FAILED_PRECONDITION exactly when no schedule exists.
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
#include "common/domain/subtask.h"
#include "services/coordinator/scheduling/scheduler.h"

namespace exs2d::coordinator {
namespace {

struct Case {
  SchedulingProblem problem;
  std::vector<std::vector<int>> predecessors;  // By index.
  std::vector<int> relay_giver;                // By index: the arm of the relay leg, -1 for a normal task.
  // feasible[a][b]: task a on arm 0 together with task b on arm 1.
  std::vector<std::vector<bool>> feasible;
  std::string name;
  std::vector<int> partner;  // By index: the other member of the task's simultaneity group, -1 for none.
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
  const double relay_probability = arms == 2 ? std::vector<double>{0.0, 0.0, 0.2, 0.5}[rng() % 4] : 0.0;
  c.name = absl::StrCat("seed=", seed, " n=", n, " arms=", arms, " p_edge=", edge_probability,
                        " p_infeasible=", infeasible_probability, " p_relay=", relay_probability);
  c.relay_giver.assign(n, -1);
  c.partner.assign(n, -1);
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
    } else if (unit(rng) < relay_probability) {
      // Pick only by the giver, place only by the other arm; sometimes the taker also reaches the pick (still
      // no arm end to end, and still only one way round).
      const int giver = static_cast<int>(rng() % 2);
      c.relay_giver[i] = giver;
      task.reachable_by_arm = {false, false};
      task.pick_reachable_by_arm = {giver == 0, giver == 1};
      task.place_reachable_by_arm = {giver == 1, giver == 0};
      if (rng() % 3 == 0) task.pick_reachable_by_arm[1 - giver] = true;
      if (rng() % 2 == 0) task.relay_position_m = position();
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

// A two-arm case with simultaneity groups: random pairs of independent, non-relay subtasks, kept only when
// the groups leave the plan schedulable in principle (domain::ValidateSubtaskDag); a done prefix that would
// split a group is dropped.
Case MakeGroupCase(uint32_t seed) {
  Case c;
  for (uint32_t attempt = 0;; ++attempt) {
    c = MakeCase(100'000 + seed * 7 + attempt);
    if (c.problem.arms.size() == 2 && c.problem.tasks.size() >= 2) break;
  }
  std::mt19937 rng(seed);
  const int n = static_cast<int>(c.problem.tasks.size());
  std::vector<std::set<int>> ancestors(n);
  for (bool changed = true; changed;) {
    changed = false;
    for (int i = 0; i < n; ++i) {
      for (int p : c.predecessors[i]) {
        size_t before = ancestors[i].size();
        ancestors[i].insert(p);
        ancestors[i].insert(ancestors[p].begin(), ancestors[p].end());
        changed = changed || ancestors[i].size() != before;
      }
    }
  }
  auto subtasks = [&]() {
    std::vector<domain::Subtask> out;
    for (const SchedulingTask& task : c.problem.tasks) {
      domain::Subtask subtask;
      subtask.id = task.id;
      subtask.predecessors = task.predecessors;
      subtask.simultaneity_group = task.simultaneity_group;
      out.push_back(subtask);
    }
    return out;
  };
  int groups = 0;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (c.partner[a] >= 0 || c.partner[b] >= 0 || c.relay_giver[a] >= 0 || c.relay_giver[b] >= 0) continue;
      if (ancestors[a].count(b) || ancestors[b].count(a) || rng() % 3 != 0) continue;
      const std::string name = absl::StrCat("g", a);
      c.problem.tasks[a].simultaneity_group = name;
      c.problem.tasks[b].simultaneity_group = name;
      if (!domain::ValidateSubtaskDag(subtasks()).ok()) {
        c.problem.tasks[a].simultaneity_group.clear();
        c.problem.tasks[b].simultaneity_group.clear();
        continue;
      }
      // Reach: at least one way round (the scheduler's NOT_FOUND case has its own unit test).
      std::vector<bool>& ra = c.problem.tasks[a].reachable_by_arm;
      std::vector<bool>& rb = c.problem.tasks[b].reachable_by_arm;
      if (!((ra[0] && rb[1]) || (ra[1] && rb[0]))) {
        ra = {true, true};
        rb = {true, true};
      }
      c.partner[a] = b;
      c.partner[b] = a;
      ++groups;
    }
  }
  std::set<std::string> done(c.problem.done.begin(), c.problem.done.end());
  for (int t = 0; t < n; ++t) {
    if (c.partner[t] >= 0 &&
        done.count(c.problem.tasks[t].id) != done.count(c.problem.tasks[c.partner[t]].id)) {
      c.problem.done.clear();
      break;
    }
  }
  c.name += absl::StrCat(" groups=", groups, " done=", c.problem.done.size());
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

// ---- The independent exhaustive search, over actions ("legs"): one per task, two for a relay task. ----
struct Leg {
  int task = -1;
  bool relay = false;      // The relay leg (pick -> relay point).
  bool final_leg = false;  // The final leg (relay point -> place).
  int only_arm = -1;       // -1: the task's reachable_by_arm decides.
  Eigen::Vector3d pick = Eigen::Vector3d::Zero();
  Eigen::Vector3d place = Eigen::Vector3d::Zero();
  std::vector<int> predecessors;  // Leg indices.
  int hard_predecessor = -1;      // Not pipelinable with it.
  int partner = -1;               // Leg index of the simultaneity group's other member.
};

// The remaining legs of a case, and the leg that completes each task (-1 when done).
struct Legs {
  std::vector<Leg> legs;
  std::vector<int> first;  // By task.
  std::vector<int> last;   // By task.
};

Legs MakeLegs(const Case& c) {
  const int n = static_cast<int>(c.problem.tasks.size());
  std::set<int> done;
  for (const std::string& id : c.problem.done) done.insert(IndexOf(id));
  Legs out;
  out.first.assign(n, -1);
  out.last.assign(n, -1);
  for (int t = 0; t < n; ++t) {
    if (done.count(t)) continue;
    const SchedulingTask& task = c.problem.tasks[t];
    if (c.relay_giver[t] < 0) {
      Leg leg;
      leg.task = t;
      leg.pick = task.pick_position_m;
      leg.place = task.place_position_m;
      out.first[t] = out.last[t] = static_cast<int>(out.legs.size());
      out.legs.push_back(leg);
      continue;
    }
    const Eigen::Vector3d relay =
        task.relay_position_m ? *task.relay_position_m : 0.5 * (task.pick_position_m + task.place_position_m);
    Leg to_relay;
    to_relay.task = t;
    to_relay.relay = true;
    to_relay.only_arm = c.relay_giver[t];
    to_relay.pick = task.pick_position_m;
    to_relay.place = relay;
    Leg from_relay;
    from_relay.task = t;
    from_relay.final_leg = true;
    from_relay.only_arm = 1 - c.relay_giver[t];
    from_relay.pick = relay;
    from_relay.place = task.place_position_m;
    out.first[t] = static_cast<int>(out.legs.size());
    out.legs.push_back(to_relay);
    out.last[t] = static_cast<int>(out.legs.size());
    from_relay.predecessors = {out.first[t]};
    from_relay.hard_predecessor = out.first[t];
    out.legs.push_back(from_relay);
  }
  for (Leg& leg : out.legs) {
    if (c.partner[leg.task] >= 0) leg.partner = out.first[c.partner[leg.task]];
    if (leg.final_leg) continue;
    for (int p : c.predecessors[leg.task]) {
      if (out.last[p] >= 0) leg.predecessors.push_back(out.last[p]);
    }
  }
  return out;
}

bool LegOnArm(const Case& c, const Leg& leg, int arm) {
  if (leg.only_arm >= 0) return leg.only_arm == arm;
  return c.problem.tasks[leg.task].reachable_by_arm[arm];
}

class BruteForce {
 public:
  explicit BruteForce(const Case& c) : c_(c), legs_(MakeLegs(c)), n_(static_cast<int>(legs_.legs.size())) {
    arms_ = static_cast<int>(c.problem.arms.size());
  }

  int MinRounds(uint32_t from = 0) {
    std::map<uint32_t, int> distance{{from, 0}};
    std::vector<uint32_t> frontier{from};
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

  // Some minimum-round schedule starts with a round of two actions.
  bool PairFirstIsOptimal() {
    const int best = MinRounds();
    for (const Round& round : Rounds(0u)) {
      if (round.leg_on_arm[0] >= 0 && round.leg_on_arm[1] >= 0 && 1 + MinRounds(round.mask) == best)
        return true;
    }
    return false;
  }

  double MinCost(int rounds) {
    best_ = std::numeric_limits<double>::infinity();
    std::vector<Eigen::Vector3d> ee;
    for (const SchedulingArm& arm : c_.problem.arms) ee.push_back(arm.end_effector_position_m);
    Enumerate(0u, ee, rounds, 0.0);
    return best_;
  }

 private:
  struct Round {
    int leg_on_arm[2] = {-1, -1};
    uint32_t mask = 0;
  };

  bool Ready(uint32_t done, int l) const {
    for (int p : legs_.legs[l].predecessors) {
      if (!(done & (1u << p))) return false;
    }
    return true;
  }
  bool ReadyAfter(uint32_t done, int first, int second) const {
    if (legs_.legs[second].hard_predecessor == first) return false;
    bool depends = false;
    for (int p : legs_.legs[second].predecessors) {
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
        if (a >= 0 && !LegOnArm(c_, legs_.legs[a], 0)) continue;
        if (b >= 0 && !LegOnArm(c_, legs_.legs[b], 1)) continue;
        bool allowed;
        const bool grouped = (a >= 0 && legs_.legs[a].partner >= 0) || (b >= 0 && legs_.legs[b].partner >= 0);
        if (grouped) {
          // Exactly the two members, both ready: no single member, no member beside another subtask.
          allowed = a >= 0 && b >= 0 && legs_.legs[a].partner == b && Ready(done, a) && Ready(done, b) &&
                    c_.feasible[legs_.legs[a].task][legs_.legs[b].task];
        } else if (a < 0 || b < 0) {
          allowed = Ready(done, a < 0 ? b : a);
        } else {
          const bool both_ready = Ready(done, a) && Ready(done, b);
          const bool b_after_a = Ready(done, a) && ReadyAfter(done, a, b);
          const bool a_after_b = Ready(done, b) && ReadyAfter(done, b, a);
          allowed =
              (both_ready || b_after_a || a_after_b) && c_.feasible[legs_.legs[a].task][legs_.legs[b].task];
        }
        if (!allowed) continue;
        Round round;
        round.leg_on_arm[0] = a;
        round.leg_on_arm[1] = b;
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
        const int l = round.leg_on_arm[k];
        if (l < 0) continue;
        const Leg& leg = legs_.legs[l];
        added += (ee[k] - leg.pick).norm() + (leg.pick - leg.place).norm();
        next[k] = leg.place;
      }
      Enumerate(done | round.mask, next, rounds_left - 1, cost + added);
    }
  }

  const Case& c_;
  Legs legs_;
  int n_;
  int arms_ = 2;
  double best_ = 0.0;
};

// ---- Independent validation of a returned schedule. ----
void ExpectValid(const Case& c, const Schedule& schedule, bool allow_pipelining,
                 bool allow_precedence_violation) {
  const Legs legs = MakeLegs(c);
  const int n = static_cast<int>(legs.legs.size());
  uint32_t done = 0;
  std::vector<Eigen::Vector3d> ee;
  for (const SchedulingArm& arm : c.problem.arms) ee.push_back(arm.end_effector_position_m);
  double total = 0.0;
  for (const ScheduledRound& round : schedule.rounds) {
    ASSERT_GE(round.actions.size(), 1u);
    ASSERT_LE(round.actions.size(), c.problem.arms.size());
    std::set<int> arms_used;
    uint32_t added = 0;
    int leg_on_arm[2] = {-1, -1};
    std::map<std::string, int> leg_of_subtask;
    for (const ScheduledAction& action : round.actions) {
      ASSERT_GE(action.arm_index, 0);
      ASSERT_LT(action.arm_index, static_cast<int>(c.problem.arms.size()));
      EXPECT_EQ(action.arm, c.problem.arms[action.arm_index].name);
      EXPECT_TRUE(arms_used.insert(action.arm_index).second) << "two actions on one arm";
      const int t = IndexOf(action.subtask_id);
      EXPECT_EQ(action.subtask_index, t);
      ASSERT_GE(legs.first[t], 0) << action.subtask_id << " is done";
      const bool relay_task = c.relay_giver[t] >= 0;
      EXPECT_EQ(action.leg == ActionLeg::kWhole, !relay_task) << action.subtask_id;
      const int l = action.leg == ActionLeg::kFromRelay ? legs.last[t] : legs.first[t];
      EXPECT_EQ(action.relay(), legs.legs[l].relay);
      EXPECT_FALSE(done & (1u << l)) << action.subtask_id << " scheduled twice";
      EXPECT_FALSE(added & (1u << l)) << action.subtask_id << " twice in a round";
      EXPECT_TRUE(LegOnArm(c, legs.legs[l], action.arm_index)) << "unreachable " << action.subtask_id;
      added |= 1u << l;
      leg_on_arm[action.arm_index] = l;
      leg_of_subtask[action.subtask_id] = l;
      const Leg& leg = legs.legs[l];
      const double cost = (ee[action.arm_index] - leg.pick).norm() + (leg.pick - leg.place).norm();
      EXPECT_NEAR(action.cost_m, cost, 1e-9);
      total += cost;
    }
    for (const ScheduledAction& action : round.actions) {
      const int l = action.leg == ActionLeg::kFromRelay ? legs.last[IndexOf(action.subtask_id)]
                                                        : legs.first[IndexOf(action.subtask_id)];
      const Leg& leg = legs.legs[l];
      // Physics, in every mode: the final leg only after its relay leg has run in an earlier round.
      if (leg.hard_predecessor >= 0) {
        EXPECT_TRUE(done & (1u << leg.hard_predecessor))
            << action.subtask_id << " final leg before its relay";
      }
      bool ready = true;
      for (int p : leg.predecessors) ready = ready && (done & (1u << p));
      if (action.place_after_subtask_id.empty()) {
        if (!allow_precedence_violation) {
          EXPECT_TRUE(ready) << action.subtask_id << " not ready";
        }
        EXPECT_EQ(action.violates_precedence, !ready);
      } else {
        ASSERT_TRUE(allow_pipelining) << "pipelined round in a mode that must not pipeline";
        ASSERT_EQ(leg_of_subtask.count(action.place_after_subtask_id), 1u)
            << "place_after names a subtask outside the round";
        const int first = leg_of_subtask.at(action.place_after_subtask_id);
        EXPECT_NE(leg.hard_predecessor, first) << "final leg pipelined with its relay leg";
        bool depends = false;
        for (int p : leg.predecessors) {
          if (p == first) {
            depends = true;
          } else {
            EXPECT_TRUE(done & (1u << p)) << action.subtask_id << " has another undone predecessor";
          }
        }
        EXPECT_TRUE(depends);
        for (int p : legs.legs[first].predecessors) EXPECT_TRUE(done & (1u << p));
      }
    }
    if (round.actions.size() == 2) {
      EXPECT_TRUE(c.feasible[legs.legs[leg_on_arm[0]].task][legs.legs[leg_on_arm[1]].task])
          << "infeasible pair";
    }
    for (const ScheduledAction& action : round.actions) {
      const Leg& leg = legs.legs[leg_on_arm[action.arm_index]];
      if (leg.partner < 0) continue;
      EXPECT_EQ(round.actions.size(), 2u) << action.subtask_id << " without its simultaneity partner";
      EXPECT_EQ(leg_on_arm[1 - action.arm_index], leg.partner)
          << action.subtask_id << " beside a non-partner";
      EXPECT_TRUE(action.place_after_subtask_id.empty()) << action.subtask_id << " pipelined";
      EXPECT_TRUE(round.simultaneous());
    }
    for (const ScheduledAction& action : round.actions) {
      ee[action.arm_index] = legs.legs[leg_on_arm[action.arm_index]].place;
    }
    done |= added;
  }
  EXPECT_EQ(done, (1u << n) - 1) << "not every action scheduled";
  EXPECT_NEAR(schedule.total_cost_m, total, 1e-9);
}

constexpr int kCases = 400;

TEST(SchedulerBruteForceTest, OptimalReachesTheTrueMinimumRoundsThenCost) {
  int proven = 0;
  int pipelined_cases = 0;
  int refused_cases = 0;
  int saved_rounds_over_greedy = 0;
  int relay_cases = 0;
  for (uint32_t seed = 1; seed <= kCases; ++seed) {
    Case c = MakeCase(seed);
    int calls = 0;
    InstallOracle(&c, &calls);
    SCOPED_TRACE(c.name);
    SchedulerOptions options;
    options.mode = AllocationMode::kOptimal;
    options.max_cost_search_expansions = 10'000'000;
    options.prefer_pair_first = false;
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
    relay_cases += std::any_of(c.relay_giver.begin(), c.relay_giver.end(), [](int g) { return g >= 0; });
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
  EXPECT_GT(relay_cases, kCases / 5);
  std::printf(
      "pipelined cases %d, cases with infeasible pairs %d, rounds saved over paper_greedy %d, relay cases "
      "%d\n",
      pipelined_cases, refused_cases, saved_rounds_over_greedy, relay_cases);
}

TEST(SchedulerBruteForceTest, PreferPairFirstStartsWithAPairWheneverAMinimumScheduleDoes) {
  int pair_first_cases = 0;
  for (uint32_t seed = 1; seed <= kCases; ++seed) {
    Case c = MakeCase(seed);
    int calls = 0;
    InstallOracle(&c, &calls);
    SCOPED_TRACE(c.name);
    SchedulerOptions options;
    options.mode = AllocationMode::kOptimal;
    options.max_cost_search_expansions = 10'000'000;
    ASSERT_TRUE(options.prefer_pair_first);  // The default.
    absl::StatusOr<Schedule> schedule = PlanSchedule(c.problem, options);
    ASSERT_TRUE(schedule.ok()) << schedule.status();
    ExpectValid(c, *schedule, true, false);
    BruteForce brute_force(c);
    const int min_rounds = brute_force.MinRounds();
    EXPECT_EQ(static_cast<int>(schedule->rounds.size()), min_rounds);
    const bool pair_first = brute_force.PairFirstIsOptimal();
    EXPECT_EQ(schedule->rounds.front().actions.size() == 2, pair_first);
    pair_first_cases += pair_first ? 1 : 0;
    // Never cheaper than the unrestricted minimum.
    EXPECT_GE(schedule->total_cost_m, brute_force.MinCost(min_rounds) - 1e-9);
  }
  EXPECT_GT(pair_first_cases, kCases / 2);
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
    const int remaining = static_cast<int>(MakeLegs(c).legs.size());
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
    for (const ScheduledAction& action : round->actions) {
      EXPECT_NE(action.leg, ActionLeg::kFromRelay) << "a final leg in the first round";
      if (!action.relay()) {
        c.problem.done.push_back(action.subtask_id);
        continue;
      }
      // The object now rests at the relay point: re-grounded, an ordinary task of the other arm.
      const int t = IndexOf(action.subtask_id);
      SchedulingTask& task = c.problem.tasks[t];
      task.pick_position_m =
          task.relay_position_m.value_or(0.5 * (task.pick_position_m + task.place_position_m));
      task.reachable_by_arm = {c.relay_giver[t] == 1, c.relay_giver[t] == 0};
      task.pick_reachable_by_arm.clear();
      task.place_reachable_by_arm.clear();
      c.relay_giver[t] = -1;
    }
    EXPECT_EQ(BruteForce(c).MinRounds(), before - 1);
  }
}

constexpr int kGroupCases = 300;

TEST(SchedulerBruteForceTest, WithSimultaneityGroupsEveryModeMatchesTheExhaustiveSearch) {
  int grouped_cases = 0;
  int unschedulable_cases = 0;
  int group_rounds = 0;
  for (uint32_t seed = 1; seed <= kGroupCases; ++seed) {
    Case c = MakeGroupCase(seed);
    int calls = 0;
    InstallOracle(&c, &calls);
    SCOPED_TRACE(c.name);
    const bool has_groups = std::any_of(c.partner.begin(), c.partner.end(), [](int p) { return p >= 0; });
    grouped_cases += has_groups;
    BruteForce brute_force(c);
    const int min_rounds = brute_force.MinRounds();
    SchedulerOptions optimal;
    optimal.mode = AllocationMode::kOptimal;
    optimal.max_cost_search_expansions = 10'000'000;
    optimal.prefer_pair_first = false;
    absl::StatusOr<Schedule> schedule = PlanSchedule(c.problem, optimal);
    std::vector<SchedulerOptions> greedy_modes(4);
    greedy_modes[0].mode = AllocationMode::kPaperGreedy;
    greedy_modes[1].mode = AllocationMode::kFixed;
    greedy_modes[2].mode = AllocationMode::kFixed;
    greedy_modes[2].fixed_rule = FixedRule::kByIndexParity;
    greedy_modes[3].mode = AllocationMode::kNoPrecedence;
    if (min_rounds < 0) {
      // Some group is infeasible both ways round: no schedule, and every mode says so instead of splitting.
      ++unschedulable_cases;
      EXPECT_EQ(schedule.status().code(), absl::StatusCode::kFailedPrecondition) << schedule.status();
      for (const SchedulerOptions& options : greedy_modes) {
        EXPECT_EQ(PlanSchedule(c.problem, options).status().code(), absl::StatusCode::kFailedPrecondition)
            << AllocationModeName(options.mode);
      }
      continue;
    }
    ASSERT_TRUE(schedule.ok()) << schedule.status();
    ExpectValid(c, *schedule, /*allow_pipelining=*/true, /*allow_precedence_violation=*/false);
    EXPECT_EQ(static_cast<int>(schedule->rounds.size()), min_rounds);
    EXPECT_TRUE(schedule->cost_optimal);
    EXPECT_NEAR(schedule->total_cost_m, brute_force.MinCost(min_rounds), 1e-9);
    EXPECT_LE(schedule->lower_bound.with_pipelining(), min_rounds);
    group_rounds += static_cast<int>(std::count_if(schedule->rounds.begin(), schedule->rounds.end(),
                                                   [](const ScheduledRound& r) { return r.simultaneous(); }));
    optimal.prefer_pair_first = true;
    absl::StatusOr<Schedule> pair_first = PlanSchedule(c.problem, optimal);
    ASSERT_TRUE(pair_first.ok()) << pair_first.status();
    ExpectValid(c, *pair_first, true, false);
    EXPECT_EQ(static_cast<int>(pair_first->rounds.size()), min_rounds);
    EXPECT_EQ(pair_first->rounds.front().actions.size() == 2, brute_force.PairFirstIsOptimal());
    for (const SchedulerOptions& options : greedy_modes) {
      SCOPED_TRACE(AllocationModeName(options.mode));
      absl::StatusOr<Schedule> greedy = PlanSchedule(c.problem, options);
      ASSERT_TRUE(greedy.ok()) << greedy.status();
      const bool no_precedence = options.mode == AllocationMode::kNoPrecedence;
      ExpectValid(c, *greedy, /*allow_pipelining=*/false, /*allow_precedence_violation=*/no_precedence);
      if (!no_precedence) {
        EXPECT_GE(static_cast<int>(greedy->rounds.size()), min_rounds);
        EXPECT_GE(static_cast<int>(greedy->rounds.size()), greedy->lower_bound.no_pipelining());
      }
    }
    SchedulerOptions sequential;
    sequential.mode = AllocationMode::kSequential;
    absl::StatusOr<Schedule> one_at_a_time = PlanSchedule(c.problem, sequential);
    bool group_left = false;
    for (int t = 0; t < static_cast<int>(c.partner.size()); ++t) {
      group_left =
          group_left || (c.partner[t] >= 0 && std::find(c.problem.done.begin(), c.problem.done.end(),
                                                        c.problem.tasks[t].id) == c.problem.done.end());
    }
    EXPECT_EQ(one_at_a_time.status().code(),
              group_left ? absl::StatusCode::kFailedPrecondition : absl::StatusCode::kOk);
  }
  EXPECT_GT(grouped_cases, kGroupCases / 3);
  EXPECT_GT(unschedulable_cases, 0);
  EXPECT_GT(group_rounds, kGroupCases / 2);
  std::printf("cases with groups %d, unschedulable %d, group rounds %d\n", grouped_cases, unschedulable_cases,
              group_rounds);
}

}  // namespace
}  // namespace exs2d::coordinator
