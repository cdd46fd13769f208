// PlanRound (docs/architecture.md §1 step 3, §6): for the next round of the closed loop, choose the
// assignment (scheduler, any AllocationMode) and produce the synchronized, collision-free trajectory of every
// arm of the cell that executes it.
//
// Per arm with an action (pick-and-place, suction, top-down tool):
//   free move to the hover above the pick (approach_height_m) → straight descent (IK, continuous) → grasp
//   event → straight ascent → free move to the hover above the place (object attached to the tool) →
//   straight descent → release event → straight ascent → (optionally) free move to the park configuration.
// Free moves are planned for all arms at once in the cell's joint space (JointSpacePlanner, 12-D); both arms'
// straight segments run side by side on the same clock. An arm without an action moves to its park
// configuration. A pipelined pair (second action's place_after_subtask_id set) waits in time: the second arm
// picks with the first, then holds at its pick hover until the first arm has released and ascended, and only
// then (while the first arm retreats to its park configuration) moves to its place. When its pick hover is in
// the first arm's way (the next block of a stack picked beside the stack), it holds its object at its park
// configuration instead (ScheduledAction::waits_at_park), so the pair still shares the round.
//
// Stages (each in its own file): the request checked against the cell; the reach table (reach_table.h:
// every action on every available arm); relays for what no arm does end to end (relay_leg.h); the
// scheduling problem, whose pair check is the pair sequencer (pair_sequencer.h); the candidate loop
// (candidate_loop.h), which motion-plans the scheduler's first round and refuses what fails; the motion of
// one assignment, phase by phase (motion_builder.h).
//
// Assignment: the scheduler ranks rounds with a kinematic pair pre-check (IK of every pose of both actions
// and the two arms' hover, grasp and release configurations free of arm-arm collision); its first round is
// then motion-planned; a pair whose motion fails is rejected and the scheduler asked again, up to
// max_motion_candidates pairs; then the best single action runs with the other arm parked, and
// RoundPlan::reason says why. Every failure is typed (motion_failure.h: subtask, arm, phase, against what);
// a single action whose motion runs into the parked other arm is solved again on an IK branch and yaw clear
// of it, then offered to the other arm, then a handoff (ruling the arm out at the end that failed); a ready
// subtask whose motion fails on every arm (NOT_FOUND: IK, goal in collision, a blocked straight segment) is
// reported in RoundPlan::unplannable with its typed failure and the round is planned for the rest.
//
// Staggered pairs: an independent pair whose places are closer than stagger_distance_m, or whose place
// hovers or releases collide, runs staggered instead of being rejected: one arm places (the other holding
// its pick hover with its object), ascends and parks, then the other places (ScheduledAction::staggered on
// the waiting arm's action; it waits parked when its pick hover is in the way, as above). The pre-check then
// rejects only what no ordering fixes. Picks whose hovers or grasps collide run one after the other
// (ScheduledAction::picks_second): that arm stays parked while the other picks, then picks while the other
// holds its object at its place hover, and the first picker places first (or both place together).
//
// Relays (handoffs): a ready subtask (or pipelining candidate) that no arm does end to end, whose pick one
// arm reaches and whose place the other reaches, becomes two actions for the scheduler (relay leg, then
// final leg; schedule.h). When its relay leg is chosen, the arm carries the object to a relay point
// (relay_point.h: a free spot of the table both arms reach, close to the segment pick -> place) and releases
// it there, tool at the object's top, at the pick yaw; RoundPlan::relay_actions holds that leg. The subtask
// is not done: the caller grounds it again on the next observation and the other arm finishes it as an
// ordinary subtask.
//
// Simultaneity groups (two subtasks that must run together, one per arm; schedule.h): the round holds both
// members and nothing else, and every phase (DualArmTrajectory::phases: hover, descend, grasp, lift,
// transport, descend_to_place, release, retreat, park) starts and ends together for both arms: free moves are
// one 12-D plan, straight segments are time-scaled to the slower arm, grasps and releases are simultaneous
// events. Never staggered, waiting, picking second or relayed. If no assignment of the members can run, the
// round fails with a typed reason (group_motion_failure.h) instead of falling back to single actions.
//
// Collision world per phase: the cell's table and obstacles, the request's scene boxes (a box that touches
// an unavailable arm at the start is no collision for that arm: a faulted arm froze where it stopped and what
// it dropped may rest against it; every available arm still avoids it) minus the picked
// objects from their descent on, minus each action's place target during its place descent and ascent; held
// objects (HeldObject::BelowTool of held_size_m, turned with the tool's grasp yaw) attached between grasp and
// release, their bottom raised by support_clearance_m on the pick ascent and the place descent; placed
// objects added as boxes at their place pose for the moves after their release. A motion failure names the
// colliding bodies ("pick ascent of right is not collision-free: right/held:block_red_0 / table").
//
// Grasp yaw: a suction cup holds at any angle, so when the nominal yaws are unreachable the tool grasps at
// pick yaw + d and releases at place yaw + d, d in {π/2, -π/2, π} (the object turns the same either way).
// IK failures name the colliding bodies of the rejected configuration ("(straight up: left/link3 /
// left/link5)").
//
// Frames and units: world frame, meters, radians, seconds. Poses: position of the tool tip (suction cup) and
// yaw of the tool about world z; the tool points straight down (robot::TopDownToolPose).
//
// Thread-safety: PlanRound is const and may run concurrently.
//
// Status codes: INVALID_ARGUMENT for a malformed request (field named: unknown or duplicate arm, joints of
// the wrong size or outside limits, an action for an unknown or done subtask, a ready subtask without an
// action, a bad DAG, bad options); a ready subtask unreachable by every available arm without a relay, or
// whose motion no arm can run, is not an error (RoundPlan::unplannable); FAILED_PRECONDITION
// when no arm is available, the current state is in collision or a tool tip is outside the cell's safety
// envelope (every planned state keeps both tool tips inside it), a simultaneity group remains with one arm
// or in sequential mode ("needs two arms"), or a group cannot run (GroupMotionFailure payload);
// DEADLINE_EXCEEDED when the planner runs out of time for the last remaining candidate; the status of
// RoundRequest::stop when it asks planning to end (checked before planning and between candidates, so a
// cancelled or expired call ends after at most one more motion query); INTERNAL for an OMPL
// failure. A failure that belongs to a subtask carries its typed MotionFailure payload (motion_failure.h),
// a group's its GroupMotionFailure.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_ROUND_PLANNER_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_ROUND_PLANNER_H_

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"
#include "common/domain/subtask.h"
#include "common/robot/collision_types.h"
#include "services/coordinator/motion/cartesian_path.h"
#include "services/coordinator/motion/joint_space_planner.h"
#include "services/coordinator/motion/motion_failure.h"
#include "services/coordinator/motion/relay_point.h"
#include "services/coordinator/motion/trajectory.h"
#include "services/coordinator/scheduling/schedule.h"

namespace exs2d::coordinator {

class MotionBuilder;

// A grounded subtask (SA-Map output).
struct PickPlaceAction {
  std::string subtask_id;
  Eigen::Vector3d pick_position_m = Eigen::Vector3d::Zero();   // Tool tip at the grasp (object top centre).
  double pick_yaw_rad = 0.0;                                   // Tool yaw at the grasp.
  Eigen::Vector3d place_position_m = Eigen::Vector3d::Zero();  // Tool tip at the release.
  double place_yaw_rad = 0.0;                                  // Tool yaw at the release.
  std::string pick_object_id;  // Scene box picked (not an obstacle from its descent on); may be empty.
  Eigen::Vector3d held_size_m = Eigen::Vector3d(0.04, 0.04, 0.04);  // Box carried below the tool.
  std::string place_target_id;  // Scene box it goes into or onto (ignored while placing); may be empty.
};

struct ArmJointState {
  std::string name;
  Eigen::VectorXd joints_rad;
  bool available = true;  // false: faulted, gets no action and does not move (it stays an obstacle).
};

// Asked before planning and before each motion candidate: OK to go on, or the status planning ends with
// (the service: CANCELLED when the caller has gone away, DEADLINE_EXCEEDED when the call's deadline has
// passed), the candidates tried so far added to its message. Must be cheap and must not block.
using StopCheck = std::function<absl::Status()>;

struct RoundRequest {
  std::vector<domain::Subtask> subtasks;  // The task's whole DAG.
  std::vector<std::string> done;
  // Every ready subtask must have one; a not-yet-ready subtask with one may join as a pipelined second.
  std::vector<PickPlaceAction> actions;
  std::vector<ArmJointState> arms;              // Every arm of the cell.
  std::vector<robot::BoxObstacle> scene_boxes;  // Scene objects (the cell's table/obstacles are added).
  StopCheck stop;  // Empty: planning runs to its own end (each query is bounded by the planner's budget).
};

// A ready subtask no available arm can do on the round's observation, neither end to end nor by a handoff.
struct UnplannableSubtask {
  std::string subtask_id;
  std::string reason;  // Each arm's reason and why no handoff exists.
  // When its motion (not its kinematics) failed on every arm: the last failure, typed.
  std::optional<MotionFailure> failure;
};

struct RoundPlan {
  ScheduledRound round;          // The chosen assignment (one or two actions).
  DualArmTrajectory trajectory;  // Every arm of the cell, one clock.
  bool single_arm_fallback = false;
  std::string reason;  // Why the round has one action when two arms were available; else empty.
  // Candidates whose motion failed, in order: "s1@left+s2@right: <why>" (pairs) or "s1@left: <why>".
  std::vector<std::string> rejected_pairs;
  RoundsLowerBound lower_bound;  // Of the remaining subtasks before this round.
  int planned_rounds = 0;        // Rounds the scheduler expects for the remaining subtasks.
  // By subtask id, for each action of `round` with relay() (a handoff leg): the action as executed, its
  // place the relay point (tool tip at the release, yaw = the pick yaw). That subtask is NOT done after
  // this round: the caller grounds it again on the next observation (its pick is then in the shared band)
  // and it is finished by the other arm.
  std::map<std::string, PickPlaceAction> relay_actions;
  // By subtask id, for each action of `round` whose place the planner changed: the two members of a joint
  // carry (joint_carry.h, one object held by both arms), their places made one rigid move of the object.
  // The caller reports these places, not the requested ones.
  std::map<std::string, PickPlaceAction> planned_actions;
  // Ready subtasks left out of `round` because no arm can do them (each with its own reason), together with
  // the subtasks behind them. When every ready subtask is here, `round` has no action and `trajectory` is
  // empty.
  std::vector<UnplannableSubtask> unplannable;
};

struct RoundPlannerOptions {
  double approach_height_m = 0.10;  // Hover above pick and place.
  // During the pick ascent and the place descent the held box is checked with its bottom raised by this
  // (at most half its height): there it rests on, or is released just above, its support (the table, a
  // bowl, a block), and a support height estimated a millimetre high must not read as a collision. As both
  // segments are vertical, the unchecked slice only ever sweeps the first (last) few mm above the support.
  double support_clearance_m = robot::kDefaultSupportClearanceM;
  double gripper_dwell_s = 0.2;     // Held still at each grasp and release.
  double speed_scale = 1.0;         // Fraction of each joint's speed limit, (0, 1].
  bool return_to_park = true;       // End the round with every arm parked (clear view for the next Capture).
  // Per arm; default: the cell's park pose (CellArm::park_joints).
  std::map<std::string, Eigen::VectorXd> park_joints;
  int max_motion_candidates = 3;  // Pairs motion-planned before falling back to one arm.
  // Independent pairs whose places are closer than this (xy) run staggered: the second arm's place waits
  // until the first arm has released, ascended and parked (ScheduledAction::staggered). Pairs whose release
  // configurations collide are staggered too; only pairs staggering cannot fix are rejected.
  double stagger_distance_m = 0.10;
  // A joint carry (joint_carry.h: one object held by both arms, with what rides on it by friction) runs its
  // lift, transport and lowering with the tools no faster than this and accelerating no harder (a
  // trapezoidal speed profile along each straight stretch): a block on a tray slides at 1.5 m/s^2 (friction
  // 0.15), and at the joints' limits the tray left it behind. <= 0: no cap.
  double joint_carry_max_speed_mps = 0.10;
  double joint_carry_max_accel_mps2 = 0.5;
  // A fold (joint_carry.h: an action laying its object onto itself, a cloth's corner onto another): the
  // hover above its pick and place, in place of approach_height_m (a cloth dragged by a taller lift slides
  // toward the arms), and the height of a joint fold's arc over the straight line between its ends. The
  // defaults are the sim's two-arm oracle's fold, which reaches reward >= 0.99 on fold-cloth.
  double fold_lift_m = 0.01;
  double fold_arc_height_m = 0.08;
  // Relay point search for subtasks no single arm can do (approach_height_m is taken from above).
  RelayPointOptions relay;
  CartesianPathOptions cartesian;
  JointPlannerOptions joint;
  SchedulerOptions scheduler;
};

class RoundPlanner final {
 public:
  // `cell` should carry a collision padding (CellModelOptions::collision.padding_m, the service uses
  // 0.005 m; it pads against the other arm and the environment only) for the gap between checked states.
  // INVALID_ARGUMENT for bad options or park joints (outside the limits or the cell's safety envelope).
  static absl::StatusOr<std::unique_ptr<RoundPlanner>> Create(std::shared_ptr<const cell::CellModel> cell,
                                                              const RoundPlannerOptions& options = {});
  ~RoundPlanner();  // Out of line: MotionBuilder is complete only in round_planner.cc.

  // A ready subtask that no available arm can do (and no handoff can save) is reported in
  // RoundPlan::unplannable and the round is planned for the rest; other failures are the round's error.
  absl::StatusOr<RoundPlan> PlanRound(const RoundRequest& request) const;

  // Motion only, for a given assignment (round.actions name subtasks of `actions` and arms of the cell).
  absl::StatusOr<DualArmTrajectory> PlanAssignment(const ScheduledRound& round,
                                                   const std::vector<PickPlaceAction>& actions,
                                                   const std::vector<ArmJointState>& arms,
                                                   const std::vector<robot::BoxObstacle>& scene_boxes) const;

  const cell::CellModel& cell() const { return *cell_; }
  const Eigen::VectorXd& park_joints(int arm) const { return park_[arm]; }
  const RoundPlannerOptions& options() const { return options_; }

 private:
  // PlanRound for `request` without the `unplannable` subtasks and those behind them, reporting them.
  absl::StatusOr<RoundPlan> PlanWithout(const RoundRequest& request,
                                        std::vector<UnplannableSubtask> unplannable) const;
  // PlanRound's stages for `request`, whose joint carries' places are already rigid (joint_carry.h);
  // `original` is the caller's request, for RoundPlan::planned_actions.
  absl::StatusOr<RoundPlan> PlanRigidRound(const RoundRequest& original, const RoundRequest& request) const;
  RoundPlanner(std::shared_ptr<const cell::CellModel> cell, const RoundPlannerOptions& options);

  std::shared_ptr<const cell::CellModel> cell_;
  RoundPlannerOptions options_;
  std::vector<Eigen::VectorXd> park_;  // Per cell arm.
  std::unique_ptr<MotionBuilder> motion_;  // The motion stage (motion_builder.h).
};

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_ROUND_PLANNER_H_
