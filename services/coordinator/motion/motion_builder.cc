#include "services/coordinator/motion/motion_builder.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/cell/scene_obstacles.h"
#include "common/robot/pose_utils.h"
#include "services/coordinator/motion/joint_carry.h"
#include "services/coordinator/motion/motion_failure.h"
#include "services/coordinator/motion/path_validation.h"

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

// Accumulates one assignment's trajectory phase by phase from the current state (an implementation detail
// of MotionBuilder::Build: one per call, never shared).
class Timeline {
 public:
  Timeline(const cell::CellModel& cell, const JointSpacePlanner& planner,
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

// The transport of a joint carry (joint_carry.h): from the two arms' pick hovers (where `timeline` stands),
// both tools on the object's rigid move (one arc for a fold) to `first`'s place hover, checked densely as one
// motion; returns each arm's straight descent from there to its release (first, second).
absl::StatusOr<std::vector<std::vector<Eigen::VectorXd>>> JointCarry(
    const cell::CellModel& cell, Timeline& timeline, const ActiveArm& first, const ActiveArm& second,
    const PhaseWorld& world, const RoundPlannerOptions& options) {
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
  RigidCarryOptions carry_options;
  if (FoldsOntoItself(*first.action)) carry_options.arc_height_m = options.fold_arc_height_m;
  int failed_arm = -1;
  absl::StatusOr<std::array<std::vector<Eigen::VectorXd>, 2>> carry =
      RigidCarryPath(arm_first, timeline.q().segment(timeline.offset(first.arm), timeline.dof(first.arm)),
                     arm_second, timeline.q().segment(timeline.offset(second.arm), timeline.dof(second.arm)),
                     arm_first.ToolPoseInWorld(first.kinematics->q_preplace), carry_options, &failed_arm);
  if (!carry.ok())
    return unreachable(carry.status(), failed_arm == 1 ? second : first, ActionPhase::kPlaceHover);
  if (absl::Status s = timeline.Straight({{first.arm, &(*carry)[0]}, {second.arm, &(*carry)[1]}}, false,
                                         world, "joint carry", false, options.joint_carry_max_speed_mps,
                                         options.joint_carry_max_accel_mps2);
      !s.ok()) {
    return s;
  }
  std::vector<std::vector<Eigen::VectorXd>> descents;
  for (const ActiveArm* a : {&first, &second}) {
    const cell::CellArm& arm = cell.arms()[a->arm];
    absl::StatusOr<std::vector<Eigen::VectorXd>> descent =
        StraightLinePath(arm, timeline.q().segment(timeline.offset(a->arm), timeline.dof(a->arm)),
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
  Timeline timeline(cell, joint_planner, scene_boxes, start, available, max_velocity,
                    options.gripper_dwell_s);
  std::map<std::string, std::string> subtask_by_arm;
  for (const ActiveArm& a : active) subtask_by_arm[cell.arms()[a.arm].name] = a.action->subtask_id;
  timeline.SetActing(std::move(subtask_by_arm));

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
  Eigen::VectorXd goal = timeline.q();
  for (int k = 0; k < num_arms; ++k) {
    if (available[k] && !has_action[k]) goal.segment(timeline.offset(k), timeline.dof(k)) = park[k];
  }
  for (const ActiveArm& a : active) {
    goal.segment(timeline.offset(a.arm), timeline.dof(a.arm)) =
        &a == second_picker ? park[a.arm] : a.kinematics->q_prepick;
  }
  PhaseWorld world;
  timeline.BeginPhase(ActionPhase::kPickHover);
  if (absl::Status s = timeline.MoveTo(goal, world, "move to pick hover"); !s.ok()) return s;

  // Phase 2: picks side by side, or one after the other (the first picker then holds at its place hover).
  std::map<int, robot::HeldObject> attached;
  auto pick = [&](const std::vector<const ActiveArm*>& wave) -> absl::Status {
    std::vector<std::pair<int, const std::vector<Eigen::VectorXd>*>> descents;
    for (const ActiveArm* a : wave) {
      world.excluded.insert(a->action->pick_object_id);
      descents.emplace_back(a->arm, &a->kinematics->pick_descent);
    }
    timeline.BeginPhase(ActionPhase::kPickDescent);
    if (absl::Status s = timeline.Straight(descents, false, world, "pick descent", synchronized); !s.ok())
      return s;
    timeline.BeginPhase(ActionPhase::kGrasp);
    timeline.Gripper(wave, GripperAction::kGrasp);
    world.excluded.insert(riders.begin(), riders.end());
    for (const ActiveArm* a : wave) {
      attached[a->arm] =
          AttachedObject(cell.arms()[a->arm], *a, a->kinematics->pick_descent.back(), scene_boxes);
      world.held[cell.arms()[a->arm].name] =
          robot::RaisedBottom(attached[a->arm], options.support_clearance_m);
    }
    absl::StatusOr<std::set<std::string>> touched = timeline.TouchedBoxes(timeline.q(), world, wave);
    if (!touched.ok()) return touched.status();
    world.touching = *std::move(touched);
    timeline.BeginPhase(ActionPhase::kPickAscent);
    if (absl::Status s =
            timeline.Straight(descents, true, world, "pick ascent", synchronized, carry_speed, carry_accel);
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
    Eigen::VectorXd next = timeline.q();
    for (const ActiveArm* a : first_pickers)
      next.segment(timeline.offset(a->arm), timeline.dof(a->arm)) = a->kinematics->q_preplace;
    next.segment(timeline.offset(second_picker->arm), timeline.dof(second_picker->arm)) =
        second_picker->kinematics->q_prepick;
    timeline.BeginPhase(ActionPhase::kSecondPick);
    if (absl::Status s = timeline.MoveTo(next, world, "move to the second pick"); !s.ok()) return s;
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
    Eigen::VectorXd target = timeline.q();
    for (const ActiveArm* a : wave)
      target.segment(timeline.offset(a->arm), timeline.dof(a->arm)) = a->kinematics->q_preplace;
    for (int k : park_arms) target.segment(timeline.offset(k), timeline.dof(k)) = park[k];
    timeline.BeginPhase(ActionPhase::kPlaceHover);
    // A joint carry: both tools follow the object's rigid move to the place hovers, then straight down
    // from where that move ends (its IK branch may differ from the solved hover's).
    std::map<int, std::vector<Eigen::VectorXd>> carried_descents;
    if (joint_carry && wave.size() == 2) {
      absl::StatusOr<std::vector<std::vector<Eigen::VectorXd>>> descents =
          JointCarry(cell, timeline, *wave[0], *wave[1], world, options);
      if (!descents.ok()) return descents.status();
      for (size_t i = 0; i < wave.size(); ++i) carried_descents[wave[i]->arm] = std::move((*descents)[i]);
    } else if (absl::Status s = timeline.MoveTo(target, world, "move to place hover"); !s.ok()) {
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
    Eigen::VectorXd release = timeline.q();
    for (const auto& [arm, path] : paths)
      release.segment(timeline.offset(arm), timeline.dof(arm)) = path->back();
    absl::StatusOr<std::set<std::string>> touched = timeline.TouchedBoxes(release, world, wave);
    if (!touched.ok()) return touched.status();
    world.touching = *std::move(touched);
    timeline.BeginPhase(ActionPhase::kPlaceDescent);
    if (absl::Status s =
            timeline.Straight(paths, false, world, "place descent", synchronized, carry_speed, carry_accel);
        !s.ok())
      return s;
    world.touching.clear();
    timeline.BeginPhase(ActionPhase::kRelease);
    timeline.Gripper(wave, GripperAction::kRelease);
    for (const ActiveArm* a : wave) world.held.erase(cell.arms()[a->arm].name);
    timeline.BeginPhase(ActionPhase::kPlaceAscent);
    if (absl::Status s = timeline.Straight(paths, true, world, "place ascent", synchronized); !s.ok())
      return s;
    for (const ActiveArm* a : wave) {
      world.placed.push_back(PlacedBox(
          *a->action,
          cell.arms()[a->arm].ToolPoseInWorld(release.segment(timeline.offset(a->arm), timeline.dof(a->arm))),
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
      Eigen::VectorXd parked = timeline.q();
      for (int k : clear) parked.segment(timeline.offset(k), timeline.dof(k)) = park[k];
      timeline.BeginPhase(ActionPhase::kPark);
      if (absl::Status s = timeline.MoveTo(parked, world, "park before the staggered place"); !s.ok())
        return s;
    }
    if (absl::Status s = place({waiting}, clear); !s.ok()) return s;
  }

  // Phase 4: park.
  if (options.return_to_park) {
    Eigen::VectorXd parked = timeline.q();
    for (int k = 0; k < num_arms; ++k) {
      if (available[k]) parked.segment(timeline.offset(k), timeline.dof(k)) = park[k];
    }
    timeline.BeginPhase(ActionPhase::kPark);
    if (absl::Status s = timeline.MoveTo(parked, world, "move to park"); !s.ok()) return s;
  }
  return timeline.Take();
}

int ArmIndex(const cell::CellModel& cell, const std::string& name) {
  for (size_t k = 0; k < cell.arms().size(); ++k) {
    if (cell.arms()[k].name == name) return static_cast<int>(k);
  }
  return -1;
}

}  // namespace

MotionBuilder::MotionBuilder(std::shared_ptr<const cell::CellModel> cell, const RoundPlannerOptions& options,
                             std::vector<Eigen::VectorXd> park)
    : cell_(std::move(cell)), options_(options), park_(std::move(park)) {}

absl::StatusOr<std::unique_ptr<MotionBuilder>> MotionBuilder::Create(
    std::shared_ptr<const cell::CellModel> cell, const RoundPlannerOptions& options,
    std::vector<Eigen::VectorXd> park) {
  if (cell == nullptr || cell->arms().empty())
    return absl::InvalidArgumentError("cell: null or without arms");
  if (!(options.gripper_dwell_s >= 0.0))
    return absl::InvalidArgumentError("options.gripper_dwell_s must be >= 0");
  if (!(options.speed_scale > 0.0 && options.speed_scale <= 1.0)) {
    return absl::InvalidArgumentError("options.speed_scale must be in (0, 1]");
  }
  if (!(options.support_clearance_m >= 0.0 && options.support_clearance_m <= 0.05)) {
    return absl::InvalidArgumentError("options.support_clearance_m must be in [0, 0.05]");
  }
  if (!std::isfinite(options.joint_carry_max_speed_mps) ||
      !std::isfinite(options.joint_carry_max_accel_mps2)) {
    return absl::InvalidArgumentError(
        "options.joint_carry_max_speed_mps and joint_carry_max_accel_mps2 must be finite");
  }
  if (!(options.fold_arc_height_m > 0.0) || !std::isfinite(options.fold_arc_height_m)) {
    return absl::InvalidArgumentError("options.fold_arc_height_m must be finite and > 0");
  }
  if (park.size() != cell->arms().size()) {
    return absl::InvalidArgumentError(absl::StrCat("park: expected one configuration per arm (",
                                                   cell->arms().size(), "), got ", park.size()));
  }
  JointLimits limits;
  limits.lower.resize(cell->total_dof());
  limits.upper.resize(cell->total_dof());
  Eigen::VectorXd max_velocity(cell->total_dof());
  int offset = 0;
  for (size_t k = 0; k < cell->arms().size(); ++k) {
    const cell::CellArm& arm = cell->arms()[k];
    const int dof = arm.robot->dof();
    if (absl::Status status = arm.robot->ValidateJointPositions(park[k]); !status.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("park[", k, "] (", arm.name, "): ", status.message()));
    }
    limits.lower.segment(offset, dof) = arm.robot->lower_limits();
    limits.upper.segment(offset, dof) = arm.robot->upper_limits();
    max_velocity.segment(offset, dof) = options.speed_scale * arm.robot->max_velocities();
    offset += dof;
  }
  absl::StatusOr<std::unique_ptr<JointSpacePlanner>> joint_planner =
      JointSpacePlanner::Create(limits, options.joint);
  if (!joint_planner.ok()) return joint_planner.status();
  auto builder = std::unique_ptr<MotionBuilder>(new MotionBuilder(std::move(cell), options, std::move(park)));
  builder->joint_planner_ = *std::move(joint_planner);
  builder->max_velocity_ = std::move(max_velocity);
  return builder;
}

absl::StatusOr<DualArmTrajectory> MotionBuilder::Build(
    const ScheduledRound& round, const std::vector<PickPlaceAction>& actions,
    const KinematicsLookup& kinematics_of, const Eigen::VectorXd& start, const std::vector<bool>& available,
    const std::vector<robot::BoxObstacle>& scene_boxes) const {
  const cell::CellModel& cell = *cell_;
  if (start.size() != cell.total_dof() || !start.allFinite()) {
    return absl::InvalidArgumentError(
        absl::StrCat("start: expected ", cell.total_dof(), " finite joint positions, got ", start.size()));
  }
  if (available.size() != cell.arms().size()) {
    return absl::InvalidArgumentError(absl::StrCat("available: expected one flag per arm (",
                                                   cell.arms().size(), "), got ", available.size()));
  }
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
  return BuildMotion(cell, *joint_planner_, options_, park_, max_velocity_, start, available, active,
                     scene_boxes, round.simultaneous());
}

}  // namespace exs2d::coordinator
