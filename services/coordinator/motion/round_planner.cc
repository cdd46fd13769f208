#include "services/coordinator/motion/round_planner.h"

#include <algorithm>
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
#include "services/coordinator/motion/group_motion_failure.h"
#include "services/coordinator/motion/ik_acceptor.h"
#include "services/coordinator/motion/motion_failure.h"
#include "services/coordinator/motion/path_validation.h"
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

// The first colliding body pair on the straight segment from -> to (sampled as SegmentIsCollisionFree
// does); nullopt when none.
std::optional<std::pair<std::string, std::string>> FirstContactPair(
    const robot::CellCollisionChecker& checker, const Eigen::VectorXd& from, const Eigen::VectorXd& to,
    double resolution_rad) {
  const double span = (to - from).cwiseAbs().maxCoeff();
  const int steps = std::max(1, static_cast<int>(std::ceil(span / resolution_rad)));
  for (int i = 0; i <= steps; ++i) {
    absl::StatusOr<robot::CollisionReport> report =
        checker.Check(from + (static_cast<double>(i) / steps) * (to - from), true);
    if (!report.ok() || !report->in_collision() || report->contacts.empty()) continue;
    return std::make_pair(report->contacts[0].body_a, report->contacts[0].body_b);
  }
  return std::nullopt;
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
  absl::Status Straight(const std::vector<std::pair<int, const std::vector<Eigen::VectorXd>*>>& paths,
                        bool reverse, const PhaseWorld& world, absl::string_view what,
                        bool time_scaled = false) {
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
    for (size_t i = 1; i < steps; ++i) {
      Eigen::VectorXd next = q_;
      for (const auto& [arm, path] : paths) next.segment(offsets_[arm], dof(arm)) = point(*path, i);
      if (!SegmentIsCollisionFree(**checker, q_, next, planner_.options().motion_resolution_rad)) {
        std::vector<std::string> arms;
        for (const auto& [arm, path] : paths) arms.push_back(cell_.arms()[arm].name);
        return Failed(absl::NotFoundError(absl::StrCat(
                          what, " of ", absl::StrJoin(arms, "+"), " is not collision-free: ",
                          FirstContacts(**checker, q_, next, planner_.options().motion_resolution_rad))),
                      FirstContactPair(**checker, q_, next, planner_.options().motion_resolution_rad), world,
                      Obstruction::kUnknown);
      }
      trajectory_.AppendWaypoint(next, max_velocity_);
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
    if (absl::Status s = builder.Straight(descents, true, world, "pick ascent", synchronized); !s.ok())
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
    if (absl::Status s = builder.MoveTo(target, world, "move to place hover"); !s.ok()) return s;
    std::vector<std::pair<int, const std::vector<Eigen::VectorXd>*>> paths;
    for (const ActiveArm* a : wave) {
      world.held[cell.arms()[a->arm].name] =
          robot::RaisedBottom(attached[a->arm], options.support_clearance_m);
      world.excluded.insert(a->action->place_target_id);
      paths.emplace_back(a->arm, &a->kinematics->place_descent);
      // The object this arm puts its own on was placed this round: ignore it like the scene target.
      world.placed.erase(std::remove_if(world.placed.begin(), world.placed.end(),
                                        [&](const robot::BoxObstacle& box) {
                                          return box.name == a->action->place_target_id;
                                        }),
                         world.placed.end());
    }
    Eigen::VectorXd release = builder.q();
    for (const ActiveArm* a : wave) {
      release.segment(builder.offset(a->arm), builder.dof(a->arm)) = a->kinematics->place_descent.back();
    }
    absl::StatusOr<std::set<std::string>> touched = builder.TouchedBoxes(release, world, wave);
    if (!touched.ok()) return touched.status();
    world.touching = *std::move(touched);
    builder.BeginPhase(ActionPhase::kPlaceDescent);
    if (absl::Status s = builder.Straight(paths, false, world, "place descent", synchronized); !s.ok())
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

std::string PairName(const ScheduledRound& round) {
  std::vector<std::string> parts;
  for (const ScheduledAction& action : round.actions)
    parts.push_back(absl::StrCat(action.subtask_id, "@", action.arm));
  return absl::StrJoin(parts, "+");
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

using KinematicsLookup =
    std::function<absl::StatusOr<const ArmKinematics*>(int arm, const PickPlaceAction& action)>;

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

namespace {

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

absl::StatusOr<RoundPlan> RoundPlanner::PlanRound(const RoundRequest& request) const {
  absl::StatusOr<std::vector<const ArmJointState*>> ordered = OrderArms(*cell_, request.arms);
  if (!ordered.ok()) return ordered.status();
  Eigen::VectorXd start;
  std::vector<bool> available;
  std::vector<int> offsets;
  StartState(*cell_, *ordered, &start, &available, &offsets);
  std::vector<int> available_arms;
  for (size_t k = 0; k < available.size(); ++k) {
    if (available[k]) available_arms.push_back(static_cast<int>(k));
  }
  if (available_arms.empty()) return absl::FailedPreconditionError("no arm is available");
  if (available_arms.size() > 2)
    return absl::InvalidArgumentError("arms: at most two available arms are scheduled");
  // Every planned state keeps both tool tips inside the envelope, so from outside nothing is plannable (and
  // the arm gateway would refuse the first waypoint): say so instead of "cannot reach".
  for (size_t k = 0; k < cell_->arms().size(); ++k) {
    const cell::CellArm& arm = cell_->arms()[k];
    const Eigen::Vector3d tip =
        arm.ToolPoseInWorld(start.segment(offsets[k], arm.robot->dof())).translation();
    if (!cell::ToolTipInsideEnvelope(cell_->config(), tip)) {
      return absl::FailedPreconditionError(absl::StrCat(
          "arm ", arm.name, ": the tool tip is outside the cell's safety envelope at the current joints (",
          cell::DescribeEnvelopeViolation(cell_->config(), tip), "); move it back inside first"));
    }
  }

  absl::StatusOr<std::vector<std::string>> ready = ReadySet(request.subtasks, request.done);
  if (!ready.ok()) return ready.status();
  std::map<std::string, std::string> group_of;  // Simultaneity group by subtask id.
  for (const domain::Subtask& subtask : request.subtasks) {
    if (!subtask.simultaneity_group.empty()) group_of[subtask.id] = subtask.simultaneity_group;
  }
  auto same_group = [&](const std::string& a, const std::string& b) {
    auto it_a = group_of.find(a);
    auto it_b = group_of.find(b);
    return it_a != group_of.end() && it_b != group_of.end() && it_a->second == it_b->second;
  };
  // The last reason a group's assignment was refused (pre-check or motion), for the typed failure.
  std::optional<GroupMotionFailure> group_failure;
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
      unallocatable.arm = cell_->arms()[available_arms[0]].name;
      unallocatable.detail = "one arm is available";
      return WithGroupMotionFailure(
          absl::FailedPreconditionError(
              absl::StrCat(which, " needs two arms; only \"", unallocatable.arm, "\" is available")),
          unallocatable);
    }
    if (options_.scheduler.mode == AllocationMode::kSequential) {
      unallocatable.detail = "allocation mode sequential";
      return WithGroupMotionFailure(
          absl::FailedPreconditionError(absl::StrCat(
              "allocation mode sequential runs one arm at a time, but ", which, " needs two arms at once")),
          unallocatable);
    }
  }
  const std::set<std::string> done(request.done.begin(), request.done.end());
  std::map<std::string, const PickPlaceAction*> action_of;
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
  for (const std::string& id : *ready) {
    if (action_of.count(id) == 0) {
      return absl::InvalidArgumentError(absl::StrCat("actions: ready subtask \"", id, "\" has no action"));
    }
  }

  // A faulted arm holds where it stopped, and the object it dropped may rest against it: boxes touching an
  // unavailable arm at the start are left out, or no plan could start. The working arm is still kept clear
  // of the frozen arm's links by the arm-arm check.
  std::set<std::string> against_frozen;
  if (available_arms.size() < cell_->arms().size() && !request.scene_boxes.empty()) {
    robot::CollisionCheckerOptions contact_only;
    contact_only.check_self = false;
    contact_only.check_arm_arm = false;
    absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> contact =
        cell_->MakeCollisionChecker(request.scene_boxes, {}, contact_only);
    if (!contact.ok()) return contact.status();
    absl::StatusOr<robot::CollisionReport> report = (*contact)->Check(start, true);
    if (!report.ok()) return report.status();
    for (size_t k = 0; k < cell_->arms().size(); ++k) {
      if (available[k]) continue;
      const std::string prefix = absl::StrCat(cell_->arms()[k].name, "/");
      for (const robot::CollisionContact& c : report->contacts) {
        if (absl::StartsWith(c.body_a, prefix)) against_frozen.insert(c.body_b);
        if (absl::StartsWith(c.body_b, prefix)) against_frozen.insert(c.body_a);
      }
    }
  }
  std::vector<robot::BoxObstacle> scene_boxes;
  for (const robot::BoxObstacle& box : request.scene_boxes) {
    if (against_frozen.count(box.name) == 0) scene_boxes.push_back(box);
  }

  // Kinematics of every action on every available arm.
  absl::StatusOr<IkAcceptor> acceptor = IkAcceptor::Create(*cell_);
  if (!acceptor.ok()) return acceptor.status();
  PickAcceptors pick_acceptors(*cell_, scene_boxes, *acceptor);
  std::map<std::pair<std::string, int>, absl::StatusOr<ArmKinematics>> kinematics;
  for (const auto& [id, action] : action_of) {
    for (int k : available_arms) {
      absl::StatusOr<ArmFilters> filters = pick_acceptors.For(*action, start, offsets[k]);
      if (!filters.ok()) return filters.status();
      kinematics.emplace(
          std::make_pair(id, k),
          SolveAction(cell_->arms()[k], *action, start.segment(offsets[k], cell_->arms()[k].robot->dof()),
                      *filters, options_));
    }
  }
  // Relays: a ready subtask that no arm does end to end, but whose pick one arm reaches and whose place the
  // other reaches, gets a relay leg (pick -> a free spot both arms reach) on the giver; see relay_point.h.
  std::map<std::string, PickPlaceAction> relay_action;  // By subtask: the relay leg (place = relay point).
  std::map<std::string, ArmKinematics> relay_kinematics;
  std::map<std::string, int> relay_giver_slot;  // By subtask: index into available_arms.
  // Ready subtasks first (one without any plan fails the round), then pipelining candidates (their relay leg
  // may run as the waiting half of a pipelined pair, e.g. the next block of a stack on the far side).
  const std::set<std::string> ready_ids(ready->begin(), ready->end());
  std::vector<std::string> relay_candidates = *ready;
  for (const auto& [id, action] : action_of) {
    if (ready_ids.count(id) == 0) relay_candidates.push_back(id);
  }
  // A handoff for `id` (see relay_point.h), registered in the relay maps; or why there is none. The arm at
  // `blocked_slot` (or -1) is treated as not reaching the pick (`blocked_pick`) or the place, whatever its IK
  // says: its motion there failed.
  auto try_relay = [&](const std::string& id, int blocked_slot, bool blocked_pick) -> std::string {
    std::vector<const PickPlaceAction*> others;
    for (const auto& [other_id, other] : action_of) {
      if (other_id != id) others.push_back(other);
    }
    absl::StatusOr<RelayLeg> leg =
        PlanRelayLeg(*cell_, options_, available_arms, start, offsets, *acceptor, pick_acceptors, scene_boxes,
                     *action_of.at(id), others, blocked_slot, blocked_pick);
    if (!leg.ok()) return std::string(leg.status().message());
    relay_action[id] = leg->action;
    relay_kinematics.insert_or_assign(id, std::move(leg->kinematics));
    relay_giver_slot[id] = leg->giver_slot;
    return std::string();
  };
  std::vector<UnplannableSubtask> unplannable;
  for (const std::string& id : relay_candidates) {
    std::vector<std::string> why;
    for (int k : available_arms) {
      const absl::StatusOr<ArmKinematics>& solved = kinematics.at({id, k});
      if (solved.ok()) break;
      why.push_back(std::string(solved.status().message()));
    }
    if (why.size() != available_arms.size()) continue;
    if (group_of.count(id) > 0) {
      if (ready_ids.count(id) == 0) continue;  // Look-ahead only; planned once ready.
      // A member is never handed over: the group's round cannot run.
      GroupMotionFailure failure;
      failure.group = group_of.at(id);
      for (const auto& [other, group] : group_of) {
        if (group == failure.group) failure.assignment.push_back(other);
      }
      const std::optional<MotionFailure> typed =
          MotionFailureFromStatus(kinematics.at({id, available_arms.front()}).status());
      failure.phase = std::string(PhaseName(typed.has_value() ? typed->phase : ActionPhase::kUnknown));
      std::vector<std::string> arms;
      for (int k : available_arms) arms.push_back(cell_->arms()[k].name);
      failure.arm = absl::StrJoin(arms, "+");
      failure.against = "unreachable";
      failure.detail =
          absl::StrCat("subtask \"", id, "\" is reachable by no arm: ", absl::StrJoin(why, "; "));
      return GroupMotionError(failure);
    }
    const std::string no_relay = available_arms.size() == 2 ? try_relay(id, -1, false) : std::string();
    if (available_arms.size() == 2 && no_relay.empty()) continue;
    if (ready_ids.count(id) == 0) continue;  // A candidate without a plan: look-ahead only (below).
    unplannable.push_back({id,
                           absl::StrCat("ready subtask \"", id, "\" is unreachable: ",
                                        absl::StrJoin(why, "; "), no_relay.empty() ? "" : "; ", no_relay),
                           std::nullopt});
  }
  // A ready subtask no arm can do does not sink the round: it is reported with its own reason, and the round
  // is planned for what is left without it (and without what waits on it).
  if (!unplannable.empty()) return PlanWithout(request, std::move(unplannable));

  // Kinematic pre-check of pairs: the two arms at their grasp (and release) configurations must not collide.
  std::vector<robot::BoxObstacle> no_boxes;
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> pair_checker =
      cell_->MakeCollisionChecker(no_boxes, {}, cell_->WithSafetyEnvelope());
  if (!pair_checker.ok()) return pair_checker.status();
  std::set<std::string> rejected;
  auto key = [](const std::string& a, const std::string& arm_a, const std::string& b,
                const std::string& arm_b) { return absl::StrCat(a, "@", arm_a, "+", b, "@", arm_b); };
  SchedulingProblem problem;
  for (int k : available_arms) {
    const cell::CellArm& arm = cell_->arms()[k];
    problem.arms.push_back(SchedulingArm{
        arm.name, arm.ToolPoseInWorld(start.segment(offsets[k], arm.robot->dof())).translation(),
        arm.base_in_world.translation()});
  }
  const cell::WorkspaceConfig& workspace = cell_->config().workspace;
  const Eigen::Vector3d centre(0.5 * (workspace.x_min_m + workspace.x_max_m),
                               0.5 * (workspace.y_min_m + workspace.y_max_m), 0.05);
  std::set<std::string> look_ahead_only;
  for (const domain::Subtask& subtask : request.subtasks) {
    SchedulingTask task;
    task.id = subtask.id;
    task.predecessors = subtask.predecessors;
    task.simultaneity_group = subtask.simultaneity_group;
    auto it = action_of.find(subtask.id);
    if (it == action_of.end()) {
      // Not grounded yet: counts for the look-ahead at the workspace centre; never paired this round.
      task.pick_position_m = centre;
      task.place_position_m = centre;
      task.reachable_by_arm.assign(available_arms.size(), true);
    } else {
      task.pick_position_m = it->second->pick_position_m;
      task.place_position_m = it->second->place_position_m;
      for (int k : available_arms) task.reachable_by_arm.push_back(kinematics.at({subtask.id, k}).ok());
      auto relay = relay_giver_slot.find(subtask.id);
      if (relay != relay_giver_slot.end()) {
        task.pick_reachable_by_arm = {relay->second == 0, relay->second == 1};
        task.place_reachable_by_arm = {relay->second == 1, relay->second == 0};
        task.relay_position_m = relay_action.at(subtask.id).place_position_m;
      } else if (std::none_of(task.reachable_by_arm.begin(), task.reachable_by_arm.end(),
                              [](bool b) { return b; })) {
        // A pipelining candidate no arm can do from here: look-ahead only (as if not grounded), so it does
        // not fail the round; it is planned (relay included) once it is ready.
        look_ahead_only.insert(subtask.id);
        task.pick_position_m = centre;
        task.place_position_m = centre;
        task.reachable_by_arm.assign(available_arms.size(), true);
      }
    }
    problem.tasks.push_back(std::move(task));
  }
  problem.done = request.done;
  const robot::CellCollisionChecker& checker = **pair_checker;
  bool force_single = false;
  // How each pair the pre-check accepted runs, by key (see ScheduledAction::staggered, waits_at_park and
  // picks_second); an empty PairSequence: picks and places side by side.
  struct PairSequence {
    std::string waiting;  // Subtask whose place waits for the other's release (pipelined or staggered).
    bool waits_at_park = false;
    std::string picks_second;  // Subtask whose pick waits for the other's.
  };
  std::map<std::string, PairSequence> sequence_of;
  auto place_of = [&](const PairAssignment::Action& a) -> const Eigen::Vector3d& {
    return a.leg == ActionLeg::kToRelay ? relay_action.at(a.subtask_id).place_position_m
                                        : action_of.at(a.subtask_id)->place_position_m;
  };
  problem.pair_feasible = [&](const PairAssignment& pair) {
    // A group is only ever refused for its own reasons (force_single is about falling back to one arm).
    const bool group_pair = same_group(pair.first.subtask_id, pair.second.subtask_id);
    if (force_single && !group_pair) return false;
    // A group without both actions is not ready (ready subtasks all have one): look-ahead only, and a group
    // is always possible there.
    if (group_pair &&
        (action_of.count(pair.first.subtask_id) == 0 || action_of.count(pair.second.subtask_id) == 0 ||
         look_ahead_only.count(pair.first.subtask_id) > 0 ||
         look_ahead_only.count(pair.second.subtask_id) > 0)) {
      return true;
    }
    if (action_of.count(pair.first.subtask_id) == 0 || action_of.count(pair.second.subtask_id) == 0 ||
        look_ahead_only.count(pair.first.subtask_id) > 0 ||
        look_ahead_only.count(pair.second.subtask_id) > 0) {
      return false;
    }
    // A final leg only ever appears in look-ahead rounds (its pick is grounded after the relay leg ran).
    if (pair.first.leg == ActionLeg::kFromRelay || pair.second.leg == ActionLeg::kFromRelay) return true;
    if (rejected.count(key(pair.first.subtask_id, pair.first.arm, pair.second.subtask_id, pair.second.arm)) >
        0) {
      return false;
    }
    const int arm_first = ArmIndex(*cell_, pair.first.arm);
    const int arm_second = ArmIndex(*cell_, pair.second.arm);
    auto solved = [&](const PairAssignment::Action& a, int arm) -> const ArmKinematics& {
      return a.leg == ActionLeg::kToRelay ? relay_kinematics.at(a.subtask_id)
                                          : *kinematics.at({a.subtask_id, arm});
    };
    const ArmKinematics& first = solved(pair.first, arm_first);
    const ArmKinematics& second = solved(pair.second, arm_second);
    const int dof_first = cell_->arms()[arm_first].robot->dof();
    const int dof_second = cell_->arms()[arm_second].robot->dof();
    auto with = [&](const Eigen::VectorXd& q_first, const Eigen::VectorXd& q_second) {
      Eigen::VectorXd q = start;
      q.segment(offsets[arm_first], dof_first) = q_first;
      q.segment(offsets[arm_second], dof_second) = q_second;
      return q;
    };
    auto free_with = [&](const Eigen::VectorXd& q_first, const Eigen::VectorXd& q_second) {
      return checker.IsCollisionFree(with(q_first, q_second).data());
    };
    if (group_pair) {
      // Both arms run every phase together: their configurations at each phase boundary must be clear of
      // each other (the motion planner then checks the whole pair densely). No staggering, no waiting.
      const std::vector<std::tuple<const char*, const Eigen::VectorXd*, const Eigen::VectorXd*>> phases = {
          {"hover", &first.q_prepick, &second.q_prepick},
          {"grasp", &first.pick_descent.back(), &second.pick_descent.back()},
          {"transport", &first.q_preplace, &second.q_preplace},
          {"release", &first.place_descent.back(), &second.place_descent.back()}};
      for (const auto& [phase, q_first, q_second] : phases) {
        const Eigen::VectorXd q = with(*q_first, *q_second);
        if (checker.IsCollisionFree(q.data())) continue;
        GroupMotionFailure failure;
        failure.group = group_of.at(pair.first.subtask_id);
        const bool first_on_arm0 = arm_first < arm_second;
        const PairAssignment::Action& on0 = first_on_arm0 ? pair.first : pair.second;
        const PairAssignment::Action& on1 = first_on_arm0 ? pair.second : pair.first;
        failure.assignment = {absl::StrCat(on0.subtask_id, "@", on0.arm),
                              absl::StrCat(on1.subtask_id, "@", on1.arm)};
        failure.phase = phase;
        SetContact(*cell_, FirstContactPair(checker, q, q, 1.0), &failure);
        failure.detail =
            "the two arms collide at the configurations they hold together in this phase "
            "(kinematic pre-check)";
        group_failure = failure;
        return false;
      }
      sequence_of[key(pair.first.subtask_id, pair.first.arm, pair.second.subtask_id, pair.second.arm)] =
          PairSequence{};
      return true;
    }
    // `leader` places first (a pipelined pair's predecessor, or the first of a staggered pair; either one
    // when the places run together); `leader_is_first` says which of the pair it is. Checks, on the arm-arm
    // model, the configurations the two arms hold at the same time in that order of events.
    const bool picks_together = free_with(first.q_prepick, second.q_prepick) &&
                                free_with(first.pick_descent.back(), second.pick_descent.back());
    const bool close =
        (place_of(pair.first) - place_of(pair.second)).head<2>().norm() < options_.stagger_distance_m;
    auto sequence = [&](bool leader_is_first) -> std::optional<PairSequence> {
      const ArmKinematics& lead = leader_is_first ? first : second;
      const ArmKinematics& follow = leader_is_first ? second : first;
      const Eigen::VectorXd& lead_park = park_[leader_is_first ? arm_first : arm_second];
      const Eigen::VectorXd& follow_park = park_[leader_is_first ? arm_second : arm_first];
      const std::string& follow_id = leader_is_first ? pair.second.subtask_id : pair.first.subtask_id;
      auto clear = [&](const Eigen::VectorXd& q_lead, const Eigen::VectorXd& q_follow) {
        return leader_is_first ? free_with(q_lead, q_follow) : free_with(q_follow, q_lead);
      };
      PairSequence order;
      if (!picks_together) {
        // Picks one after the other: the follower parked while the leader picks, then the follower picks
        // while the leader holds its object at its place hover.
        if (!clear(lead.q_prepick, follow_park) || !clear(lead.pick_descent.back(), follow_park) ||
            !clear(lead.q_preplace, follow.q_prepick) ||
            !clear(lead.q_preplace, follow.pick_descent.back())) {
          return std::nullopt;
        }
        order.picks_second = follow_id;
      }
      // Where the follower holds its object while the leader places: its pick hover, else its park.
      auto wait = [&]() -> std::optional<bool> {
        auto clear_of_place = [&](const Eigen::VectorXd& q_wait) {
          return clear(lead.q_preplace, q_wait) && clear(lead.place_descent.back(), q_wait);
        };
        if (clear_of_place(follow.q_prepick)) return false;
        if (clear_of_place(follow_park)) return true;
        return std::nullopt;
      };
      if (!pair.pipelined && !close && clear(lead.q_preplace, follow.q_preplace) &&
          clear(lead.place_descent.back(), follow.place_descent.back())) {
        return order;  // Places together.
      }
      // The follower's place waits for the leader's release (pipelined: the leader then retreats to its park
      // while the follower moves to its place; staggered: the leader parks first).
      if (!clear(lead_park, follow.q_preplace) || !clear(lead_park, follow.place_descent.back()))
        return std::nullopt;
      const std::optional<bool> at_park = wait();
      if (!at_park.has_value()) return std::nullopt;
      order.waiting = follow_id;
      order.waits_at_park = *at_park;
      return order;
    };
    std::optional<PairSequence> order = sequence(true);
    if (!order.has_value() && !pair.pipelined) order = sequence(false);
    if (!order.has_value()) return false;
    sequence_of[key(pair.first.subtask_id, pair.first.arm, pair.second.subtask_id, pair.second.arm)] = *order;
    return true;
  };

  // The actions as the motion executes them: a relay leg ends at its relay point.
  std::vector<PickPlaceAction> motion_actions = request.actions;
  for (PickPlaceAction& action : motion_actions) {
    auto relay = relay_action.find(action.subtask_id);
    if (relay != relay_action.end()) action = relay->second;
  }

  RoundPlan plan;
  int motion_failures = 0;
  std::set<std::string> relay_after_motion;  // Subtasks given a handoff after their motion failed.
  // "subtask@arm" solved again clear of the parked other arm after their motion ran into it.
  std::set<std::string> resolved_clear_of_parked;
  // Solves `id` on arm `k` again with every other available arm at its park configuration in the IK filter;
  // true (and the kinematics replaced) when a solution clear of them exists.
  auto solve_clear_of_parked = [&](const std::string& id, int k) -> absl::StatusOr<bool> {
    Eigen::VectorXd parked = start;
    for (int other : available_arms) {
      if (other != k) parked.segment(offsets[other], cell_->arms()[other].robot->dof()) = park_[other];
    }
    const PickPlaceAction& action = *action_of.at(id);
    absl::StatusOr<ArmFilters> filters = pick_acceptors.ClearOfOtherArms(action, parked, offsets[k]);
    if (!filters.ok()) return filters.status();
    absl::StatusOr<ArmKinematics> solved =
        SolveAction(cell_->arms()[k], action, start.segment(offsets[k], cell_->arms()[k].robot->dof()),
                    *filters, options_);
    if (!solved.ok()) return false;
    kinematics.insert_or_assign(std::make_pair(id, k), *std::move(solved));
    return true;
  };
  while (true) {
    // The feasibility cache lives inside one scheduling call, so every call sees the current rejections.
    absl::StatusOr<Schedule> schedule = PlanSchedule(problem, options_.scheduler);
    if (!schedule.ok()) {
      // A group that no assignment can run: say why its last candidate failed, typed.
      if (schedule.status().code() == absl::StatusCode::kFailedPrecondition && group_failure.has_value()) {
        GroupMotionFailure failure = *group_failure;
        absl::StrAppend(&failure.detail, failure.detail.empty() ? "" : "; ", schedule.status().message());
        return GroupMotionError(failure);
      }
      return schedule.status();
    }
    if (schedule->rounds.empty()) return absl::FailedPreconditionError("every subtask is done");
    if (plan.rejected_pairs.empty()) {
      plan.lower_bound = schedule->lower_bound;
    }
    plan.planned_rounds = static_cast<int>(schedule->rounds.size());
    ScheduledRound round = schedule->rounds.front();
    if (round.actions.size() == 2) {
      const ScheduledAction& a = round.actions[0];
      const ScheduledAction& b = round.actions[1];
      auto it = sequence_of.find(key(a.subtask_id, a.arm, b.subtask_id, b.arm));
      if (it == sequence_of.end()) it = sequence_of.find(key(b.subtask_id, b.arm, a.subtask_id, a.arm));
      if (it != sequence_of.end()) {
        for (ScheduledAction& action : round.actions) {
          const bool waits = action.subtask_id == it->second.waiting;
          action.staggered = waits && action.place_after_subtask_id.empty();
          action.waits_at_park = waits && it->second.waits_at_park;
          action.picks_second = action.subtask_id == it->second.picks_second;
        }
      }
    }
    KinematicsLookup lookup = [&](int k,
                                  const PickPlaceAction& action) -> absl::StatusOr<const ArmKinematics*> {
      if (relay_kinematics.count(action.subtask_id) > 0) {
        // The scheduler puts only a relay leg (on its giver) in a first round.
        if (available_arms[relay_giver_slot.at(action.subtask_id)] != k) {
          return absl::InternalError(absl::StrCat("relay leg of ", action.subtask_id, " on the wrong arm"));
        }
        return &relay_kinematics.at(action.subtask_id);
      }
      const absl::StatusOr<ArmKinematics>& solved = kinematics.at({action.subtask_id, k});
      if (!solved.ok()) return solved.status();
      return &*solved;
    };
    absl::StatusOr<DualArmTrajectory> trajectory =
        MotionForRound(*cell_, *joint_planner_, options_, park_, max_velocity_, start, available, round,
                       motion_actions, lookup, scene_boxes);
    // Which arm failed, where and against what (the kinematics lookup's or the motion's typed failure).
    const std::optional<MotionFailure> motion_failure =
        trajectory.ok() ? std::nullopt : MotionFailureFromStatus(trajectory.status());
    if (!trajectory.ok() && round.simultaneous()) {
      // No fallback for a group: refuse this assignment (the scheduler may try the members the other way
      // round) and remember why.
      GroupMotionFailure failure;
      failure.group = round.actions[0].simultaneity_group;
      for (const ScheduledAction& action : round.actions)
        failure.assignment.push_back(absl::StrCat(action.subtask_id, "@", action.arm));
      failure.phase =
          std::string(PhaseName(motion_failure.has_value() ? motion_failure->phase : ActionPhase::kUnknown));
      failure.against = "no path";
      failure.arm = failure.assignment.size() == 2
                        ? absl::StrCat(round.actions[0].arm, "+", round.actions[1].arm)
                        : round.actions[0].arm;
      if (motion_failure.has_value() && !motion_failure->obstacle.empty()) {
        failure.arm = motion_failure->arm;
        failure.against = motion_failure->obstacle;
      }
      failure.detail = std::string(trajectory.status().message());
      group_failure = failure;
      plan.rejected_pairs.push_back(absl::StrCat(PairName(round), ": ", trajectory.status().message()));
      rejected.insert(key(round.actions[0].subtask_id, round.actions[0].arm, round.actions[1].subtask_id,
                          round.actions[1].arm));
      rejected.insert(key(round.actions[1].subtask_id, round.actions[1].arm, round.actions[0].subtask_id,
                          round.actions[0].arm));
      ++motion_failures;
      continue;
    }
    if (trajectory.ok()) {
      for (const ScheduledAction& action : round.actions) {
        if (action.relay()) plan.relay_actions.emplace(action.subtask_id, relay_action.at(action.subtask_id));
      }
      plan.round = round;
      plan.trajectory = *std::move(trajectory);
      // A single action is a fallback only when two arms and at least two actions were there to pair, and the
      // mode pairs at all (sequential is one action per round by definition).
      if (round.actions.size() == 1 && available_arms.size() == 2 && request.actions.size() >= 2 &&
          options_.scheduler.mode != AllocationMode::kSequential) {
        plan.single_arm_fallback = true;
        plan.reason =
            plan.rejected_pairs.empty()
                ? "no pair passes precedence, reachability and the kinematic pre-check this round"
                : absl::StrCat("no pair could be motion-planned: ", absl::StrJoin(plan.rejected_pairs, "; "));
      } else if (available_arms.size() == 1) {
        plan.reason = absl::StrCat("only arm \"", cell_->arms()[available_arms[0]].name, "\" is available");
      }
      return plan;
    }
    if (round.actions.size() == 1) {
      // That arm cannot do it from here: let the scheduler try the other arm or another subtask.
      const ScheduledAction& single = round.actions[0];
      auto task = std::find_if(problem.tasks.begin(), problem.tasks.end(),
                               [&](const SchedulingTask& t) { return t.id == single.subtask_id; });
      plan.rejected_pairs.push_back(absl::StrCat(PairName(round), ": ", trajectory.status().message()));
      const int k = available_arms[single.arm_index];
      if (motion_failure.has_value() && motion_failure->against == Obstruction::kOtherArm &&
          motion_failure->arm == single.arm && !single.relay() &&
          resolved_clear_of_parked.insert(single.subtask_id + "@" + single.arm).second) {
        // Its hovers and descents were solved without the other arm (it may move), but alone in the round
        // the other arm stays parked: solve them again on an IK branch and yaw clear of it there (the place
        // hover of seeds 3008 and 3172 reached across the parked arm's link2 on the first branch found).
        absl::StatusOr<bool> again = solve_clear_of_parked(single.subtask_id, k);
        if (!again.ok()) return again.status();
        if (*again) continue;
      }
      task->reachable_by_arm[single.arm_index] = false;
      if (std::none_of(task->reachable_by_arm.begin(), task->reachable_by_arm.end(),
                       [](bool b) { return b; }) &&
          !single.relay() && relay_after_motion.insert(single.subtask_id).second) {
        // The arm passed IK, but its motion ran into the other arm (near the other arm's base, that arm's
        // links are in the way wherever it parks): a handoff may still do it, with this arm ruled out at
        // the end that failed. A failure against a scene object is not the other arm's to fix.
        const bool against_other_arm = motion_failure.has_value() &&
                                       motion_failure->against == Obstruction::kOtherArm &&
                                       motion_failure->arm == single.arm;
        const bool at_pick = against_other_arm && motion_failure->at_pick();
        const bool at_place = against_other_arm && motion_failure->at_place();
        if (available_arms.size() == 2 && (at_pick || at_place) &&
            try_relay(single.subtask_id, single.arm_index, at_pick).empty()) {
          const int giver = relay_giver_slot.at(single.subtask_id);
          task->pick_reachable_by_arm = {giver == 0, giver == 1};
          task->place_reachable_by_arm = {giver == 1, giver == 0};
          task->relay_position_m = relay_action.at(single.subtask_id).place_position_m;
          for (PickPlaceAction& action : motion_actions) {
            if (action.subtask_id == single.subtask_id) action = relay_action.at(single.subtask_id);
          }
          continue;
        }
      }
      if (std::none_of(task->reachable_by_arm.begin(), task->reachable_by_arm.end(),
                       [](bool b) { return b; })) {
        // No arm's motion for this subtask can be planned on this observation (a time-out, a start state in
        // collision or an internal error is the round's, not the subtask's): report it for its subtask with
        // every candidate tried, and plan the round for the rest.
        const absl::StatusCode code = trajectory.status().code();
        if (code != absl::StatusCode::kNotFound || ready_ids.count(single.subtask_id) == 0) {
          if (plan.rejected_pairs.size() == 1) return trajectory.status();
          return absl::Status(code, absl::StrCat(trajectory.status().message(), " (candidates tried: ",
                                                 absl::StrJoin(plan.rejected_pairs, "; "), ")"));
        }
        UnplannableSubtask unplannable;
        unplannable.subtask_id = single.subtask_id;
        unplannable.failure = motion_failure;
        unplannable.reason = absl::StrCat(
            "no motion for ready subtask \"", single.subtask_id, "\" could be planned",
            motion_failure.has_value() ? absl::StrCat(" (", DescribeMotionFailure(*motion_failure), ")") : "",
            ": ", absl::StrJoin(plan.rejected_pairs, "; "));
        return PlanWithout(request, {std::move(unplannable)});
      }
      continue;
    }
    plan.rejected_pairs.push_back(absl::StrCat(PairName(round), ": ", trajectory.status().message()));
    const ScheduledAction* first = &round.actions[0];
    const ScheduledAction* second = &round.actions[1];
    if (!first->place_after_subtask_id.empty()) std::swap(first, second);
    rejected.insert(key(first->subtask_id, first->arm, second->subtask_id, second->arm));
    rejected.insert(key(second->subtask_id, second->arm, first->subtask_id, first->arm));
    if (++motion_failures >= options_.max_motion_candidates) force_single = true;
  }
}

}  // namespace exs2d::coordinator
