#include "services/coordinator/motion/round_planner.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <tuple>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/cell/safety_envelope.h"
#include "common/cell/scene_obstacles.h"
#include "common/robot/pose_utils.h"
#include "services/coordinator/motion/action_kinematics.h"
#include "services/coordinator/motion/candidate_loop.h"
#include "services/coordinator/motion/cartesian_path.h"
#include "services/coordinator/motion/group_motion_failure.h"
#include "services/coordinator/motion/ik_acceptor.h"
#include "services/coordinator/motion/joint_carry.h"
#include "services/coordinator/motion/motion_failure.h"
#include "services/coordinator/motion/pair_sequencer.h"
#include "services/coordinator/motion/path_validation.h"
#include "services/coordinator/motion/reach_table.h"
#include "services/coordinator/motion/relay_leg.h"
#include "services/coordinator/motion/relay_point.h"
#include "services/coordinator/motion/round_request_pruning.h"
#include "services/coordinator/scheduling/scheduler.h"

namespace exs2d::coordinator {
namespace {

struct ActiveArm {
  int arm = 0;
  const PickPlaceAction* action = nullptr;
  const ArmKinematics* kinematics = nullptr;
  bool waits = false;  // Pipelined second: its place waits for the other arm's release and ascent.
  // Staggered independent pair (waits too): the other arm parks before this one moves to its place, so the
  // two tools never work the shared place area at the same time.
  bool staggered = false;
  // Waits (above) at its park configuration, holding its object, instead of at its pick hover.
  bool waits_at_park = false;
  // Picks second: parked while the other arm picks, then picks while the other holds at its place hover.
  bool picks_second = false;
};

// What collides during one phase.
struct PhaseWorld {
  std::set<std::string> excluded;                 // Scene boxes ignored.
  std::set<std::string> touching;                 // Scene and placed boxes ignored (see TouchedBoxes).
  std::map<std::string, robot::HeldObject> held;  // By arm name.
  std::vector<robot::BoxObstacle> placed;         // Objects put down earlier in the round.
};

// The object where it was released: the tool at release carrying `held`.
robot::BoxObstacle PlacedBox(const PickPlaceAction& action, const Eigen::Isometry3d& tool_at_release,
                             const robot::HeldObject& held) {
  robot::BoxObstacle box;
  box.name =
      action.pick_object_id.empty() ? absl::StrCat(action.subtask_id, ":placed") : action.pick_object_id;
  box.pose_in_world = tool_at_release * held.box_in_tool;
  box.size_m = held.size_m;
  return box;
}

// Accumulates the round's trajectory phase by phase from the current state.
class MotionBuilder {
 public:
  MotionBuilder(const cell::CellModel& cell, const JointSpacePlanner& planner,
                const std::vector<robot::BoxObstacle>& scene_boxes, const Eigen::VectorXd& start,
                const std::vector<bool>& available, const Eigen::VectorXd& max_velocity, double dwell_s)
      : cell_(cell),
        planner_(planner),
        scene_boxes_(scene_boxes),
        max_velocity_(max_velocity),
        dwell_s_(dwell_s),
        q_(start) {
    int offset = 0;
    for (size_t k = 0; k < cell.arms().size(); ++k) {
      const cell::CellArm& arm = cell.arms()[k];
      trajectory_.arm_names.push_back(arm.name);
      trajectory_.joint_offsets.push_back(offset);
      offsets_.push_back(offset);
      offset += arm.robot->dof();
      // An unavailable arm (faulted, excluded) cannot be commanded: free-space plans must not move it.
      frozen_.insert(frozen_.end(), arm.robot->dof(), k < available.size() && !available[k]);
    }
    trajectory_.AppendWaypoint(q_, max_velocity_);
  }

  const Eigen::VectorXd& q() const { return q_; }
  double now() const { return trajectory_.duration_s(); }
  // The arms with an action this round and their subtasks, for typed failures.
  void SetActing(std::map<std::string, std::string> subtask_by_arm) { acting_ = std::move(subtask_by_arm); }
  // Starts `phase` at the current end of the trajectory (the previous one ends there).
  void BeginPhase(ActionPhase phase) {
    EndPhase();
    trajectory_.phases.push_back(coordinator::MotionPhase{std::string(PhaseName(phase)), now(), now()});
    phase_ = phase;
    open_phase_ = true;
  }
  void EndPhase() {
    if (open_phase_) trajectory_.phases.back().end_s = now();
    open_phase_ = false;
  }
  // The typed failure of the last failed MoveTo or Straight.
  const MotionFailure& failure() const { return failure_; }
  int offset(int arm) const { return offsets_[arm]; }
  int dof(int arm) const { return cell_.arms()[arm].robot->dof(); }

  absl::Status MoveTo(const Eigen::VectorXd& goal, const PhaseWorld& world, absl::string_view what) {
    if ((goal - q_).cwiseAbs().maxCoeff() < 1e-12) return absl::OkStatus();
    absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker = Checker(world);
    if (!checker.ok()) return checker.status();
    absl::StatusOr<std::vector<Eigen::VectorXd>> path = planner_.Plan(**checker, q_, goal, frozen_);
    if (!path.ok()) {
      // A start or goal in collision is the usual cause: name the bodies.
      std::string contacts = FirstContacts(**checker, q_, q_, 1.0);
      if (!contacts.empty()) contacts = absl::StrCat(" (start: ", contacts, ")");
      const std::string at_goal = FirstContacts(**checker, goal, goal, 1.0);
      if (!at_goal.empty()) absl::StrAppend(&contacts, " (goal: ", at_goal, ")");
      std::optional<std::pair<std::string, std::string>> contact =
          FirstContactPair(**checker, goal, goal, 1.0);
      if (!contact.has_value()) contact = FirstContactPair(**checker, q_, q_, 1.0);
      return Failed(
          absl::Status(path.status().code(), absl::StrCat(what, ": ", path.status().message(), contacts)),
          contact, world, Obstruction::kNoPath);
    }
    for (size_t i = 1; i < path->size(); ++i) trajectory_.AppendWaypoint((*path)[i], max_velocity_);
    q_ = goal;
    return absl::OkStatus();
  }

  // Runs the arms' joint paths side by side (a shorter one holds its end; with `time_scaled`, every path is
  // resampled to the longest one's step count instead, linearly between its points, so all arms start and
  // end together), checked densely as one motion.
  // With `max_tool_speed_mps` > 0, the tools (the farthest-moving one's travel per step, by FK) follow a
  // trapezoidal speed profile up to that speed and `max_tool_accel_mps2` over the whole stretch.
  absl::Status Straight(const std::vector<std::pair<int, const std::vector<Eigen::VectorXd>*>>& paths,
                        bool reverse, const PhaseWorld& world, absl::string_view what,
                        bool time_scaled = false, double max_tool_speed_mps = 0.0,
                        double max_tool_accel_mps2 = 0.0) {
    absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker = Checker(world);
    if (!checker.ok()) return checker.status();
    size_t steps = 0;
    for (const auto& [arm, path] : paths) steps = std::max(steps, path->size());
    auto point = [&](const std::vector<Eigen::VectorXd>& path, size_t i) -> Eigen::VectorXd {
      auto at = [&](size_t index) -> const Eigen::VectorXd& {
        return path[reverse ? path.size() - 1 - index : index];
      };
      if (!time_scaled || path.size() == steps || steps < 2) return at(std::min(i, path.size() - 1));
      const double f =
          static_cast<double>(i) * static_cast<double>(path.size() - 1) / static_cast<double>(steps - 1);
      const size_t below = std::min(static_cast<size_t>(std::floor(f)), path.size() - 1);
      const size_t above = std::min(below + 1, path.size() - 1);
      const double w = f - static_cast<double>(below);
      return (1.0 - w) * at(below) + w * at(above);
    };
    // The tools' travel per step and in all, for the speed profile.
    std::vector<double> travel(steps, 0.0);
    double length = 0.0;
    if (max_tool_speed_mps > 0.0 && max_tool_accel_mps2 > 0.0) {
      for (size_t i = 1; i < steps; ++i) {
        for (const auto& [arm, path] : paths) {
          const cell::CellArm& cell_arm = cell_.arms()[arm];
          travel[i] = std::max(travel[i], (cell_arm.ToolPoseInWorld(point(*path, i)).translation() -
                                           cell_arm.ToolPoseInWorld(point(*path, i - 1)).translation())
                                              .norm());
        }
        length += travel[i];
      }
    }
    double along = 0.0;
    for (size_t i = 1; i < steps; ++i) {
      Eigen::VectorXd next = q_;
      for (const auto& [arm, path] : paths) next.segment(offsets_[arm], dof(arm)) = point(*path, i);
      double min_duration_s = 0.0;
      if (length > 0.0 && travel[i] > 0.0) {
        const double middle = along + 0.5 * travel[i];
        const double speed = std::min({max_tool_speed_mps, std::sqrt(2.0 * max_tool_accel_mps2 * middle),
                                       std::sqrt(2.0 * max_tool_accel_mps2 * (length - middle))});
        min_duration_s = travel[i] / speed;
        along += travel[i];
      }
      if (!SegmentIsCollisionFree(**checker, q_, next, planner_.options().motion_resolution_rad)) {
        std::vector<std::string> arms;
        for (const auto& [arm, path] : paths) arms.push_back(cell_.arms()[arm].name);
        return Failed(absl::NotFoundError(absl::StrCat(
                          what, " of ", absl::StrJoin(arms, "+"), " is not collision-free: ",
                          FirstContacts(**checker, q_, next, planner_.options().motion_resolution_rad))),
                      FirstContactPair(**checker, q_, next, planner_.options().motion_resolution_rad), world,
                      Obstruction::kUnknown);
      }
      trajectory_.AppendWaypointAtLeast(next, max_velocity_, min_duration_s);
      q_ = next;
    }
    return absl::OkStatus();
  }

  // The scene and placed boxes that the held objects of `arms` overlap at `q` (their grasp or release)
  // from the side: bounding boxes of neighbours that touch the object at rest (perception saw them there,
  // grounding chose the release spot free in the heightmap), whose real shapes do not collide with it (an
  // L or a triangle fills little of its box). A box under or over the held object's centre is never
  // returned: that overlap is real. Only used for the vertical moves with the object at rest at one end; the
  // reverse move without the held object (pick descent, place ascent) checks the arm against those boxes.
  absl::StatusOr<std::set<std::string>> TouchedBoxes(const Eigen::VectorXd& q, const PhaseWorld& world,
                                                     const std::vector<const ActiveArm*>& arms) const {
    absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker = Checker(world);
    if (!checker.ok()) return checker.status();
    absl::StatusOr<robot::CollisionReport> report = (*checker)->Check(q, true);
    if (!report.ok()) return report.status();
    std::vector<robot::BoxObstacle> candidates = scene_boxes_;
    candidates.insert(candidates.end(), world.placed.begin(), world.placed.end());
    std::set<std::string> touched;
    for (const ActiveArm* a : arms) {
      const cell::CellArm& arm = cell_.arms()[a->arm];
      auto held = world.held.find(arm.name);
      if (held == world.held.end()) continue;
      const Eigen::Isometry3d held_pose =
          arm.ToolPoseInWorld(q.segment(offsets_[a->arm], dof(a->arm))) * held->second.box_in_tool;
      const std::set<std::string> beside = robot::SideTouchingBoxes(
          *report, robot::HeldBodyName(arm.name, held->second.name), held_pose.translation(), candidates);
      touched.insert(beside.begin(), beside.end());
    }
    return touched;
  }

  void Gripper(const std::vector<const ActiveArm*>& arms, GripperAction action) {
    for (const ActiveArm* arm : arms) {
      trajectory_.AddEventAtEnd(cell_.arms()[arm->arm].name, action, arm->action->subtask_id);
    }
    trajectory_.AppendWaypoint(q_, max_velocity_, dwell_s_);
  }

  DualArmTrajectory Take() {
    EndPhase();
    return std::move(trajectory_);
  }

 private:
  // Records the typed failure of the current phase (against `contact`'s other body, else `without_contact`)
  // and attaches it to `status`.
  absl::Status Failed(absl::Status status, const std::optional<std::pair<std::string, std::string>>& contact,
                      const PhaseWorld& world, Obstruction without_contact) {
    std::vector<std::string> arm_names;
    for (const cell::CellArm& arm : cell_.arms()) arm_names.push_back(arm.name);
    std::set<std::string> acting;
    for (const auto& [arm, subtask] : acting_) acting.insert(arm);
    MotionFailure failure;
    if (contact.has_value()) {
      std::set<std::string> scene;
      for (const robot::BoxObstacle& box : scene_boxes_) scene.insert(box.name);
      for (const robot::BoxObstacle& box : world.placed) scene.insert(box.name);
      failure = FailureFromContact(contact->first, contact->second, arm_names, acting, scene);
    } else {
      failure.against = without_contact;
      if (acting.size() == 1) failure.arm = *acting.begin();
    }
    failure.phase = phase_;
    auto subtask = acting_.find(failure.arm);
    if (subtask != acting_.end()) failure.subtask_id = subtask->second;
    failure_ = failure;
    return WithMotionFailure(std::move(status), failure);
  }

  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> Checker(const PhaseWorld& world) const {
    std::vector<robot::BoxObstacle> boxes;
    for (const robot::BoxObstacle& box : scene_boxes_) {
      if (world.excluded.count(box.name) == 0 && world.touching.count(box.name) == 0) boxes.push_back(box);
    }
    for (const robot::BoxObstacle& box : world.placed) {
      if (world.touching.count(box.name) == 0) boxes.push_back(box);
    }
    // The safety envelope too: the arm gateway refuses any waypoint whose tool tip leaves it.
    return cell_.MakeCollisionChecker(boxes, world.held, cell_.WithSafetyEnvelope());
  }

  const cell::CellModel& cell_;
  const JointSpacePlanner& planner_;
  const std::vector<robot::BoxObstacle>& scene_boxes_;
  Eigen::VectorXd max_velocity_;
  double dwell_s_;
  Eigen::VectorXd q_;
  std::vector<int> offsets_;
  std::vector<bool> frozen_;  // Per joint of the concatenated state: held at its start value.
  DualArmTrajectory trajectory_;
  bool open_phase_ = false;
  std::map<std::string, std::string> acting_;  // Subtask by arm name.
  ActionPhase phase_ = ActionPhase::kUnknown;
  MotionFailure failure_;
};

// The object an arm carries, fixed to its tool at the grasp configuration `q_grasp`: the picked scene box as
// perception saw it (robot::GraspedAsSeen), or, for an action without a scene box, a box of held_size_m
// centred below the tool at the object's yaw (a gripper's tip grasp_depth_m below its top).
robot::HeldObject AttachedObject(const cell::CellArm& arm, const ActiveArm& active,
                                 const Eigen::VectorXd& q_grasp,
                                 const std::vector<robot::BoxObstacle>& scene_boxes) {
  const PickPlaceAction& action = *active.action;
  if (!action.pick_object_id.empty()) {
    const std::optional<robot::BoxObstacle> box = cell::EnclosingBox(scene_boxes, action.pick_object_id);
    if (box.has_value()) return robot::GraspedAsSeen(arm.ToolPoseInWorld(q_grasp), *box);
  }
  const std::string name = action.pick_object_id.empty() ? action.subtask_id : action.pick_object_id;
  robot::HeldObject held =
      robot::HeldObject::BelowTool(action.held_size_m, active.kinematics->held_yaw_in_tool_rad, name);
  held.box_in_tool.translation().z() -=
      active.kinematics->grasp_depth_m;  // the fingers hold it from the side
  return held;
}

// The request's arms in cell order, validated.
absl::StatusOr<std::vector<const ArmJointState*>> OrderArms(const cell::CellModel& cell,
                                                            const std::vector<ArmJointState>& arms) {
  std::vector<const ArmJointState*> ordered(cell.arms().size(), nullptr);
  for (size_t i = 0; i < arms.size(); ++i) {
    int index = -1;
    for (size_t k = 0; k < cell.arms().size(); ++k) {
      if (cell.arms()[k].name == arms[i].name) index = static_cast<int>(k);
    }
    if (index < 0)
      return absl::NotFoundError(absl::StrCat("arms[", i, "].name: unknown arm \"", arms[i].name, "\""));
    if (ordered[index] != nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat("arms[", i, "].name: duplicate arm \"", arms[i].name, "\""));
    }
    if (absl::Status status = cell.arms()[index].robot->ValidateJointPositions(arms[i].joints_rad, 1e-6);
        !status.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("arms[", i, "].joints_rad: ", status.message()));
    }
    ordered[index] = &arms[i];
  }
  for (size_t k = 0; k < ordered.size(); ++k) {
    if (ordered[k] == nullptr) {
      return absl::InvalidArgumentError(
          absl::StrCat("arms: missing the state of arm \"", cell.arms()[k].name, "\""));
    }
  }
  return ordered;
}

}  // namespace

RoundPlanner::RoundPlanner(std::shared_ptr<const cell::CellModel> cell, const RoundPlannerOptions& options)
    : cell_(std::move(cell)), options_(options) {}

absl::StatusOr<std::unique_ptr<RoundPlanner>> RoundPlanner::Create(
    std::shared_ptr<const cell::CellModel> cell, const RoundPlannerOptions& options) {
  if (cell == nullptr || cell->arms().empty())
    return absl::InvalidArgumentError("cell: null or without arms");
  if (!(options.approach_height_m > 0.0))
    return absl::InvalidArgumentError("options.approach_height_m must be > 0");
  if (!(options.gripper_dwell_s >= 0.0))
    return absl::InvalidArgumentError("options.gripper_dwell_s must be >= 0");
  if (!(options.speed_scale > 0.0 && options.speed_scale <= 1.0)) {
    return absl::InvalidArgumentError("options.speed_scale must be in (0, 1]");
  }
  if (options.max_motion_candidates < 0)
    return absl::InvalidArgumentError("options.max_motion_candidates must be >= 0");
  if (!(options.support_clearance_m >= 0.0 && options.support_clearance_m <= 0.05)) {
    return absl::InvalidArgumentError("options.support_clearance_m must be in [0, 0.05]");
  }
  if (!std::isfinite(options.joint_carry_max_speed_mps) ||
      !std::isfinite(options.joint_carry_max_accel_mps2)) {
    return absl::InvalidArgumentError(
        "options.joint_carry_max_speed_mps and joint_carry_max_accel_mps2 must be finite");
  }
  if (!(options.stagger_distance_m >= 0.0))
    return absl::InvalidArgumentError("options.stagger_distance_m must be >= 0");
  if (!(options.relay.grid_step_m >= 0.002) || !(options.relay.clearance_m >= 0.0) ||
      options.relay.max_ik_candidates < 1 || options.relay.max_verify_failures < 1) {
    return absl::InvalidArgumentError(
        "options.relay: grid_step_m >= 0.002, clearance_m >= 0, max_ik_candidates >= 1, "
        "max_verify_failures >= 1");
  }
  auto planner = std::unique_ptr<RoundPlanner>(new RoundPlanner(cell, options));
  JointLimits limits;
  limits.lower.resize(cell->total_dof());
  limits.upper.resize(cell->total_dof());
  planner->max_velocity_.resize(cell->total_dof());
  int offset = 0;
  for (const cell::CellArm& arm : cell->arms()) {
    const int dof = arm.robot->dof();
    limits.lower.segment(offset, dof) = arm.robot->lower_limits();
    limits.upper.segment(offset, dof) = arm.robot->upper_limits();
    planner->max_velocity_.segment(offset, dof) = options.speed_scale * arm.robot->max_velocities();
    Eigen::VectorXd park = arm.home_joints;
    auto it = options.park_joints.find(arm.name);
    if (it != options.park_joints.end()) park = it->second;
    if (absl::Status status = arm.robot->ValidateJointPositions(park); !status.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("options.park_joints[", arm.name, "]: ", status.message()));
    }
    // Every round ends there: a park outside the envelope would make every trajectory refused.
    if (const Eigen::Vector3d tip = arm.ToolPoseInWorld(park).translation();
        !cell::ToolTipInsideEnvelope(cell->config(), tip)) {
      return absl::InvalidArgumentError(absl::StrCat("options.park_joints[", arm.name,
                                                     "]: tool tip outside the cell's safety envelope: ",
                                                     cell::DescribeEnvelopeViolation(cell->config(), tip)));
    }
    planner->park_.push_back(park);
    offset += dof;
  }
  for (const auto& [name, joints] : options.park_joints) {
    if (!cell->FindArm(name).ok()) {
      return absl::InvalidArgumentError(absl::StrCat("options.park_joints: unknown arm \"", name, "\""));
    }
  }
  absl::StatusOr<std::unique_ptr<JointSpacePlanner>> joint_planner =
      JointSpacePlanner::Create(limits, options.joint);
  if (!joint_planner.ok()) return joint_planner.status();
  planner->joint_planner_ = *std::move(joint_planner);
  return planner;
}

namespace {

// The transport of a joint carry (joint_carry.h): from the two arms' pick hovers (where `builder` stands),
// both tools on the object's rigid move to `first`'s place hover, checked densely as one motion; returns each
// arm's straight descent from there to its release (first, second).
absl::StatusOr<std::vector<std::vector<Eigen::VectorXd>>> JointCarry(
    const cell::CellModel& cell, MotionBuilder& builder, const ActiveArm& first, const ActiveArm& second,
    const PhaseWorld& world, double max_tool_speed_mps, double max_tool_accel_mps2) {
  const cell::CellArm& arm_first = cell.arms()[first.arm];
  const cell::CellArm& arm_second = cell.arms()[second.arm];
  auto unreachable = [&](const absl::Status& status, const ActiveArm& a, ActionPhase phase) {
    MotionFailure failure;
    failure.subtask_id = a.action->subtask_id;
    failure.arm = cell.arms()[a.arm].name;
    failure.phase = phase;
    failure.against = Obstruction::kUnreachable;
    return WithMotionFailure(status, failure);
  };
  absl::StatusOr<std::array<std::vector<Eigen::VectorXd>, 2>> carry =
      RigidCarryPath(arm_first, builder.q().segment(builder.offset(first.arm), builder.dof(first.arm)),
                     arm_second, builder.q().segment(builder.offset(second.arm), builder.dof(second.arm)),
                     arm_first.ToolPoseInWorld(first.kinematics->q_preplace));
  if (!carry.ok()) {
    const ActiveArm& failed =
        absl::StrContains(carry.status().message(), arm_second.name + " (") ? second : first;
    return unreachable(carry.status(), failed, ActionPhase::kPlaceHover);
  }
  if (absl::Status s = builder.Straight({{first.arm, &(*carry)[0]}, {second.arm, &(*carry)[1]}}, false, world,
                                        "joint carry", false, max_tool_speed_mps, max_tool_accel_mps2);
      !s.ok()) {
    return s;
  }
  std::vector<std::vector<Eigen::VectorXd>> descents;
  for (const ActiveArm* a : {&first, &second}) {
    const cell::CellArm& arm = cell.arms()[a->arm];
    absl::StatusOr<std::vector<Eigen::VectorXd>> descent =
        StraightLinePath(arm, builder.q().segment(builder.offset(a->arm), builder.dof(a->arm)),
                         arm.ToolPoseInWorld(a->kinematics->place_descent.back()));
    if (!descent.ok()) return unreachable(descent.status(), *a, ActionPhase::kPlaceDescent);
    descents.push_back(*std::move(descent));
  }
  return descents;
}

// The motion of one assignment, given solved kinematics.
absl::StatusOr<DualArmTrajectory> BuildMotion(
    const cell::CellModel& cell, const JointSpacePlanner& joint_planner, const RoundPlannerOptions& options,
    const std::vector<Eigen::VectorXd>& park, const Eigen::VectorXd& max_velocity,
    const Eigen::VectorXd& start, const std::vector<bool>& available, const std::vector<ActiveArm>& active,
    const std::vector<robot::BoxObstacle>& scene_boxes, bool synchronized) {
  MotionBuilder builder(cell, joint_planner, scene_boxes, start, available, max_velocity,
                        options.gripper_dwell_s);
  std::map<std::string, std::string> subtask_by_arm;
  for (const ActiveArm& a : active) subtask_by_arm[cell.arms()[a.arm].name] = a.action->subtask_id;
  builder.SetActing(std::move(subtask_by_arm));

  const int num_arms = static_cast<int>(cell.arms().size());
  std::vector<bool> has_action(num_arms, false);
  for (const ActiveArm& a : active) has_action[a.arm] = true;
  // A group's two members picking one object carry it as one rigid body (joint_carry.h), with what rides on
  // it: those boxes are no obstacles from the grasp on.
  const bool joint_carry =
      synchronized && active.size() == 2 && PicksSameObject(*active[0].action, *active[1].action);
  const std::set<std::string> riders =
      joint_carry ? cell::RidingOn(scene_boxes, active[0].action->pick_object_id) : std::set<std::string>();
  const double carry_speed = joint_carry ? options.joint_carry_max_speed_mps : 0.0;
  const double carry_accel = joint_carry ? options.joint_carry_max_accel_mps2 : 0.0;

  // Phase 1: every active arm to its pick hover (one that picks second: to park), every idle available arm
  // to park.
  const ActiveArm* second_picker = nullptr;
  for (const ActiveArm& a : active) {
    if (a.picks_second) second_picker = &a;
  }
  Eigen::VectorXd goal = builder.q();
  for (int k = 0; k < num_arms; ++k) {
    if (available[k] && !has_action[k]) goal.segment(builder.offset(k), builder.dof(k)) = park[k];
  }
  for (const ActiveArm& a : active) {
    goal.segment(builder.offset(a.arm), builder.dof(a.arm)) =
        &a == second_picker ? park[a.arm] : a.kinematics->q_prepick;
  }
  PhaseWorld world;
  builder.BeginPhase(ActionPhase::kPickHover);
  if (absl::Status s = builder.MoveTo(goal, world, "move to pick hover"); !s.ok()) return s;

  // Phase 2: picks side by side, or one after the other (the first picker then holds at its place hover).
  std::map<int, robot::HeldObject> attached;
  auto pick = [&](const std::vector<const ActiveArm*>& wave) -> absl::Status {
    std::vector<std::pair<int, const std::vector<Eigen::VectorXd>*>> descents;
    for (const ActiveArm* a : wave) {
      world.excluded.insert(a->action->pick_object_id);
      descents.emplace_back(a->arm, &a->kinematics->pick_descent);
    }
    builder.BeginPhase(ActionPhase::kPickDescent);
    if (absl::Status s = builder.Straight(descents, false, world, "pick descent", synchronized); !s.ok())
      return s;
    builder.BeginPhase(ActionPhase::kGrasp);
    builder.Gripper(wave, GripperAction::kGrasp);
    world.excluded.insert(riders.begin(), riders.end());
    for (const ActiveArm* a : wave) {
      attached[a->arm] =
          AttachedObject(cell.arms()[a->arm], *a, a->kinematics->pick_descent.back(), scene_boxes);
      world.held[cell.arms()[a->arm].name] =
          robot::RaisedBottom(attached[a->arm], options.support_clearance_m);
    }
    absl::StatusOr<std::set<std::string>> touched = builder.TouchedBoxes(builder.q(), world, wave);
    if (!touched.ok()) return touched.status();
    world.touching = *std::move(touched);
    builder.BeginPhase(ActionPhase::kPickAscent);
    if (absl::Status s =
            builder.Straight(descents, true, world, "pick ascent", synchronized, carry_speed, carry_accel);
        !s.ok())
      return s;
    world.touching.clear();
    for (const ActiveArm* a : wave) world.held[cell.arms()[a->arm].name] = attached[a->arm];
    return absl::OkStatus();
  };
  std::vector<const ActiveArm*> first_pickers;
  for (const ActiveArm& a : active) {
    if (&a != second_picker) first_pickers.push_back(&a);
  }
  if (absl::Status s = pick(first_pickers); !s.ok()) return s;
  if (second_picker != nullptr) {
    Eigen::VectorXd next = builder.q();
    for (const ActiveArm* a : first_pickers)
      next.segment(builder.offset(a->arm), builder.dof(a->arm)) = a->kinematics->q_preplace;
    next.segment(builder.offset(second_picker->arm), builder.dof(second_picker->arm)) =
        second_picker->kinematics->q_prepick;
    builder.BeginPhase(ActionPhase::kSecondPick);
    if (absl::Status s = builder.MoveTo(next, world, "move to the second pick"); !s.ok()) return s;
    if (absl::Status s = pick({second_picker}); !s.ok()) return s;
  }

  const ActiveArm* waiting = nullptr;
  for (const ActiveArm& a : active) {
    if (a.waits) waiting = &a;
  }
  // Phase 3: places. A waiting arm holds its pick hover until the other arm has released and ascended.
  std::vector<const ActiveArm*> first_wave;
  for (const ActiveArm& a : active) {
    if (&a != waiting) first_wave.push_back(&a);
  }
  auto place = [&](const std::vector<const ActiveArm*>& wave,
                   const std::vector<int>& park_arms) -> absl::Status {
    Eigen::VectorXd target = builder.q();
    for (const ActiveArm* a : wave)
      target.segment(builder.offset(a->arm), builder.dof(a->arm)) = a->kinematics->q_preplace;
    for (int k : park_arms) target.segment(builder.offset(k), builder.dof(k)) = park[k];
    builder.BeginPhase(ActionPhase::kPlaceHover);
    // A joint carry: both tools follow the object's rigid move to the place hovers, then straight down
    // from where that move ends (its IK branch may differ from the solved hover's).
    std::map<int, std::vector<Eigen::VectorXd>> carried_descents;
    if (joint_carry && wave.size() == 2) {
      absl::StatusOr<std::vector<std::vector<Eigen::VectorXd>>> descents =
          JointCarry(cell, builder, *wave[0], *wave[1], world, carry_speed, carry_accel);
      if (!descents.ok()) return descents.status();
      for (size_t i = 0; i < wave.size(); ++i) carried_descents[wave[i]->arm] = std::move((*descents)[i]);
    } else if (absl::Status s = builder.MoveTo(target, world, "move to place hover"); !s.ok()) {
      return s;
    }
    std::vector<std::pair<int, const std::vector<Eigen::VectorXd>*>> paths;
    for (const ActiveArm* a : wave) {
      world.held[cell.arms()[a->arm].name] =
          robot::RaisedBottom(attached[a->arm], options.support_clearance_m);
      world.excluded.insert(a->action->place_target_id);
      auto carried = carried_descents.find(a->arm);
      paths.emplace_back(
          a->arm, carried != carried_descents.end() ? &carried->second : &a->kinematics->place_descent);
      // The object this arm puts its own on was placed this round: ignore it like the scene target.
      world.placed.erase(std::remove_if(world.placed.begin(), world.placed.end(),
                                        [&](const robot::BoxObstacle& box) {
                                          return box.name == a->action->place_target_id;
                                        }),
                         world.placed.end());
    }
    Eigen::VectorXd release = builder.q();
    for (const auto& [arm, path] : paths)
      release.segment(builder.offset(arm), builder.dof(arm)) = path->back();
    absl::StatusOr<std::set<std::string>> touched = builder.TouchedBoxes(release, world, wave);
    if (!touched.ok()) return touched.status();
    world.touching = *std::move(touched);
    builder.BeginPhase(ActionPhase::kPlaceDescent);
    if (absl::Status s =
            builder.Straight(paths, false, world, "place descent", synchronized, carry_speed, carry_accel);
        !s.ok())
      return s;
    world.touching.clear();
    builder.BeginPhase(ActionPhase::kRelease);
    builder.Gripper(wave, GripperAction::kRelease);
    for (const ActiveArm* a : wave) world.held.erase(cell.arms()[a->arm].name);
    builder.BeginPhase(ActionPhase::kPlaceAscent);
    if (absl::Status s = builder.Straight(paths, true, world, "place ascent", synchronized); !s.ok())
      return s;
    for (const ActiveArm* a : wave) {
      world.placed.push_back(PlacedBox(
          *a->action,
          cell.arms()[a->arm].ToolPoseInWorld(release.segment(builder.offset(a->arm), builder.dof(a->arm))),
          attached[a->arm]));
    }
    return absl::OkStatus();
  };
  std::vector<int> out_of_the_way;
  if (waiting != nullptr && waiting->waits_at_park) out_of_the_way.push_back(waiting->arm);
  if (absl::Status s = place(first_wave, out_of_the_way); !s.ok()) return s;
  if (waiting != nullptr) {
    std::vector<int> clear;
    for (const ActiveArm* a : first_wave) clear.push_back(a->arm);
    if (waiting->staggered) {
      Eigen::VectorXd parked = builder.q();
      for (int k : clear) parked.segment(builder.offset(k), builder.dof(k)) = park[k];
      builder.BeginPhase(ActionPhase::kPark);
      if (absl::Status s = builder.MoveTo(parked, world, "park before the staggered place"); !s.ok())
        return s;
    }
    if (absl::Status s = place({waiting}, clear); !s.ok()) return s;
  }

  // Phase 4: park.
  if (options.return_to_park) {
    Eigen::VectorXd parked = builder.q();
    for (int k = 0; k < num_arms; ++k) {
      if (available[k]) parked.segment(builder.offset(k), builder.dof(k)) = park[k];
    }
    builder.BeginPhase(ActionPhase::kPark);
    if (absl::Status s = builder.MoveTo(parked, world, "move to park"); !s.ok()) return s;
  }
  return builder.Take();
}

}  // namespace

namespace {

// Concatenated start state and availability, in cell order.
void StartState(const cell::CellModel& cell, const std::vector<const ArmJointState*>& ordered,
                Eigen::VectorXd* start, std::vector<bool>* available, std::vector<int>* offsets) {
  start->resize(cell.total_dof());
  int offset = 0;
  for (size_t k = 0; k < ordered.size(); ++k) {
    const int dof = cell.arms()[k].robot->dof();
    start->segment(offset, dof) = ordered[k]->joints_rad;
    available->push_back(ordered[k]->available);
    offsets->push_back(offset);
    offset += dof;
  }
}

int ArmIndex(const cell::CellModel& cell, const std::string& name) {
  for (size_t k = 0; k < cell.arms().size(); ++k) {
    if (cell.arms()[k].name == name) return static_cast<int>(k);
  }
  return -1;
}

}  // namespace

namespace {

// Resolves a round's actions to arms and solved kinematics, then builds its motion.
absl::StatusOr<DualArmTrajectory> MotionForRound(
    const cell::CellModel& cell, const JointSpacePlanner& joint_planner, const RoundPlannerOptions& options,
    const std::vector<Eigen::VectorXd>& park, const Eigen::VectorXd& max_velocity,
    const Eigen::VectorXd& start, const std::vector<bool>& available, const ScheduledRound& round,
    const std::vector<PickPlaceAction>& actions, const KinematicsLookup& kinematics_of,
    const std::vector<robot::BoxObstacle>& scene_boxes) {
  if (round.actions.empty() || round.actions.size() > cell.arms().size()) {
    return absl::InvalidArgumentError("round.actions: expected one action per arm at most, and at least one");
  }
  std::vector<ActiveArm> active;
  std::set<int> used;
  for (size_t i = 0; i < round.actions.size(); ++i) {
    const ScheduledAction& scheduled = round.actions[i];
    const int k = ArmIndex(cell, scheduled.arm);
    if (k < 0 || !available[k] || !used.insert(k).second) {
      return absl::InvalidArgumentError(absl::StrCat("round.actions[", i, "].arm: \"", scheduled.arm,
                                                     "\" is unknown, unavailable or used twice"));
    }
    auto action = std::find_if(actions.begin(), actions.end(), [&](const PickPlaceAction& a) {
      return a.subtask_id == scheduled.subtask_id;
    });
    if (action == actions.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat("round.actions[", i, "].subtask_id: no action for \"", scheduled.subtask_id, "\""));
    }
    absl::StatusOr<const ArmKinematics*> kinematics = kinematics_of(k, *action);
    if (!kinematics.ok()) return kinematics.status();
    active.push_back(ActiveArm{k, &*action, *kinematics,
                               !scheduled.place_after_subtask_id.empty() || scheduled.staggered,
                               scheduled.staggered && scheduled.place_after_subtask_id.empty(),
                               scheduled.waits_at_park, scheduled.picks_second});
  }
  return BuildMotion(cell, joint_planner, options, park, max_velocity, start, available, active, scene_boxes,
                     round.simultaneous());
}

}  // namespace

absl::StatusOr<DualArmTrajectory> RoundPlanner::PlanAssignment(
    const ScheduledRound& round, const std::vector<PickPlaceAction>& actions,
    const std::vector<ArmJointState>& arms, const std::vector<robot::BoxObstacle>& scene_boxes) const {
  absl::StatusOr<std::vector<const ArmJointState*>> ordered = OrderArms(*cell_, arms);
  if (!ordered.ok()) return ordered.status();
  Eigen::VectorXd start;
  std::vector<bool> available;
  std::vector<int> offsets;
  StartState(*cell_, *ordered, &start, &available, &offsets);
  absl::StatusOr<IkAcceptor> acceptor = IkAcceptor::Create(*cell_);
  if (!acceptor.ok()) return acceptor.status();
  PickAcceptors pick_acceptors(*cell_, scene_boxes, *acceptor);
  std::vector<std::unique_ptr<ArmKinematics>> solved;
  KinematicsLookup solve = [&](int k, const PickPlaceAction& action) -> absl::StatusOr<const ArmKinematics*> {
    absl::StatusOr<ArmFilters> filters = pick_acceptors.For(action, start, offsets[k]);
    if (!filters.ok()) return filters.status();
    absl::StatusOr<ArmKinematics> result =
        SolveAction(cell_->arms()[k], action, start.segment(offsets[k], cell_->arms()[k].robot->dof()),
                    *filters, options_);
    if (!result.ok()) return result.status();
    solved.push_back(std::make_unique<ArmKinematics>(*std::move(result)));
    return solved.back().get();
  };
  return MotionForRound(*cell_, *joint_planner_, options_, park_, max_velocity_, start, available, round,
                        actions, solve, scene_boxes);
}

absl::StatusOr<RoundPlan> RoundPlanner::PlanWithout(const RoundRequest& request,
                                                    std::vector<UnplannableSubtask> unplannable) const {
  std::set<std::string> removed;
  for (const UnplannableSubtask& u : unplannable) removed.insert(u.subtask_id);
  const RoundRequest rest = WithoutSubtasksAndDependents(request, removed);
  absl::StatusOr<std::vector<std::string>> ready = ReadySet(rest.subtasks, rest.done);
  if (!ready.ok()) return ready.status();
  RoundPlan plan;  // Nothing else is ready: no action, no motion.
  if (!ready->empty()) {
    absl::StatusOr<RoundPlan> planned = PlanRound(rest);
    if (!planned.ok()) return planned.status();
    plan = *std::move(planned);
  }
  unplannable.insert(unplannable.end(), plan.unplannable.begin(), plan.unplannable.end());
  plan.unplannable = std::move(unplannable);
  return plan;
}

namespace {

// A round request checked against the cell (round_planner.h's INVALID_ARGUMENT and FAILED_PRECONDITION
// cases), with what every stage reads.
struct CheckedRequest {
  Eigen::VectorXd start;                        // The cell state, in cell order.
  std::vector<bool> available;                  // Per cell arm.
  std::vector<int> offsets;                     // Per cell arm, into `start`.
  std::vector<int> available_arms;              // Cell indices of the arms that may move (one or two).
  std::vector<std::string> ready;               // The ready subtasks.
  std::map<std::string, std::string> group_of;  // Simultaneity group by subtask id.
  std::map<std::string, const PickPlaceAction*> action_of;  // The request's actions by subtask id.
};

absl::StatusOr<CheckedRequest> CheckRequest(const cell::CellModel& cell, const RoundPlannerOptions& options,
                                            const RoundRequest& request) {
  absl::StatusOr<std::vector<const ArmJointState*>> ordered = OrderArms(cell, request.arms);
  if (!ordered.ok()) return ordered.status();
  CheckedRequest checked;
  Eigen::VectorXd& start = checked.start;
  std::vector<bool>& available = checked.available;
  std::vector<int>& offsets = checked.offsets;
  StartState(cell, *ordered, &start, &available, &offsets);
  std::vector<int>& available_arms = checked.available_arms;
  for (size_t k = 0; k < available.size(); ++k) {
    if (available[k]) available_arms.push_back(static_cast<int>(k));
  }
  if (available_arms.empty()) return absl::FailedPreconditionError("no arm is available");
  if (available_arms.size() > 2)
    return absl::InvalidArgumentError("arms: at most two available arms are scheduled");
  // Every planned state keeps both tool tips inside the envelope, so from outside nothing is plannable (and
  // the arm gateway would refuse the first waypoint): say so instead of "cannot reach".
  for (size_t k = 0; k < cell.arms().size(); ++k) {
    const cell::CellArm& arm = cell.arms()[k];
    const Eigen::Vector3d tip =
        arm.ToolPoseInWorld(start.segment(offsets[k], arm.robot->dof())).translation();
    if (!cell::ToolTipInsideEnvelope(cell.config(), tip)) {
      return absl::FailedPreconditionError(absl::StrCat(
          "arm ", arm.name, ": the tool tip is outside the cell's safety envelope at the current joints (",
          cell::DescribeEnvelopeViolation(cell.config(), tip), "); move it back inside first"));
    }
  }

  absl::StatusOr<std::vector<std::string>> ready = ReadySet(request.subtasks, request.done);
  if (!ready.ok()) return ready.status();
  checked.ready = *std::move(ready);
  std::map<std::string, std::string>& group_of = checked.group_of;
  for (const domain::Subtask& subtask : request.subtasks) {
    if (!subtask.simultaneity_group.empty()) group_of[subtask.id] = subtask.simultaneity_group;
  }
  // A remaining group needs both arms at once: say so before anything else could fail on the missing arm.
  const std::set<std::string> done_ids(request.done.begin(), request.done.end());
  for (const auto& [group, members] : domain::SimultaneityGroups(request.subtasks)) {
    if (done_ids.count(members[0]) > 0) continue;
    const std::string which =
        absl::StrCat("simultaneity group \"", group, "\" (", absl::StrJoin(members, ", "), ")");
    // Typed, so that the caller charges the group's members and nothing else (PlanRoundFailure).
    GroupMotionFailure unallocatable;
    unallocatable.group = group;
    unallocatable.assignment = members;
    unallocatable.phase = "allocation";
    unallocatable.against = "needs two arms";
    if (available_arms.size() < 2) {
      unallocatable.arm = cell.arms()[available_arms[0]].name;
      unallocatable.detail = "one arm is available";
      return WithGroupMotionFailure(
          absl::FailedPreconditionError(
              absl::StrCat(which, " needs two arms; only \"", unallocatable.arm, "\" is available")),
          unallocatable);
    }
    if (options.scheduler.mode == AllocationMode::kSequential) {
      unallocatable.detail = "allocation mode sequential";
      return WithGroupMotionFailure(
          absl::FailedPreconditionError(absl::StrCat(
              "allocation mode sequential runs one arm at a time, but ", which, " needs two arms at once")),
          unallocatable);
    }
  }
  const std::set<std::string> done(request.done.begin(), request.done.end());
  std::map<std::string, const PickPlaceAction*>& action_of = checked.action_of;
  for (size_t i = 0; i < request.actions.size(); ++i) {
    const PickPlaceAction& action = request.actions[i];
    const bool known = std::any_of(request.subtasks.begin(), request.subtasks.end(),
                                   [&](const domain::Subtask& s) { return s.id == action.subtask_id; });
    if (!known || done.count(action.subtask_id) > 0) {
      return absl::InvalidArgumentError(absl::StrCat("actions[", i, "].subtask_id: \"", action.subtask_id,
                                                     "\" is not a remaining subtask"));
    }
    if (!action_of.emplace(action.subtask_id, &action).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("actions[", i, "].subtask_id: duplicate \"", action.subtask_id, "\""));
    }
    if (!action.pick_position_m.allFinite() || !action.place_position_m.allFinite() ||
        !std::isfinite(action.pick_yaw_rad) || !std::isfinite(action.place_yaw_rad) ||
        !(action.held_size_m.array() > 0.0).all()) {
      return absl::InvalidArgumentError(
          absl::StrCat("actions[", i, "]: non-finite pose or non-positive held_size_m"));
    }
  }
  for (const std::string& id : checked.ready) {
    if (action_of.count(id) == 0) {
      return absl::InvalidArgumentError(absl::StrCat("actions: ready subtask \"", id, "\" has no action"));
    }
  }
  return checked;
}

// A faulted arm holds where it stopped, and the object it dropped may rest against it: the scene boxes
// touching an unavailable arm at the start, by name, with the names of the arms they touch. That contact is
// no collision (or no plan could start); the working arm must still avoid those boxes.
absl::StatusOr<std::map<std::string, std::vector<std::string>>> BoxesAgainstFrozenArms(
    const cell::CellModel& cell, const CheckedRequest& checked,
    const std::vector<robot::BoxObstacle>& scene_boxes) {
  std::map<std::string, std::vector<std::string>> against_frozen;
  if (checked.available_arms.size() == cell.arms().size() || scene_boxes.empty()) return against_frozen;
  robot::CollisionCheckerOptions contact_only;
  contact_only.check_self = false;
  contact_only.check_arm_arm = false;
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> contact =
      cell.MakeCollisionChecker(scene_boxes, {}, contact_only);
  if (!contact.ok()) return contact.status();
  absl::StatusOr<robot::CollisionReport> report = (*contact)->Check(checked.start, true);
  if (!report.ok()) return report.status();
  for (size_t k = 0; k < cell.arms().size(); ++k) {
    if (checked.available[k]) continue;
    const std::string& arm = cell.arms()[k].name;
    const std::string prefix = absl::StrCat(arm, "/");
    std::set<std::string> touched;
    for (const robot::CollisionContact& c : report->contacts) {
      if (absl::StartsWith(c.body_a, prefix)) touched.insert(c.body_b);
      if (absl::StartsWith(c.body_b, prefix)) touched.insert(c.body_a);
    }
    for (const std::string& box : touched) against_frozen[box].push_back(arm);
  }
  return against_frozen;
}

// The relay stage: a subtask (ready, or a pipelining candidate) that no arm does end to end gets a handoff
// when one arm reaches its pick and the other its place (ReachTable::TryRelay). Returns the ready subtasks
// with neither, each with its reason; a simultaneity group's member that no arm reaches fails the round (a
// member is never handed over).
absl::StatusOr<std::vector<UnplannableSubtask>> PlanRelays(const cell::CellModel& cell,
                                                           const CheckedRequest& checked, ReachTable& reach) {
  const std::vector<int>& available_arms = checked.available_arms;
  // Ready subtasks first (one without any plan fails the round), then pipelining candidates (their relay leg
  // may run as the waiting half of a pipelined pair, e.g. the next block of a stack on the far side).
  const std::set<std::string> ready_ids(checked.ready.begin(), checked.ready.end());
  std::vector<std::string> relay_candidates = checked.ready;
  for (const auto& [id, action] : checked.action_of) {
    if (ready_ids.count(id) == 0) relay_candidates.push_back(id);
  }
  std::vector<UnplannableSubtask> unplannable;
  for (const std::string& id : relay_candidates) {
    std::vector<std::string> why;
    for (int k : available_arms) {
      const absl::StatusOr<ArmKinematics>& solved = reach.Of(id, k);
      if (solved.ok()) break;
      why.push_back(std::string(solved.status().message()));
    }
    if (why.size() != available_arms.size()) continue;
    if (checked.group_of.count(id) > 0) {
      if (ready_ids.count(id) == 0) continue;  // Look-ahead only; planned once ready.
      // A member is never handed over: the group's round cannot run.
      GroupMotionFailure failure;
      failure.group = checked.group_of.at(id);
      for (const auto& [other, group] : checked.group_of) {
        if (group == failure.group) failure.assignment.push_back(other);
      }
      const std::optional<MotionFailure> typed =
          MotionFailureFromStatus(reach.Of(id, available_arms.front()).status());
      failure.phase = std::string(PhaseName(typed.has_value() ? typed->phase : ActionPhase::kUnknown));
      std::vector<std::string> arms;
      for (int k : available_arms) arms.push_back(cell.arms()[k].name);
      failure.arm = absl::StrJoin(arms, "+");
      failure.against = "unreachable";
      failure.detail =
          absl::StrCat("subtask \"", id, "\" is reachable by no arm: ", absl::StrJoin(why, "; "));
      return GroupMotionError(failure);
    }
    const std::string no_relay = available_arms.size() == 2 ? reach.TryRelay(id, -1, false) : std::string();
    if (available_arms.size() == 2 && no_relay.empty()) continue;
    if (ready_ids.count(id) == 0) continue;  // A candidate without a plan: look-ahead only (below).
    unplannable.push_back({id,
                           absl::StrCat("ready subtask \"", id, "\" is unreachable: ",
                                        absl::StrJoin(why, "; "), no_relay.empty() ? "" : "; ", no_relay),
                           std::nullopt});
  }
  return unplannable;
}

// The scheduler's view of the request: every subtask of the DAG with its positions and, per available arm,
// whether it is reachable (end to end, or pick and place by a relay). A subtask not grounded yet, or a
// pipelining candidate no arm does from here, counts for the look-ahead at the workspace centre and is added
// to `look_ahead_only` (never paired this round). pair_feasible is left for the caller.
SchedulingProblem SchedulingProblemFor(const cell::CellModel& cell, const RoundRequest& request,
                                       const CheckedRequest& checked, const ReachTable& reach,
                                       std::set<std::string>* look_ahead_only) {
  SchedulingProblem problem;
  for (int k : checked.available_arms) {
    const cell::CellArm& arm = cell.arms()[k];
    problem.arms.push_back(SchedulingArm{
        arm.name,
        arm.ToolPoseInWorld(checked.start.segment(checked.offsets[k], arm.robot->dof())).translation(),
        arm.base_in_world.translation()});
  }
  const cell::WorkspaceConfig& workspace = cell.config().workspace;
  const Eigen::Vector3d centre(0.5 * (workspace.x_min_m + workspace.x_max_m),
                               0.5 * (workspace.y_min_m + workspace.y_max_m), 0.05);
  const size_t num_arms = checked.available_arms.size();
  for (const domain::Subtask& subtask : request.subtasks) {
    SchedulingTask task;
    task.id = subtask.id;
    task.predecessors = subtask.predecessors;
    task.simultaneity_group = subtask.simultaneity_group;
    auto it = checked.action_of.find(subtask.id);
    if (it == checked.action_of.end()) {
      // Not grounded yet: counts for the look-ahead at the workspace centre; never paired this round.
      task.pick_position_m = centre;
      task.place_position_m = centre;
      task.reachable_by_arm.assign(num_arms, true);
    } else {
      task.pick_position_m = it->second->pick_position_m;
      task.place_position_m = it->second->place_position_m;
      for (int k : checked.available_arms) task.reachable_by_arm.push_back(reach.Reaches(subtask.id, k));
      if (reach.HasRelay(subtask.id)) {
        const int giver = reach.RelayGiverSlot(subtask.id);
        task.pick_reachable_by_arm = {giver == 0, giver == 1};
        task.place_reachable_by_arm = {giver == 1, giver == 0};
        task.relay_position_m = reach.RelayAction(subtask.id).place_position_m;
      } else if (std::none_of(task.reachable_by_arm.begin(), task.reachable_by_arm.end(),
                              [](bool b) { return b; })) {
        // A pipelining candidate no arm can do from here: look-ahead only (as if not grounded), so it does
        // not fail the round; it is planned (relay included) once it is ready.
        look_ahead_only->insert(subtask.id);
        task.pick_position_m = centre;
        task.place_position_m = centre;
        task.reachable_by_arm.assign(num_arms, true);
      }
    }
    problem.tasks.push_back(std::move(task));
  }
  problem.done = request.done;
  return problem;
}

// The request with the places of every joint carry (a group whose two members pick one object) made one
// rigid move of that object (joint_carry.h), so that the relative tool transform at the releases is the one
// at the grasps.
absl::StatusOr<RoundRequest> WithRigidJointCarries(const RoundRequest& request) {
  RoundRequest rigid = request;
  for (const auto& [group, members] : domain::SimultaneityGroups(request.subtasks)) {
    std::vector<PickPlaceAction*> carried;
    for (PickPlaceAction& action : rigid.actions) {
      if (std::find(members.begin(), members.end(), action.subtask_id) != members.end()) {
        carried.push_back(&action);
      }
    }
    if (carried.size() != 2 || !PicksSameObject(*carried[0], *carried[1])) continue;
    if (absl::Status status = MakePlacesRigid(*carried[0], *carried[1]); !status.ok()) return status;
  }
  return rigid;
}

}  // namespace

// The stages: check the request, the reach table (every action on every arm), relays for what no arm does
// end to end, the scheduling problem with the pair sequencer as its pair check, then the candidate loop.
absl::StatusOr<RoundPlan> RoundPlanner::PlanRound(const RoundRequest& original) const {
  absl::StatusOr<RoundRequest> rigid = WithRigidJointCarries(original);
  if (!rigid.ok()) return rigid.status();
  absl::StatusOr<RoundPlan> plan = PlanRigidRound(original, *rigid);
  if (plan.ok()) return plan;
  // A joint carry that cannot run from the grasp yaws the reach table chose (its first reachable yaw: the
  // seeded IK of the carry may then run a wrist into its limit half way): a cup or a pair of fingers grasps a
  // handle as well half a turn round, so each member is tried turned by pi (one, the other, both). The first
  // failure stays the answer when none runs.
  const std::optional<GroupMotionFailure> failure = GroupMotionFailureFromStatus(plan.status());
  if (!failure.has_value() || failure->phase == "allocation") return plan;
  std::vector<std::string> members;
  for (const auto& [group, ids] : domain::SimultaneityGroups(rigid->subtasks)) {
    if (group == failure->group) members = ids;
  }
  std::vector<size_t> carried;
  for (size_t i = 0; i < rigid->actions.size(); ++i) {
    if (std::find(members.begin(), members.end(), rigid->actions[i].subtask_id) != members.end()) {
      carried.push_back(i);
    }
  }
  if (carried.size() != 2 || !PicksSameObject(rigid->actions[carried[0]], rigid->actions[carried[1]]))
    return plan;
  for (const std::vector<size_t>& turned_members :
       std::vector<std::vector<size_t>>{{carried[0]}, {carried[1]}, {carried[0], carried[1]}}) {
    RoundRequest turned = *rigid;
    for (size_t i : turned_members) {
      turned.actions[i].pick_yaw_rad = std::remainder(turned.actions[i].pick_yaw_rad + M_PI, 2.0 * M_PI);
      turned.actions[i].place_yaw_rad = std::remainder(turned.actions[i].place_yaw_rad + M_PI, 2.0 * M_PI);
    }
    absl::StatusOr<RoundPlan> other = PlanRigidRound(original, turned);
    if (other.ok()) return other;
  }
  return plan;
}

absl::StatusOr<RoundPlan> RoundPlanner::PlanRigidRound(const RoundRequest& original,
                                                       const RoundRequest& request) const {
  // Before every attempt (the half-turn retries too): a caller who has gone away gets no more planning.
  if (request.stop) {
    if (absl::Status stopped = request.stop(); !stopped.ok()) return stopped;
  }
  absl::StatusOr<CheckedRequest> checked = CheckRequest(*cell_, options_, request);
  if (!checked.ok()) return checked.status();

  // Boxes a frozen arm rests against are left out of that arm's checks only (robot::BoxObstacle::
  // touching_arms): every check of the working arm still has them.
  absl::StatusOr<std::map<std::string, std::vector<std::string>>> against_frozen =
      BoxesAgainstFrozenArms(*cell_, *checked, request.scene_boxes);
  if (!against_frozen.ok()) return against_frozen.status();
  std::vector<robot::BoxObstacle> scene_boxes = request.scene_boxes;
  for (robot::BoxObstacle& box : scene_boxes) {
    auto touching = against_frozen->find(box.name);
    if (touching != against_frozen->end()) box.touching_arms = touching->second;
  }

  absl::StatusOr<std::unique_ptr<ReachTable>> reach =
      ReachTable::Create(*cell_, options_, park_, checked->start, checked->offsets, checked->available_arms,
                         scene_boxes, checked->action_of);
  if (!reach.ok()) return reach.status();

  absl::StatusOr<std::vector<UnplannableSubtask>> unplannable = PlanRelays(*cell_, *checked, **reach);
  if (!unplannable.ok()) return unplannable.status();
  // A ready subtask no arm can do does not sink the round: it is reported with its own reason, and the round
  // is planned for what is left without it (and without what waits on it).
  if (!unplannable->empty()) return PlanWithout(request, *std::move(unplannable));

  std::set<std::string> look_ahead_only;
  SchedulingProblem problem = SchedulingProblemFor(*cell_, request, *checked, **reach, &look_ahead_only);
  absl::StatusOr<std::unique_ptr<PairSequencer>> sequencer = PairSequencer::Create(
      *cell_, **reach, park_, options_.stagger_distance_m, checked->group_of, std::move(look_ahead_only));
  if (!sequencer.ok()) return sequencer.status();
  problem.pair_feasible = [&sequencer = **sequencer](const PairAssignment& pair) {
    return sequencer.Feasible(pair);
  };

  const RoundMotionFn motion = [&](const ScheduledRound& round, const std::vector<PickPlaceAction>& actions,
                                   const KinematicsLookup& lookup) {
    return MotionForRound(*cell_, *joint_planner_, options_, park_, max_velocity_, checked->start,
                          checked->available, round, actions, lookup, scene_boxes);
  };
  CandidateLoop loop(*cell_, options_, **reach, **sequencer, problem, request.actions,
                     {checked->ready.begin(), checked->ready.end()}, motion, request.stop);
  absl::StatusOr<CandidateOutcome> outcome = loop.Run();
  if (!outcome.ok()) return outcome.status();
  if (outcome->unplannable.has_value()) return PlanWithout(request, {*std::move(outcome->unplannable)});
  for (const ScheduledAction& scheduled : outcome->plan.round.actions) {
    for (size_t i = 0; i < request.actions.size(); ++i) {
      const PickPlaceAction& planned = request.actions[i];
      const PickPlaceAction& asked = original.actions[i];
      if (planned.subtask_id == scheduled.subtask_id && (planned.place_position_m != asked.place_position_m ||
                                                         planned.place_yaw_rad != asked.place_yaw_rad)) {
        outcome->plan.planned_actions.emplace(planned.subtask_id, planned);
      }
    }
  }
  return std::move(outcome->plan);
}

}  // namespace exs2d::coordinator
