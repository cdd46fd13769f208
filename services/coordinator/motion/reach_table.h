// The reach table of PlanRound (round_planner.h): every action of a round request solved on every available
// arm (SolveAction with the pick side's IK filter, action_kinematics.h), the relay legs registered for the
// actions no arm does end to end (relay_leg.h), and the second solve of a single action clear of the parked
// other arm. The pair sequencer and the candidate loop read their kinematics here.
//
// Frames and units: world frame, meters, radians; `start` is the cell state (every arm's joints, in cell
// order), `offsets` each arm's offset in it, `available_arms` the cell indices of the arms that may move.
// A "slot" is an index into `available_arms`.
//
// Thread-safety: not thread-safe (TryRelay and SolveClearOfParked change the table; the IK filters are built
// on first use). One table per PlanRound call.
//
// Status codes: Create returns the cell's MakeCollisionChecker errors; an action's own kinematics failure
// (NOT_FOUND naming the pose and the colliding bodies, with its typed MotionFailure) is kept in the table as
// that action's entry, not returned.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_REACH_TABLE_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_REACH_TABLE_H_

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"
#include "common/robot/collision_types.h"
#include "services/coordinator/motion/action_kinematics.h"
#include "services/coordinator/motion/ik_acceptor.h"
#include "services/coordinator/motion/relay_leg.h"
#include "services/coordinator/motion/round_planner.h"
#include "services/coordinator/scheduling/schedule.h"

namespace exs2d::coordinator {

// The solved kinematics of `action` on cell arm `arm`, for the motion of one assignment.
using KinematicsLookup =
    std::function<absl::StatusOr<const ArmKinematics*>(int arm, const PickPlaceAction& action)>;

class ReachTable final {
 public:
  // `actions`: the request's actions by subtask id (they must outlive the table); `scene_boxes`: the
  // round's collision boxes; `park`: each cell arm's park configuration.
  static absl::StatusOr<std::unique_ptr<ReachTable>> Create(
      const cell::CellModel& cell, const RoundPlannerOptions& options, std::vector<Eigen::VectorXd> park,
      Eigen::VectorXd start, std::vector<int> offsets, std::vector<int> available_arms,
      std::vector<robot::BoxObstacle> scene_boxes, std::map<std::string, const PickPlaceAction*> actions);

  ReachTable(const ReachTable&) = delete;
  ReachTable& operator=(const ReachTable&) = delete;

  const std::vector<int>& available_arms() const { return available_arms_; }
  const Eigen::VectorXd& start() const { return start_; }
  const std::vector<int>& offsets() const { return offsets_; }
  const std::map<std::string, const PickPlaceAction*>& actions() const { return actions_; }

  // The end-to-end kinematics of subtask `id` on cell arm `arm` (or why there is none).
  const absl::StatusOr<ArmKinematics>& Of(const std::string& id, int arm) const;
  bool Reaches(const std::string& id, int arm) const { return Of(id, arm).ok(); }

  // Registers a handoff for `id` (relay_leg.h); returns why there is none (empty when registered). The arm
  // at `blocked_slot` (or -1) is treated as not reaching the pick (`blocked_pick`) or the place.
  std::string TryRelay(const std::string& id, int blocked_slot, bool blocked_pick);
  bool HasRelay(const std::string& id) const { return relays_.count(id) > 0; }
  // Only for an id with HasRelay: the leg as executed (place = the relay point), its giver's slot and
  // kinematics.
  const PickPlaceAction& RelayAction(const std::string& id) const { return relays_.at(id).action; }
  int RelayGiverSlot(const std::string& id) const { return relays_.at(id).giver_slot; }
  const ArmKinematics& RelayKinematics(const std::string& id) const { return relays_.at(id).kinematics; }

  // Solves `id` on cell arm `arm` again with every other available arm at its park configuration in the IK
  // filter; true (and the entry replaced) when a solution clear of them exists.
  absl::StatusOr<bool> SolveClearOfParked(const std::string& id, int arm);

  // The kinematics the motion runs for `action` on cell arm `arm`: its relay leg's (on the giver only;
  // INTERNAL on another arm), else its end-to-end entry (the entry's error when it has none).
  absl::StatusOr<const ArmKinematics*> ForMotion(int arm, const PickPlaceAction& action) const;
  // For a pair the scheduler proposes: the leg's kinematics (a relay leg's or the end-to-end entry, which
  // must be solved) and where it releases.
  const ArmKinematics& ForLeg(const PairAssignment::Action& action, int arm) const;
  const Eigen::Vector3d& PlaceOf(const PairAssignment::Action& action) const;

 private:
  ReachTable(const cell::CellModel& cell, const RoundPlannerOptions& options);

  const cell::CellModel& cell_;
  const RoundPlannerOptions& options_;
  std::vector<Eigen::VectorXd> park_;
  Eigen::VectorXd start_;
  std::vector<int> offsets_;
  std::vector<int> available_arms_;
  std::vector<robot::BoxObstacle> scene_boxes_;  // PickAcceptors holds a reference: never reassigned.
  std::map<std::string, const PickPlaceAction*> actions_;
  std::unique_ptr<IkAcceptor> acceptor_;
  std::unique_ptr<PickAcceptors> pick_acceptors_;
  std::map<std::pair<std::string, int>, absl::StatusOr<ArmKinematics>> kinematics_;
  std::map<std::string, RelayLeg> relays_;
};

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_REACH_TABLE_H_
