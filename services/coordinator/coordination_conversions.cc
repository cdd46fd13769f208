#include "services/coordinator/coordination_conversions.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/cell/scene_obstacles.h"
#include "common/domain_proto/proto_domain.h"
#include "common/geometry/proto_geometry.h"
#include "common/robot/pose_utils.h"
#include "common/status/status_macros.h"
#include "services/coordinator/motion/group_motion_failure.h"
#include "services/coordinator/motion/motion_failure.h"
#include "services/coordinator/motion/pipelined_places.h"
#include "services/coordinator/motion/round_request_pruning.h"
#include "services/coordinator/scheduling/grounding_candidates.h"

namespace exs2d::coordinator {
namespace {

namespace cv1 = exs2d::coordination::v1;

}  // namespace

absl::StatusOr<AllocationMode> FromProto(cv1::AllocationMode mode) {
  switch (mode) {
    case cv1::ALLOCATION_MODE_UNSPECIFIED:
    case cv1::ALLOCATION_MODE_OPTIMAL:
      return AllocationMode::kOptimal;
    case cv1::ALLOCATION_MODE_PAPER_GREEDY:
      return AllocationMode::kPaperGreedy;
    case cv1::ALLOCATION_MODE_FIXED:
      return AllocationMode::kFixed;
    case cv1::ALLOCATION_MODE_NO_PRECEDENCE:
      return AllocationMode::kNoPrecedence;
    case cv1::ALLOCATION_MODE_SEQUENTIAL:
      return AllocationMode::kSequential;
    default:
      return absl::InvalidArgumentError("allocation_mode: unknown value");
  }
}

absl::StatusOr<std::string> FromProto(cv1::Planner planner) {
  switch (planner) {
    case cv1::PLANNER_UNSPECIFIED:
    case cv1::PLANNER_RRT_CONNECT:
      return std::string("rrt_connect");
    case cv1::PLANNER_RRT_STAR:
      return std::string("rrt_star");
    default:
      return absl::InvalidArgumentError("planner: unknown value");
  }
}

absl::StatusOr<std::vector<robot::BoxObstacle>> FromProto(
    const google::protobuf::RepeatedPtrField<exs2d::common::v1::Box>& boxes, const std::string& field) {
  std::vector<robot::BoxObstacle> out;
  for (int i = 0; i < boxes.size(); ++i) {
    const std::string name = absl::StrCat(field, "[", i, "]");
    robot::BoxObstacle box;
    box.name = boxes[i].id().empty() ? name : boxes[i].id();
    ASSIGN_OR_RETURN(box.pose_in_world, geometry::FromProto(boxes[i].pose(), absl::StrCat(name, ".pose")));
    box.size_m = geometry::FromProto(boxes[i].size_m());
    if (!box.size_m.allFinite() || box.size_m.minCoeff() < 0) {
      return absl::InvalidArgumentError(absl::StrCat(name, ".size_m: must be finite and >= 0"));
    }
    // Flat markings (zones, hole outlines) cannot be hit: skip zero-height boxes.
    if (box.size_m.minCoeff() <= 1e-4) continue;
    out.push_back(std::move(box));
  }
  return out;
}

absl::StatusOr<std::vector<PickPlaceAction>> FromProto(
    const google::protobuf::RepeatedPtrField<exs2d::common::v1::GroundedAction>& actions,
    absl::string_view field_name, absl::string_view suffix) {
  std::vector<PickPlaceAction> out;
  for (int i = 0; i < actions.size(); ++i) {
    const exs2d::common::v1::GroundedAction& in = actions[i];
    const std::string field = absl::StrCat(field_name, "[", i, "]", suffix);
    if (in.subtask_id().empty()) return absl::InvalidArgumentError(absl::StrCat(field, ".subtask_id: required"));
    ASSIGN_OR_RETURN(Eigen::Isometry3d pick, geometry::FromProto(in.pick_pose(), absl::StrCat(field, ".pick_pose")));
    ASSIGN_OR_RETURN(Eigen::Isometry3d place, geometry::FromProto(in.place_pose(), absl::StrCat(field, ".place_pose")));
    PickPlaceAction action;
    action.subtask_id = in.subtask_id();
    action.pick_position_m = pick.translation();
    action.pick_yaw_rad = geometry::YawOf(pick);
    action.place_position_m = place.translation();
    action.place_yaw_rad = geometry::YawOf(place);
    const double sx = in.object_size_x_m() > 0 ? in.object_size_x_m() : 0.04;
    const double sy = in.object_size_y_m() > 0 ? in.object_size_y_m() : 0.04;
    const double sz = in.object_height_m() > 0 ? in.object_height_m() : 0.04;
    if (!std::isfinite(sx) || !std::isfinite(sy) || !std::isfinite(sz) || sx > 0.5 || sy > 0.5 || sz > 0.5) {
      return absl::InvalidArgumentError(absl::StrCat(field, ": object size must be finite and at most 0.5 m"));
    }
    action.held_size_m = Eigen::Vector3d(sx, sy, sz);
    out.push_back(std::move(action));
  }
  return out;
}

absl::StatusOr<RoundRequest> RoundRequestFromProto(const cv1::PlanRoundRequest& request) {
  RoundRequest out;
  ASSIGN_OR_RETURN(out.subtasks, domain::FromProto(request.dag(), "dag"));
  out.done.assign(request.done_subtask_ids().begin(), request.done_subtask_ids().end());
  domain::SceneDescription scene;
  std::set<std::string> object_ids;
  for (int i = 0; i < request.scene_objects_size(); ++i) {
    ASSIGN_OR_RETURN(domain::SceneObject object,
                     domain::FromProto(request.scene_objects(i), absl::StrCat("scene_objects[", i, "]")));
    object_ids.insert(object.id);
    scene.objects.push_back(std::move(object));
  }
  out.scene_boxes = cell::ObstaclesFromScene(scene);
  ASSIGN_OR_RETURN(std::vector<robot::BoxObstacle> extra, FromProto(request.obstacles(), "obstacles"));
  for (robot::BoxObstacle& box : extra) {
    object_ids.insert(box.name);
    out.scene_boxes.push_back(std::move(box));
  }
  ASSIGN_OR_RETURN(std::vector<PickPlaceAction> actions, FromProto(request.actions()));
  google::protobuf::RepeatedPtrField<exs2d::common::v1::GroundedAction> with_ids;
  for (const cv1::ActionWithObjects& grounded : request.grounded_actions())
    *with_ids.Add() = grounded.action();
  absl::StatusOr<std::vector<PickPlaceAction>> identified =
      FromProto(with_ids, "grounded_actions", ".action");
  if (!identified.ok()) return identified.status();
  std::set<std::string> subtask_ids;
  for (const PickPlaceAction& action : actions) subtask_ids.insert(action.subtask_id);
  for (int i = 0; i < request.grounded_actions_size(); ++i) {
    PickPlaceAction& action = (*identified)[i];
    if (!subtask_ids.insert(action.subtask_id).second) {
      return absl::InvalidArgumentError(absl::StrCat("grounded_actions[", i, "].action.subtask_id: \"",
                                                     action.subtask_id, "\" has another action"));
    }
    action.pick_object_id = request.grounded_actions(i).pick_object_id();
    action.place_target_id = request.grounded_actions(i).place_object_id();
    actions.push_back(std::move(action));
  }
  const size_t first_identified = actions.size() - request.grounded_actions_size();
  for (size_t i = first_identified; i < actions.size(); ++i) {
    const std::pair<const char*, const std::string*> ids[] = {
        {"pick_object_id", &actions[i].pick_object_id}, {"place_object_id", &actions[i].place_target_id}};
    for (const auto& [field, id] : ids) {
      if (!id->empty() && object_ids.count(*id) == 0) {
        return absl::InvalidArgumentError(absl::StrCat("grounded_actions[", i - first_identified, "].", field,
                                                       ": \"", *id,
                                                       "\" is not one of scene_objects or obstacles"));
      }
    }
  }
  const std::vector<std::string> failed(request.failed_subtask_ids().begin(),
                                        request.failed_subtask_ids().end());
  ASSIGN_OR_RETURN(GroundingCandidates candidates, FindGroundingCandidates(out.subtasks, out.done, failed));
  // What was given up or deferred, and everything behind it, is not part of this round's problem: the
  // planner sees only what this round can do (else a failed subtask whose predecessors are done would read
  // as ready, and ask for an action).
  std::set<std::string> left_out(failed.begin(), failed.end());
  for (int i = 0; i < request.deferred_subtask_ids_size(); ++i) {
    const std::string& id = request.deferred_subtask_ids(i);
    if (std::find(candidates.ready.begin(), candidates.ready.end(), id) == candidates.ready.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat("deferred_subtask_ids[", i, "]: \"", id, "\" is not a ready subtask"));
    }
    left_out.insert(id);
  }
  out.actions = std::move(actions);
  out = WithoutSubtasksAndDependents(out, left_out);
  out.actions = PredictPipelinedPlaces(
      out.actions, std::set<std::string>(candidates.ready.begin(), candidates.ready.end()));
  const std::set<std::string> excluded(request.excluded_arms().begin(), request.excluded_arms().end());
  ASSIGN_OR_RETURN(out.arms, FromProto(request.arms(), excluded));
  return out;
}

absl::StatusOr<std::vector<ArmJointState>> FromProto(
    const google::protobuf::RepeatedPtrField<exs2d::common::v1::ArmState>& arms, const std::set<std::string>& excluded) {
  std::vector<ArmJointState> out;
  for (int i = 0; i < arms.size(); ++i) {
    ArmJointState state;
    state.name = arms[i].name();
    if (state.name.empty()) return absl::InvalidArgumentError(absl::StrCat("arms[", i, "].name: required"));
    state.joints_rad = Eigen::Map<const Eigen::VectorXd>(arms[i].joint_positions_rad().data(),
                                                         arms[i].joint_positions_rad_size());
    state.available = !arms[i].fault().faulted() && excluded.count(state.name) == 0;
    out.push_back(std::move(state));
  }
  return out;
}

cv1::Assignment ToProto(const ScheduledAction& action, const PickPlaceAction* relay_action,
                        const PickPlaceAction* planned) {
  cv1::Assignment out;
  out.set_subtask_id(action.subtask_id);
  out.set_arm(action.arm);
  out.set_pipelined(!action.place_after_subtask_id.empty());
  out.set_place_after_subtask_id(action.place_after_subtask_id);
  out.set_cost_m(action.cost_m);
  out.set_relay(action.relay());
  if (action.relay() && relay_action != nullptr) {
    *out.mutable_relay_place_pose() =
        geometry::ToProto(robot::TopDownToolPose(relay_action->place_position_m, relay_action->place_yaw_rad));
  } else if (!action.relay() && planned != nullptr) {
    *out.mutable_place_pose() =
        geometry::ToProto(robot::TopDownToolPose(planned->place_position_m, planned->place_yaw_rad));
  }
  return out;
}

exs2d::common::v1::DualArmTrajectory ToProto(const DualArmTrajectory& trajectory, const ScheduledRound& round) {
  exs2d::common::v1::DualArmTrajectory out;
  std::map<std::string, std::string> subtask_of;
  for (const ScheduledAction& action : round.actions) subtask_of[action.arm] = action.subtask_id;
  for (size_t a = 0; a < trajectory.arm_names.size(); ++a) {
    const std::string& arm = trajectory.arm_names[a];
    const int offset = trajectory.joint_offsets[a];
    const int dof = (a + 1 < trajectory.joint_offsets.size() ? trajectory.joint_offsets[a + 1]
                                                             : static_cast<int>(trajectory.positions.front().size())) -
                    offset;
    exs2d::common::v1::ArmTrajectory* arm_trajectory = out.add_arms();
    arm_trajectory->set_arm(arm);
    if (subtask_of.count(arm) != 0) arm_trajectory->set_subtask_id(subtask_of[arm]);
    for (size_t k = 0; k < trajectory.times_s.size(); ++k) {
      exs2d::common::v1::JointTrajectoryPoint* point = arm_trajectory->add_points();
      point->set_time_from_start_s(trajectory.times_s[k]);
      for (int j = 0; j < dof; ++j) point->add_positions_rad(trajectory.positions[k][offset + j]);
    }
    for (const GripperEvent& event : trajectory.events) {
      if (event.arm != arm) continue;
      exs2d::common::v1::GripperEvent* e = arm_trajectory->add_gripper_events();
      e->set_time_from_start_s(event.time_s);
      e->set_command(event.action == GripperAction::kGrasp ? exs2d::common::v1::GRIPPER_COMMAND_SUCTION_ON
                                                           : exs2d::common::v1::GRIPPER_COMMAND_SUCTION_OFF);
    }
  }
  out.set_duration_s(trajectory.duration_s());
  return out;
}

std::optional<cv1::PlanRoundFailure> PlanRoundFailureFromStatus(const absl::Status& status) {
  std::vector<std::string> subtasks;
  bool lasting = false;
  if (std::optional<GroupMotionFailure> group = GroupMotionFailureFromStatus(status); group.has_value()) {
    lasting = group->lasting;
    for (const std::string& member : group->assignment) {
      subtasks.push_back(member.substr(0, member.find('@')));  // "g1@left" or "g1".
    }
  } else if (std::optional<MotionFailure> motion = MotionFailureFromStatus(status);
             motion.has_value() && !motion->subtask_id.empty()) {
    subtasks.push_back(motion->subtask_id);
  }
  if (subtasks.empty()) return std::nullopt;
  cv1::PlanRoundFailure failure;
  failure.set_lasting(lasting);
  for (const std::string& id : subtasks) {
    cv1::UnplannableSubtask* named = failure.add_subtasks();
    named->set_subtask_id(id);
    named->set_reason(std::string(status.message()));
  }
  return failure;
}

absl::Status PlanRoundStatusForCaller(const absl::Status& status, absl::Duration call_time_left,
                                      double budget_s) {
  if (!absl::IsDeadlineExceeded(status) || call_time_left <= absl::ZeroDuration()) return status;
  absl::Status aborted(absl::StatusCode::kAborted,
                       absl::StrCat("planning budget of ", budget_s, " s ran out: ", status.message()));
  status.ForEachPayload(
      [&](absl::string_view url, const absl::Cord& payload) { aborted.SetPayload(url, payload); });
  return aborted;
}

}  // namespace exs2d::coordinator
