// The relay planner of PlanRound (handoffs; relay_point.h): for an action that no available arm does end to
// end, the relay leg on the giver (the arm that reaches the pick while the other reaches the place): the
// action carried to a relay point, a free spot of the table both arms reach close to the segment pick ->
// place, released there at the pick yaw with the tool at the object's top, with the giver's whole leg solved
// (SolveAction) at that spot. The arm at `blocked_slot` (or -1) is treated as not reaching the pick
// (`blocked_pick`) or the place, whatever its IK says: its motion there failed (a typed MotionFailure
// against the other arm, motion_failure.h).
//
// Frames and units: world frame, meters, radians. Thread-safety: not thread-safe (PickAcceptors builds
// acceptors on first use).
// Status codes: FAILED_PRECONDITION with one arm; NOT_FOUND saying why there is no handoff ("no handoff
// either: no arm reaches the pick while the other reaches the place", or FindRelayPoint's "no relay point for
// a handoff from left to right: ..."); the cell's MakeCollisionChecker errors.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_RELAY_LEG_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_RELAY_LEG_H_

#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"
#include "common/robot/collision_types.h"
#include "services/coordinator/motion/action_kinematics.h"
#include "services/coordinator/motion/ik_acceptor.h"
#include "services/coordinator/motion/round_planner.h"

namespace exs2d::coordinator {

struct RelayLeg {
  PickPlaceAction action;    // The leg as executed: its place is the relay point, no place target.
  ArmKinematics kinematics;  // Of the giver.
  int giver_slot = 0;        // Index into the available arms.
};

// `available_arms`: the cell indices of the two available arms; `start`, `offsets`: the cell state and each
// arm's offset in it; `acceptor`: the cell-only IK filter; `scene_boxes`: the round's collision boxes;
// `others`: the round's other actions, whose release spots are kept free.
absl::StatusOr<RelayLeg> PlanRelayLeg(const cell::CellModel& cell, const RoundPlannerOptions& options,
                                      const std::vector<int>& available_arms, const Eigen::VectorXd& start,
                                      const std::vector<int>& offsets, const IkAcceptor& acceptor,
                                      PickAcceptors& pick_acceptors,
                                      const std::vector<robot::BoxObstacle>& scene_boxes,
                                      const PickPlaceAction& action,
                                      const std::vector<const PickPlaceAction*>& others, int blocked_slot,
                                      bool blocked_pick);

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_RELAY_LEG_H_
