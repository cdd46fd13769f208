#include "services/coordinator/motion/testing/family_scenes.h"

#include <map>
#include <memory>
#include <set>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/cell/cell_model.h"
#include "common/domain_proto/proto_domain.h"
#include "common/geometry/proto_geometry.h"
#include "common/robot/pose_utils.h"
#include "exs2d/coordination/v1/coordination.pb.h"
#include "services/coordinator/coordination_conversions.h"
#include "services/coordinator/scheduling/grounding_candidates.h"
#include "services/coordinator/scheduling/scheduler.h"
#include "sim/tasks/oracle.h"
#include "sim/tasks/scene_text.h"
#include "sim/tasks/task_registry.h"

namespace exs2d::coordinator::testing {
namespace {

namespace tasks = sim::tasks;

}  // namespace

PickPlaceAction ToPickPlaceAction(const tasks::OracleAction& oracle, const domain::SceneObject& object) {
  PickPlaceAction action;
  action.subtask_id = oracle.subtask_id;
  action.pick_position_m = oracle.pick_position_m;
  action.pick_yaw_rad = oracle.pick_yaw_rad;
  action.place_position_m = oracle.place_position_m;
  action.place_yaw_rad = oracle.place_yaw_rad;
  action.pick_object_id = oracle.object_id;
  action.held_size_m = Eigen::Vector3d(object.size_x_m, object.size_y_m, object.size_z_m);
  action.place_target_id = oracle.target_object_id;
  return action;
}

namespace {

// Fills scene->request (and ready_subtasks) from the episode, its done subtasks and the current poses, the
// way production reaches the round planner: a PlanRound request (the scene as DescribeScene reports it, one
// grounded action per grounding candidate on the current poses, with the demonstrator's object ids, the arms
// parked) through RoundRequestFromProto.
absl::Status BuildRequest(const RoundPlanner& planner, FamilyScene* scene) {
  const domain::SceneDescription description = tasks::DescribeScene(scene->episode, scene->poses);
  std::map<std::string, const domain::SceneObject*> object_of;
  for (const domain::SceneObject& object : description.objects) object_of[object.id] = &object;

  coordination::v1::PlanRoundRequest proto;
  *proto.mutable_dag() = domain::ToProto(scene->episode.subtasks);
  for (const std::string& id : scene->request.done) proto.add_done_subtask_ids(id);
  for (const domain::SceneObject& object : description.objects)
    *proto.add_scene_objects() = domain::ToProto(object);
  absl::StatusOr<GroundingCandidates> candidates =
      FindGroundingCandidates(scene->episode.subtasks, scene->request.done);
  if (!candidates.ok()) return candidates.status();
  for (const std::string& id : candidates->candidates) {
    absl::StatusOr<tasks::OracleAction> oracle = tasks::OracleActionFor(scene->episode, id, scene->poses);
    if (!oracle.ok()) return oracle.status();
    auto object = object_of.find(oracle->object_id);
    if (object == object_of.end()) {
      return absl::InternalError(absl::StrCat(scene->family, " seed ", scene->seed, ": subtask ", id,
                                              " picks unknown object ", oracle->object_id));
    }
    coordination::v1::ActionWithObjects* grounded = proto.add_grounded_actions();
    grounded->set_pick_object_id(oracle->object_id);
    grounded->set_place_object_id(oracle->target_object_id);
    common::v1::GroundedAction* action = grounded->mutable_action();
    action->set_subtask_id(id);
    *action->mutable_pick_pose() =
        geometry::ToProto(robot::TopDownToolPose(oracle->pick_position_m, oracle->pick_yaw_rad));
    *action->mutable_place_pose() =
        geometry::ToProto(robot::TopDownToolPose(oracle->place_position_m, oracle->place_yaw_rad));
    action->set_place_yaw_rad(oracle->place_yaw_rad);
    action->set_confidence(1.0);
    action->set_object_height_m(object->second->size_z_m);
    action->set_object_size_x_m(object->second->size_x_m);
    action->set_object_size_y_m(object->second->size_y_m);
  }
  for (size_t k = 0; k < planner.cell().arms().size(); ++k) {
    common::v1::ArmState* arm = proto.add_arms();
    arm->set_name(planner.cell().arms()[k].name);
    const Eigen::VectorXd& park = planner.park_joints(static_cast<int>(k));
    for (int j = 0; j < park.size(); ++j) arm->add_joint_positions_rad(park[j]);
  }
  absl::StatusOr<RoundRequest> request = RoundRequestFromProto(proto);
  if (!request.ok()) return request.status();
  const std::set<std::string> ready(candidates->ready.begin(), candidates->ready.end());
  scene->ready_subtasks = 0;
  for (const PickPlaceAction& action : request->actions)
    scene->ready_subtasks += ready.count(action.subtask_id);
  scene->request = *std::move(request);
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<FamilyScene> MakeFamilyScene(const RoundPlanner& planner, const std::string& family,
                                            uint64_t seed) {
  const cell::WorkspaceConfig& cell_workspace = planner.cell().config().workspace;
  tasks::GenerateOptions options;
  options.seed = seed;
  options.split = tasks::Split::kEval;
  options.workspace = {cell_workspace.x_min_m, cell_workspace.x_max_m, cell_workspace.y_min_m,
                       cell_workspace.y_max_m};
  absl::StatusOr<tasks::Episode> episode = tasks::GenerateEpisode(family, options);
  if (!episode.ok()) return episode.status();
  FamilyScene scene;
  scene.family = family;
  scene.seed = seed;
  scene.episode = *std::move(episode);
  scene.poses = tasks::InitialPoses(scene.episode);
  if (absl::Status status = BuildRequest(planner, &scene); !status.ok()) return status;
  return scene;
}

absl::StatusOr<std::vector<FamilyScene>> MakeFamilyScenes(const RoundPlanner& planner, int per_family,
                                                          uint64_t first_seed) {
  std::vector<FamilyScene> scenes;
  for (const std::string& family : tasks::TaskFamilyNames()) {
    for (int i = 0; i < per_family; ++i) {
      absl::StatusOr<FamilyScene> scene = MakeFamilyScene(planner, family, first_seed + i);
      if (!scene.ok()) return scene.status();
      scenes.push_back(*std::move(scene));
    }
  }
  return scenes;
}

absl::StatusOr<FamilyScene> NextFamilyRound(const RoundPlanner& planner, const FamilyScene& scene,
                                            const RoundPlan& plan) {
  FamilyScene next = scene;
  ++next.round;
  for (const ScheduledAction& scheduled : plan.round.actions) {
    auto action =
        std::find_if(scene.request.actions.begin(), scene.request.actions.end(),
                     [&](const PickPlaceAction& a) { return a.subtask_id == scheduled.subtask_id; });
    if (action == scene.request.actions.end()) {
      return absl::InternalError(
          absl::StrCat("plan names subtask ", scheduled.subtask_id, " without an action"));
    }
    const tasks::TaskObject* object = tasks::FindObject(scene.episode, action->pick_object_id);
    if (object == nullptr) {
      return absl::InternalError(absl::StrCat("subtask ", scheduled.subtask_id, " picks an unknown object"));
    }
    // The object turns with the tool; its grasp point ends at the release position.
    auto relay = plan.relay_actions.find(scheduled.subtask_id);
    const PickPlaceAction& executed = relay != plan.relay_actions.end() ? relay->second : *action;
    const tasks::ObjectPose3 before = scene.poses.count(object->id) > 0
                                          ? scene.poses.at(object->id)
                                          : tasks::PoseFromSe2(object->pose, object->z_m);
    const double yaw = tasks::YawOf(before.orientation) + executed.place_yaw_rad - executed.pick_yaw_rad;
    const Eigen::Vector3d grasp_local(object->grasp_point_m.x(), object->grasp_point_m.y(), object->height_m);
    const Eigen::Vector3d origin =
        executed.place_position_m - Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * grasp_local;
    domain::Se2Pose pose;
    pose.x_m = origin.x();
    pose.y_m = origin.y();
    pose.yaw_rad = yaw;
    next.poses[object->id] = tasks::PoseFromSe2(pose, origin.z());
    if (relay == plan.relay_actions.end()) next.request.done.push_back(scheduled.subtask_id);
  }
  if (next.finished()) {
    next.request.actions.clear();
    return next;
  }
  if (absl::Status status = BuildRequest(planner, &next); !status.ok()) return status;
  return next;
}

}  // namespace exs2d::coordinator::testing
