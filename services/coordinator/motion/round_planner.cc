#include "services/coordinator/motion/round_planner.h"

#include <algorithm>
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
#include "common/cell/safety_envelope.h"
#include "services/coordinator/motion/action_kinematics.h"
#include "services/coordinator/motion/candidate_loop.h"
#include "services/coordinator/motion/group_motion_failure.h"
#include "services/coordinator/motion/ik_acceptor.h"
#include "services/coordinator/motion/joint_carry.h"
#include "services/coordinator/motion/motion_builder.h"
#include "services/coordinator/motion/motion_failure.h"
#include "services/coordinator/motion/pair_sequencer.h"
#include "services/coordinator/motion/reach_table.h"
#include "services/coordinator/motion/relay_leg.h"
#include "services/coordinator/motion/round_request_pruning.h"
#include "services/coordinator/scheduling/scheduler.h"

namespace exs2d::coordinator {
namespace {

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
    unallocatable.lasting = true;  // No arm comes back within a task, and the mode does not change.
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
      // What blocks the first arm's descent when it is a body (the place descent over a post to the stand:
      // "wall"), else no IK at all.
      failure.against =
          typed.has_value() && !typed->obstacle.empty() && typed->against != Obstruction::kUnreachable
              ? typed->obstacle
              : "unreachable";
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

RoundPlanner::RoundPlanner(std::shared_ptr<const cell::CellModel> cell, const RoundPlannerOptions& options)
    : cell_(std::move(cell)), options_(options) {}

RoundPlanner::~RoundPlanner() = default;

absl::StatusOr<std::unique_ptr<RoundPlanner>> RoundPlanner::Create(
    std::shared_ptr<const cell::CellModel> cell, const RoundPlannerOptions& options) {
  if (cell == nullptr || cell->arms().empty())
    return absl::InvalidArgumentError("cell: null or without arms");
  if (!(options.approach_height_m > 0.0))
    return absl::InvalidArgumentError("options.approach_height_m must be > 0");
  if (!(options.fold_lift_m > 0.0)) return absl::InvalidArgumentError("options.fold_lift_m must be > 0");
  if (options.max_motion_candidates < 0)
    return absl::InvalidArgumentError("options.max_motion_candidates must be >= 0");
  if (!(options.stagger_distance_m >= 0.0))
    return absl::InvalidArgumentError("options.stagger_distance_m must be >= 0");
  if (!(options.relay.grid_step_m >= 0.002) || !(options.relay.clearance_m >= 0.0) ||
      options.relay.max_ik_candidates < 1 || options.relay.max_verify_failures < 1) {
    return absl::InvalidArgumentError(
        "options.relay: grid_step_m >= 0.002, clearance_m >= 0, max_ik_candidates >= 1, "
        "max_verify_failures >= 1");
  }
  auto planner = std::unique_ptr<RoundPlanner>(new RoundPlanner(cell, options));
  for (const cell::CellArm& arm : cell->arms()) {
    Eigen::VectorXd park = arm.park_joints;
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
  }
  for (const auto& [name, joints] : options.park_joints) {
    if (!cell->FindArm(name).ok()) {
      return absl::InvalidArgumentError(absl::StrCat("options.park_joints: unknown arm \"", name, "\""));
    }
  }
  // The options the motion stage reads (dwell, speed, support clearance, joint-carry caps, joint planner)
  // are checked there.
  absl::StatusOr<std::unique_ptr<MotionBuilder>> motion =
      MotionBuilder::Create(cell, options, planner->park_);
  if (!motion.ok()) return motion.status();
  planner->motion_ = *std::move(motion);
  return planner;
}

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
    return motion_->Build(round, actions, lookup, checked->start, checked->available, scene_boxes);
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
  return motion_->Build(round, actions, solve, start, available, scene_boxes);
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

}  // namespace exs2d::coordinator
