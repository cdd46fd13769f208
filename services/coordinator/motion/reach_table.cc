#include "services/coordinator/motion/reach_table.h"

#include <utility>

#include "absl/strings/str_cat.h"

namespace exs2d::coordinator {

ReachTable::ReachTable(const cell::CellModel& cell, const RoundPlannerOptions& options)
    : cell_(cell), options_(options) {}

absl::StatusOr<std::unique_ptr<ReachTable>> ReachTable::Create(
    const cell::CellModel& cell, const RoundPlannerOptions& options, std::vector<Eigen::VectorXd> park,
    Eigen::VectorXd start, std::vector<int> offsets, std::vector<int> available_arms,
    std::vector<robot::BoxObstacle> scene_boxes, std::map<std::string, const PickPlaceAction*> actions) {
  std::unique_ptr<ReachTable> table(new ReachTable(cell, options));
  table->park_ = std::move(park);
  table->start_ = std::move(start);
  table->offsets_ = std::move(offsets);
  table->available_arms_ = std::move(available_arms);
  table->scene_boxes_ = std::move(scene_boxes);
  table->actions_ = std::move(actions);
  absl::StatusOr<IkAcceptor> acceptor = IkAcceptor::Create(cell);
  if (!acceptor.ok()) return acceptor.status();
  table->acceptor_ = std::make_unique<IkAcceptor>(*std::move(acceptor));
  table->pick_acceptors_ = std::make_unique<PickAcceptors>(cell, table->scene_boxes_, *table->acceptor_);
  for (const auto& [id, action] : table->actions_) {
    for (int k : table->available_arms_) {
      const int offset = table->offsets_[k];
      absl::StatusOr<ArmFilters> filters = table->pick_acceptors_->For(*action, table->start_, offset);
      if (!filters.ok()) return filters.status();
      table->kinematics_.emplace(
          std::make_pair(id, k),
          SolveAction(cell.arms()[k], *action, table->start_.segment(offset, cell.arms()[k].robot->dof()),
                      *filters, options));
    }
  }
  return table;
}

const absl::StatusOr<ArmKinematics>& ReachTable::Of(const std::string& id, int arm) const {
  return kinematics_.at({id, arm});
}

std::string ReachTable::TryRelay(const std::string& id, int blocked_slot, bool blocked_pick) {
  std::vector<const PickPlaceAction*> others;
  for (const auto& [other_id, other] : actions_) {
    if (other_id != id) others.push_back(other);
  }
  absl::StatusOr<RelayLeg> leg =
      PlanRelayLeg(cell_, options_, available_arms_, start_, offsets_, *acceptor_, *pick_acceptors_,
                   scene_boxes_, *actions_.at(id), others, blocked_slot, blocked_pick);
  if (!leg.ok()) return std::string(leg.status().message());
  relays_.insert_or_assign(id, *std::move(leg));
  return std::string();
}

absl::StatusOr<bool> ReachTable::SolveClearOfParked(const std::string& id, int arm) {
  Eigen::VectorXd parked = start_;
  for (int other : available_arms_) {
    if (other != arm) parked.segment(offsets_[other], cell_.arms()[other].robot->dof()) = park_[other];
  }
  const PickPlaceAction& action = *actions_.at(id);
  absl::StatusOr<ArmFilters> filters = pick_acceptors_->ClearOfOtherArms(action, parked, offsets_[arm]);
  if (!filters.ok()) return filters.status();
  absl::StatusOr<ArmKinematics> solved =
      SolveAction(cell_.arms()[arm], action, start_.segment(offsets_[arm], cell_.arms()[arm].robot->dof()),
                  *filters, options_);
  if (!solved.ok()) return false;
  kinematics_.insert_or_assign(std::make_pair(id, arm), *std::move(solved));
  return true;
}

absl::StatusOr<const ArmKinematics*> ReachTable::ForMotion(int arm, const PickPlaceAction& action) const {
  auto relay = relays_.find(action.subtask_id);
  if (relay != relays_.end()) {
    // The scheduler puts only a relay leg (on its giver) in a first round.
    if (available_arms_[relay->second.giver_slot] != arm) {
      return absl::InternalError(absl::StrCat("relay leg of ", action.subtask_id, " on the wrong arm"));
    }
    return &relay->second.kinematics;
  }
  const absl::StatusOr<ArmKinematics>& solved = Of(action.subtask_id, arm);
  if (!solved.ok()) return solved.status();
  return &*solved;
}

const ArmKinematics& ReachTable::ForLeg(const PairAssignment::Action& action, int arm) const {
  return action.leg == ActionLeg::kToRelay ? RelayKinematics(action.subtask_id) : *Of(action.subtask_id, arm);
}

const Eigen::Vector3d& ReachTable::PlaceOf(const PairAssignment::Action& action) const {
  return action.leg == ActionLeg::kToRelay ? RelayAction(action.subtask_id).place_position_m
                                           : actions_.at(action.subtask_id)->place_position_m;
}

}  // namespace exs2d::coordinator
