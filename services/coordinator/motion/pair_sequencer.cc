#include "services/coordinator/motion/pair_sequencer.h"

#include <algorithm>
#include <array>
#include <tuple>
#include <utility>

#include "absl/strings/str_cat.h"
#include "services/coordinator/motion/motion_failure.h"
#include "services/coordinator/motion/path_validation.h"

namespace exs2d::coordinator {
namespace {

std::string Key(const std::string& a, const std::string& arm_a, const std::string& b,
                const std::string& arm_b) {
  return absl::StrCat(a, "@", arm_a, "+", b, "@", arm_b);
}

int ArmIndex(const cell::CellModel& cell, const std::string& name) {
  for (size_t k = 0; k < cell.arms().size(); ++k) {
    if (cell.arms()[k].name == name) return static_cast<int>(k);
  }
  return -1;
}

// Fills failure->arm and ->against from a colliding body pair of the two arms' pre-check (both acting): the
// arm whose body is involved (the first one's when both are arms'), against the other body.
void SetContact(const cell::CellModel& cell,
                const std::optional<std::pair<std::string, std::string>>& contact,
                GroupMotionFailure* failure) {
  if (!contact.has_value()) return;
  std::vector<std::string> arm_names;
  for (const cell::CellArm& arm : cell.arms()) arm_names.push_back(arm.name);
  const MotionFailure typed = FailureFromContact(contact->first, contact->second, arm_names,
                                                 {arm_names.begin(), arm_names.end()}, {});
  failure->arm = typed.arm;
  failure->against = typed.obstacle;
}

}  // namespace

absl::StatusOr<std::unique_ptr<PairSequencer>> PairSequencer::Create(
    const cell::CellModel& cell, const ReachTable& reach, std::vector<Eigen::VectorXd> park,
    double stagger_distance_m, std::map<std::string, std::string> group_of,
    std::set<std::string> look_ahead_only) {
  std::unique_ptr<PairSequencer> sequencer(new PairSequencer(cell, reach));
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker =
      cell.MakeCollisionChecker({}, {}, cell.WithSafetyEnvelope());
  if (!checker.ok()) return checker.status();
  sequencer->checker_ = *std::move(checker);
  sequencer->park_ = std::move(park);
  sequencer->stagger_distance_m_ = stagger_distance_m;
  sequencer->group_of_ = std::move(group_of);
  sequencer->look_ahead_only_ = std::move(look_ahead_only);
  return sequencer;
}

bool PairSequencer::SameGroup(const std::string& a, const std::string& b) const {
  auto it_a = group_of_.find(a);
  auto it_b = group_of_.find(b);
  return it_a != group_of_.end() && it_b != group_of_.end() && it_a->second == it_b->second;
}

Eigen::VectorXd PairSequencer::With(const Side& a, const Eigen::VectorXd& q_a, const Side& b,
                                    const Eigen::VectorXd& q_b) const {
  Eigen::VectorXd q = reach_.start();
  q.segment(reach_.offsets()[a.arm], cell_.arms()[a.arm].robot->dof()) = q_a;
  q.segment(reach_.offsets()[b.arm], cell_.arms()[b.arm].robot->dof()) = q_b;
  return q;
}

bool PairSequencer::Clear(const Side& a, const Eigen::VectorXd& q_a, const Side& b,
                          const Eigen::VectorXd& q_b) const {
  return checker_->IsCollisionFree(With(a, q_a, b, q_b).data());
}

bool PairSequencer::Feasible(const PairAssignment& pair) {
  // A group is only ever refused for its own reasons (force_single is about falling back to one arm).
  const bool group_pair = SameGroup(pair.first.subtask_id, pair.second.subtask_id);
  if (force_single_ && !group_pair) return false;
  const std::map<std::string, const PickPlaceAction*>& actions = reach_.actions();
  const bool both_grounded = actions.count(pair.first.subtask_id) > 0 &&
                             actions.count(pair.second.subtask_id) > 0 &&
                             look_ahead_only_.count(pair.first.subtask_id) == 0 &&
                             look_ahead_only_.count(pair.second.subtask_id) == 0;
  // A group without both actions is not ready (ready subtasks all have one): look-ahead only, and a group
  // is always possible there.
  if (!both_grounded) return group_pair;
  // A final leg only ever appears in look-ahead rounds (its pick is grounded after the relay leg ran).
  if (pair.first.leg == ActionLeg::kFromRelay || pair.second.leg == ActionLeg::kFromRelay) return true;
  if (rejected_.count(Key(pair.first.subtask_id, pair.first.arm, pair.second.subtask_id, pair.second.arm)) >
      0) {
    return false;
  }
  const int arm_first = ArmIndex(cell_, pair.first.arm);
  const int arm_second = ArmIndex(cell_, pair.second.arm);
  const Side first{arm_first, &reach_.ForLeg(pair.first, arm_first), &pair.first.subtask_id};
  const Side second{arm_second, &reach_.ForLeg(pair.second, arm_second), &pair.second.subtask_id};
  if (group_pair) return GroupFeasible(pair, first, second);
  const ArmKinematics& k_first = *first.kinematics;
  const ArmKinematics& k_second = *second.kinematics;
  const bool picks_together = Clear(first, k_first.q_prepick, second, k_second.q_prepick) &&
                              Clear(first, k_first.pick_descent.back(), second, k_second.pick_descent.back());
  const bool close =
      (reach_.PlaceOf(pair.first) - reach_.PlaceOf(pair.second)).head<2>().norm() < stagger_distance_m_;
  std::optional<PairSequence> order = Order(first, second, picks_together, close, pair.pipelined);
  if (!order.has_value() && !pair.pipelined) order = Order(second, first, picks_together, close, false);
  if (!order.has_value()) return false;
  sequence_of_[Key(pair.first.subtask_id, pair.first.arm, pair.second.subtask_id, pair.second.arm)] = *order;
  return true;
}

void PairSequencer::RecordGroupFailure(GroupMotionFailure failure, bool from_motion) {
  static constexpr std::array<const char*, 10> kPhaseOrder = {
      "allocation",       "hover",   "descend", "grasp", "lift", "transport",
      "descend_to_place", "release", "retreat", "park"};
  const auto phase = std::find(kPhaseOrder.begin(), kPhaseOrder.end(), failure.phase);
  const int rank = (from_motion ? static_cast<int>(kPhaseOrder.size()) : 0) +
                   (phase == kPhaseOrder.end() ? 0 : static_cast<int>(phase - kPhaseOrder.begin()));
  if (group_failure_.has_value() && rank <= group_failure_rank_) return;
  group_failure_ = std::move(failure);
  group_failure_rank_ = rank;
}

bool PairSequencer::GroupFeasible(const PairAssignment& pair, const Side& first, const Side& second) {
  // Both arms run every phase together: their configurations at each phase boundary must be clear of each
  // other (the motion planner then checks the whole pair densely). No staggering, no waiting.
  const ArmKinematics& a = *first.kinematics;
  const ArmKinematics& b = *second.kinematics;
  const std::vector<std::tuple<const char*, const Eigen::VectorXd*, const Eigen::VectorXd*>> phases = {
      {"hover", &a.q_prepick, &b.q_prepick},
      {"grasp", &a.pick_descent.back(), &b.pick_descent.back()},
      {"transport", &a.q_preplace, &b.q_preplace},
      {"release", &a.place_descent.back(), &b.place_descent.back()}};
  for (const auto& [phase, q_first, q_second] : phases) {
    const Eigen::VectorXd q = With(first, *q_first, second, *q_second);
    if (checker_->IsCollisionFree(q.data())) continue;
    GroupMotionFailure failure;
    failure.group = group_of_.at(pair.first.subtask_id);
    const bool first_on_arm0 = first.arm < second.arm;
    const PairAssignment::Action& on0 = first_on_arm0 ? pair.first : pair.second;
    const PairAssignment::Action& on1 = first_on_arm0 ? pair.second : pair.first;
    failure.assignment = {absl::StrCat(on0.subtask_id, "@", on0.arm),
                          absl::StrCat(on1.subtask_id, "@", on1.arm)};
    failure.phase = phase;
    SetContact(cell_, FirstContactPair(*checker_, q, q, 1.0), &failure);
    failure.detail =
        "the two arms collide at the configurations they hold together in this phase (kinematic pre-check)";
    RecordGroupFailure(failure, false);
    return false;
  }
  sequence_of_[Key(pair.first.subtask_id, pair.first.arm, pair.second.subtask_id, pair.second.arm)] =
      PairSequence{};
  return true;
}

// `lead` places first (a pipelined pair's predecessor, or the first of a staggered pair; either one when the
// places run together). Checks, on the arm-arm model, the configurations the two arms hold at the same time
// in that order of events.
std::optional<PairSequence> PairSequencer::Order(const Side& lead, const Side& follow, bool picks_together,
                                                 bool close, bool pipelined) const {
  const ArmKinematics& l = *lead.kinematics;
  const ArmKinematics& f = *follow.kinematics;
  const Eigen::VectorXd& lead_park = park_[lead.arm];
  const Eigen::VectorXd& follow_park = park_[follow.arm];
  auto clear = [&](const Eigen::VectorXd& q_lead, const Eigen::VectorXd& q_follow) {
    return Clear(lead, q_lead, follow, q_follow);
  };
  PairSequence order;
  if (!picks_together) {
    // Picks one after the other: the follower parked while the leader picks, then the follower picks while
    // the leader holds its object at its place hover.
    if (!clear(l.q_prepick, follow_park) || !clear(l.pick_descent.back(), follow_park) ||
        !clear(l.q_preplace, f.q_prepick) || !clear(l.q_preplace, f.pick_descent.back())) {
      return std::nullopt;
    }
    order.picks_second = *follow.subtask_id;
  }
  if (!pipelined && !close && clear(l.q_preplace, f.q_preplace) &&
      clear(l.place_descent.back(), f.place_descent.back())) {
    return order;  // Places together.
  }
  // The follower's place waits for the leader's release (pipelined: the leader then retreats to its park
  // while the follower moves to its place; staggered: the leader parks first).
  if (!clear(lead_park, f.q_preplace) || !clear(lead_park, f.place_descent.back())) return std::nullopt;
  // Where the follower holds its object while the leader places: its pick hover, else its park.
  auto clear_of_place = [&](const Eigen::VectorXd& q_wait) {
    return clear(l.q_preplace, q_wait) && clear(l.place_descent.back(), q_wait);
  };
  if (clear_of_place(f.q_prepick)) {
    order.waits_at_park = false;
  } else if (clear_of_place(follow_park)) {
    order.waits_at_park = true;
  } else {
    return std::nullopt;
  }
  order.waiting = *follow.subtask_id;
  return order;
}

void PairSequencer::Sequence(ScheduledRound* round) const {
  if (round->actions.size() != 2) return;
  const ScheduledAction& a = round->actions[0];
  const ScheduledAction& b = round->actions[1];
  auto it = sequence_of_.find(Key(a.subtask_id, a.arm, b.subtask_id, b.arm));
  if (it == sequence_of_.end()) it = sequence_of_.find(Key(b.subtask_id, b.arm, a.subtask_id, a.arm));
  if (it == sequence_of_.end()) return;
  for (ScheduledAction& action : round->actions) {
    const bool waits = action.subtask_id == it->second.waiting;
    action.staggered = waits && action.place_after_subtask_id.empty();
    action.waits_at_park = waits && it->second.waits_at_park;
    action.picks_second = action.subtask_id == it->second.picks_second;
  }
}

void PairSequencer::Reject(const ScheduledAction& a, const ScheduledAction& b) {
  rejected_.insert(Key(a.subtask_id, a.arm, b.subtask_id, b.arm));
  rejected_.insert(Key(b.subtask_id, b.arm, a.subtask_id, a.arm));
}

}  // namespace exs2d::coordinator
