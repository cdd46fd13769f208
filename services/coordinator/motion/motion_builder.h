// The motion stage of PlanRound (round_planner.h): the synchronized, collision-free trajectory of every arm
// of the cell for one assignment (a ScheduledRound of one or two actions) whose kinematics are solved
// (action_kinematics.h: hovers, straight descents, grasp yaw). The candidate loop (candidate_loop.h) calls it
// for each candidate, RoundPlanner::PlanAssignment for a given assignment.
//
// Phases (DualArmTrajectory::phases, named by motion_failure.h's PhaseName):
//   hover: every acting arm to its pick hover (one that picks second: to park), every idle available arm to
//     park, one joint-space plan for all arms at once (JointSpacePlanner);
//   descend, grasp, lift: straight segments side by side on one clock, a grasp event per arm held still for
//     gripper_dwell_s; with picks_second, second_pick then moves the first picker to its place hover and the
//     second to its pick hover, and the second picks alone;
//   transport, descend_to_place, release, retreat: the same for the places. A waiting arm (a pipelined
//     second, or the later half of a staggered pair) holds its pick hover (its park configuration with
//     waits_at_park) until the other has released and ascended; a staggered pair first parks the other arm
//     (park) before the waiting arm moves to its place;
//   park: with return_to_park, every available arm to its park configuration.
// A simultaneity group (ScheduledRound::simultaneous) runs its straight segments time-scaled to the slower
// arm, so that both arms start and end every phase together; a group whose two members pick one object is a
// joint carry (joint_carry.h): the transport is the object's rigid move (both tools checked densely as one
// motion; one arc of fold_arc_height_m for a fold, whose hovers are fold_lift_m above its pick and place),
// the lift, transport and lowering capped at joint_carry_max_speed_mps / _accel_mps2, and what rides on the
// object is no obstacle from the grasp on.
//
// Collision world per phase: the cell's table, obstacles and safety envelope, the scene boxes (a box's
// touching_arms ignore it) minus the picked objects from their descent on, minus each action's place target
// during its place descent and ascent; held objects (the picked scene box as perception saw it, else a box of
// held_size_m below the tool at the grasp yaw) attached between grasp and release, their bottom raised by
// support_clearance_m on the pick ascent and the place descent, and the neighbours they touch from the side
// at rest ignored on those two segments; placed objects added as boxes at their place pose for the moves
// after their release.
//
// Frames and units: world frame, meters, radians, seconds. Joint vectors concatenate the arms in cell order.
//
// Thread-safety: Build is const and may run concurrently (each call has its own state).
//
// Status codes: Create: INVALID_ARGUMENT for a null cell, bad options (gripper_dwell_s, speed_scale,
// support_clearance_m, the joint-carry caps, the joint planner's) or park configurations (one per arm, inside
// its limits). Build: INVALID_ARGUMENT for a malformed round (field named: start, available,
// round.actions[i].arm unknown, unavailable or used twice, round.actions[i].subtask_id without an action);
// the kinematics lookup's status as it is; for a motion that fails, the joint planner's status (NOT_FOUND for
// a goal in collision, DEADLINE_EXCEEDED, INTERNAL) or NOT_FOUND for a straight segment that is not
// collision-free, each with its typed MotionFailure payload (motion_failure.h: subtask, arm, phase, against
// what) and the colliding bodies in the message ("pick ascent of right is not collision-free: ...").
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_MOTION_BUILDER_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_MOTION_BUILDER_H_

#include <memory>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"
#include "common/robot/collision_types.h"
#include "services/coordinator/motion/joint_space_planner.h"
#include "services/coordinator/motion/reach_table.h"
#include "services/coordinator/motion/round_planner.h"
#include "services/coordinator/motion/trajectory.h"
#include "services/coordinator/scheduling/schedule.h"

namespace exs2d::coordinator {

class MotionBuilder final {
 public:
  // `park`: per cell arm, where idle arms go and every round ends (RoundPlanner::park_joints). `options`:
  // gripper_dwell_s, speed_scale, support_clearance_m, return_to_park, the joint-carry caps and `joint`.
  static absl::StatusOr<std::unique_ptr<MotionBuilder>> Create(std::shared_ptr<const cell::CellModel> cell,
                                                               const RoundPlannerOptions& options,
                                                               std::vector<Eigen::VectorXd> park);

  // The trajectory of `round` from `start` (every arm, cell order; an arm with `available` false never
  // moves): each of round.actions names a subtask of `actions` (as executed: a relay leg ends at its relay
  // point) and an available arm, and `kinematics_of` gives its solved kinematics on that arm (cell index).
  // `scene_boxes`: the scene as the round sees it (the cell's table and obstacles are added).
  absl::StatusOr<DualArmTrajectory> Build(const ScheduledRound& round,
                                          const std::vector<PickPlaceAction>& actions,
                                          const KinematicsLookup& kinematics_of, const Eigen::VectorXd& start,
                                          const std::vector<bool>& available,
                                          const std::vector<robot::BoxObstacle>& scene_boxes) const;

 private:
  MotionBuilder(std::shared_ptr<const cell::CellModel> cell, const RoundPlannerOptions& options,
                std::vector<Eigen::VectorXd> park);

  std::shared_ptr<const cell::CellModel> cell_;
  RoundPlannerOptions options_;
  std::vector<Eigen::VectorXd> park_;  // Per cell arm.
  std::unique_ptr<JointSpacePlanner> joint_planner_;
  Eigen::VectorXd max_velocity_;  // Concatenated, scaled by speed_scale.
};

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_MOTION_BUILDER_H_
