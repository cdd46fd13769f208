// Plain C++ inputs and outputs of P-DCoord's round scheduler (docs/architecture.md §1 step 3, §6). No
// protobuf types: the coordinator's gRPC adapter converts at its edge.
//
// Frame and units: every position is in the world (cell) frame of docs/architecture.md §4, meters. Costs are
// meters (the paper's heuristic is a sum of Euclidean distances).
//
// Vocabulary:
//   * a *round* (the paper's "step") holds at most one pick-and-place per arm;
//   * a *pipelined pair* is a round {i on arm A, j on arm B} where j is not ready yet but its only undone
//     predecessor is i: arm B picks while arm A places, and arm B's place starts only after A's place has
//     finished and A has cleared (recorded as ScheduledAction::place_after_subtask_id = id of i). The motion
//     planner enforces it by waiting in time;
//   * a *relay task* is a subtask that no single arm can do end to end, but whose pick one arm A reaches and
//     whose place the other arm B reaches: it takes two actions, the *relay leg* on A (pick → relay point in
//     the band both arms reach) and the *final leg* on B (relay point → place). The relay leg is a hard
//     predecessor of the final leg: never in the same round, never pipelined (B's pick is A's place);
//   * a *simultaneity group* is a pair of subtasks that must start in the same round, one per arm (both arms
//     at once: two corners of a cloth folded together). Such a round holds the group and nothing else; it is
//     never pipelined, staggered or split into single actions, and a member is never relayed. Both members
//     are ready only together (each waits for the other's predecessors too). A group needs two arms: with
//     one arm, or in kSequential, scheduling is FAILED_PRECONDITION "needs two arms".
#ifndef EXS2D_SERVICES_COORDINATOR_SCHEDULING_SCHEDULE_H_
#define EXS2D_SERVICES_COORDINATOR_SCHEDULING_SCHEDULE_H_

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d::coordinator {

enum class AllocationMode {
  // The published P-DCoord heuristic: over the ready set L = {i : Pre(i) ⊆ done}, rank every (task on arm 0,
  // task on arm 1) pair by the summed cost ||e_k − T_pick_i|| + ||T_pick_i − T_place_i||, take the cheapest
  // feasible pair, else the cheapest single action. No pipelining.
  kPaperGreedy = 0,
  // Exact minimum number of rounds for the remaining DAG (reachability, pair feasibility and pipelining
  // included), then minimum total cost among those schedules (exact within a search budget; see
  // Schedule::cost_optimal). At most kMaxOptimalTasks remaining subtasks.
  kOptimal,
  // Ablation: every subtask has a fixed arm (FixedRule); each round pairs the arms' cheapest ready tasks.
  kFixed,
  // Ablation "w/o precedence": the paper's greedy with Pre ignored, i.e. every remaining subtask counts as
  // ready, so a round may hold a subtask together with (or before) one of its predecessors. The plan is what
  // the un-ordered system would attempt; actions that break precedence are flagged violates_precedence and
  // would fail (or need a retry) in execution.
  kNoPrecedence,
  // Single-arm baseline: one action per round, the cheapest (task, arm) over the ready set. A remaining
  // simultaneity group is FAILED_PRECONDITION ("needs two arms").
  kSequential,
};

// Wire names: "paper_greedy", "optimal", "fixed", "no_precedence", "sequential".
absl::string_view AllocationModeName(AllocationMode mode);
// INVALID_ARGUMENT naming the unknown mode.
absl::StatusOr<AllocationMode> ParseAllocationMode(absl::string_view name);

// How kFixed assigns arms. If the chosen arm cannot reach the subtask, the other arm takes it (the ablation
// fixes allocation, it does not make a reachable task impossible). Simultaneity group members are not fixed:
// the group takes both arms, either way round as reach and pair feasibility allow.
enum class FixedRule {
  kBySide = 0,     // The arm whose base is nearest (in xy) to the pick position: "left half to the left arm".
  kByIndexParity,  // Subtask at even index in SchedulingProblem::tasks → arm 0, odd → arm 1.
};

struct SchedulingTask {
  std::string id;
  std::vector<std::string> predecessors;  // Ids of subtasks that must be done first (Pre(i)).
  Eigen::Vector3d pick_position_m = Eigen::Vector3d::Zero();   // T_pick, world frame.
  Eigen::Vector3d place_position_m = Eigen::Vector3d::Zero();  // T_place, world frame.
  // One entry per SchedulingProblem::arms, same order: the arm can do the whole pick-and-place.
  std::vector<bool> reachable_by_arm;
  // Per endpoint, only read when no arm reaches the task end to end: empty, or one entry per arm. Arm A
  // reaching the pick and another arm B reaching the place make it a relay task (two actions, see above).
  std::vector<bool> pick_reachable_by_arm;
  std::vector<bool> place_reachable_by_arm;
  // Relay tasks: the relay point (tool tip at the relay release), for the costs of both legs; unset: the
  // midpoint of pick and place.
  std::optional<Eigen::Vector3d> relay_position_m;
  // Non-empty: the simultaneity group (exactly two members, see above; domain::ValidateSubtaskDag's rules).
  std::string simultaneity_group;
};

struct SchedulingArm {
  std::string name;                                                   // "left", "right".
  Eigen::Vector3d end_effector_position_m = Eigen::Vector3d::Zero();  // e_k now.
  Eigen::Vector3d base_position_m = Eigen::Vector3d::Zero();          // Only FixedRule::kBySide reads it.
};

// Which part of its subtask an action does.
enum class ActionLeg {
  kWhole = 0,  // The whole pick-and-place.
  kToRelay,    // Relay leg: pick → relay point; the subtask stays pending (re-grounded, then finished).
  kFromRelay,  // Final leg of a relay task: relay point → place. Only in look-ahead rounds of a schedule
               // (it needs the relay leg executed and the subtask re-grounded first).
};

// What the feasibility callback is asked about: two actions in one round on different arms.
struct PairAssignment {
  struct Action {
    std::string subtask_id;
    std::string arm;
    ActionLeg leg = ActionLeg::kWhole;
  };
  // When pipelined, `first` is the predecessor and `second`'s place waits for first's place + clearance.
  // Otherwise first is on arm 0 and second on arm 1 (SchedulingProblem::arms order).
  Action first;
  Action second;
  bool pipelined = false;
};

// Must behave as a pure function of the assignment during one scheduling call (the scheduler caches the
// answer per assignment and may ask in any order). It is called from the calling thread only. Single actions
// are never asked about: reachability covers them.
using PairFeasibility = std::function<bool(const PairAssignment&)>;

struct SchedulingProblem {
  std::vector<SchedulingTask> tasks;  // The whole DAG, done subtasks included.
  std::vector<std::string> done;      // Ids of subtasks already done.
  std::vector<SchedulingArm> arms;    // One or two arms (one when the other is faulted, docs/architecture.md §7).
  PairFeasibility pair_feasible;      // Empty: every pair of reachable actions is feasible.
};

// Remaining actions (a relay task counts two), any mode.
inline constexpr int kMaxSchedulingTasks = 64;
// Remaining actions, kOptimal (memo over 2^N done-sets).
inline constexpr int kMaxOptimalTasks = 20;

struct SchedulerOptions {
  AllocationMode mode = AllocationMode::kOptimal;
  FixedRule fixed_rule = FixedRule::kBySide;
  // kOptimal only: node expansions allowed for the minimum-cost phase (the minimum-rounds phase is always
  // exact). When exhausted, the best schedule found so far is returned with cost_optimal = false.
  int64_t max_cost_search_expansions = 1500;
  // kOptimal only: when some minimum-round schedule starts with two actions, only those are considered (then
  // minimum cost among them). The closed loop executes only the first round and re-plans: a single action
  // first, with the pair deferred to a later round, leaves an arm idle now for no gain in rounds (e.g. three
  // independent subtasks: {pair, single} and {single, pair} both take two rounds). false: minimum cost
  // among all minimum-round schedules.
  bool prefer_pair_first = true;
};

struct ScheduledAction {
  std::string subtask_id;
  int subtask_index = -1;  // Index into SchedulingProblem::tasks.
  std::string arm;
  int arm_index = -1;   // Index into SchedulingProblem::arms.
  double cost_m = 0.0;  // ||e_k − T_pick|| + ||T_pick − T_place|| with e_k at the start of the round.
  // Non-empty for the second action of a pipelined pair: this arm's place starts only after that subtask's
  // place has finished and its arm has cleared.
  std::string place_after_subtask_id;
  // kNoPrecedence only: some predecessor was not done before this round.
  bool violates_precedence = false;
  ActionLeg leg = ActionLeg::kWhole;
  // Set by the round planner, never by the scheduler: an independent pair whose places are too close for
  // simultaneous motion; this arm's place waits for the other arm's release and ascent (as a pipelined
  // second does) although the subtasks do not depend on each other.
  bool staggered = false;
  // Set by the round planner, never by the scheduler, on a waiting action (pipelined second or staggered):
  // while the other arm places, this arm holds its object at its park configuration instead of its pick
  // hover, which would be in the other arm's way (the next block of a stack picked beside the stack).
  bool waits_at_park = false;
  // Set by the round planner, never by the scheduler: the two picks collide (objects side by side), so this
  // arm stays parked while the other picks, and picks while the other holds its object at its place hover.
  bool picks_second = false;
  // The subtask's simultaneity group (empty: none). The round then holds exactly the group's two members.
  std::string simultaneity_group;

  bool relay() const { return leg == ActionLeg::kToRelay; }
};

struct ScheduledRound {
  std::vector<ScheduledAction> actions;  // At most one per arm, in arm order.
  bool pipelined() const;
  // The round holds a simultaneity group (both of its actions are the group's members).
  bool simultaneous() const;
};

// Lower bounds on the number of rounds for the remaining actions (N of them, A arms), docs/architecture.md
// §6. Everything is counted in actions, so a relay task counts as its two legs (a chain of two, the edge not
// pipelinable): the bounds stay true bounds of the rounds the relay tasks physically need. A simultaneity
// group counts as two actions in one round: ancestors and paths are taken over the DAG with each group
// contracted to one node (a member's ancestors include its partner's; a group counts once on a path), and a
// member is never pipelined.
struct RoundsLowerBound {
  int count = 0;  // ceil(N / A).
  // max over v of ceil(|anc(v)| / A) + longest path from v (in subtasks, v included): the ancestors must be
  // done before v starts and every subtask on the path needs its own later round.
  int precedence_no_pipelining = 0;
  // Same argument when a round may hold a pipelined pair: v's round can also hold one ancestor (v second) or
  // v's successor (v first), so for each v the minimum over those cases of
  //   1 + ceil((|anc| − 1) / 2) + ceil((L − 1) / 2)    (v paired with its last ancestor, |anc| >= 1)
  //   1 + ceil(|anc| / 2) + ceil((L − 2) / 2)          (v paired with its successor, L >= 2)
  //   1 + ceil(|anc| / 2) + ceil((L − 1) / 2)          (otherwise).
  // A chain of N is N rounds without pipelining but ceil(N/2) with it.
  int precedence_pipelined = 0;
  // max over arms of the actions only that arm can do (each needs a round of its own arm); both legs of a
  // relay task count (the relay leg on the arm that reaches the pick, the final leg on the other).
  int reachability = 0;

  // The bound for a scheduler that never pipelines (paper_greedy, fixed, sequential with A = 1 ...).
  int no_pipelining() const;
  // The bound for kOptimal, which pipelines: it reaches it whenever pair feasibility does not forbid it.
  int with_pipelining() const;
};

struct Schedule {
  AllocationMode mode = AllocationMode::kOptimal;
  std::vector<ScheduledRound> rounds;
  double total_cost_m = 0.0;  // The paper's Cost: sum of ScheduledAction::cost_m, EE moved to each place.
  RoundsLowerBound lower_bound;
  // Kahn levels L_1..L_K of the remaining subtasks (ids), for reporting the paper's level view.
  std::vector<std::vector<std::string>> levels;
  bool rounds_optimal = false;  // kOptimal: always true (proven minimum).
  bool cost_optimal = false;    // kOptimal: minimum cost among minimum-round schedules was proven.
  int pair_feasibility_calls = 0;
  int64_t search_expansions = 0;  // kOptimal: nodes expanded by both phases.
};

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_SCHEDULING_SCHEDULE_H_
