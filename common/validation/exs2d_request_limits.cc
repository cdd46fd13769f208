#include "common/validation/exs2d_request_limits.h"

#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

#include "absl/strings/str_cat.h"

namespace exs2d::validation {
namespace {

constexpr double kTwoPi = 6.283185307179586;

FieldLimit Bytes(size_t max, std::string why = "") {
  FieldLimit limit;
  limit.max_bytes = max;
  limit.why = std::move(why);
  return limit;
}

FieldLimit Count(size_t max, std::string why = "") {
  FieldLimit limit;
  limit.max_count = max;
  limit.why = std::move(why);
  return limit;
}

FieldLimit CountAndBytes(size_t max_count, size_t max_bytes, std::string why = "") {
  FieldLimit limit = Count(max_count, std::move(why));
  limit.max_bytes = max_bytes;
  return limit;
}

FieldLimit Range(double min, double max, std::string why = "") {
  FieldLimit limit;
  limit.min = min;
  limit.max = max;
  limit.why = std::move(why);
  return limit;
}

// Sizes of boxes and objects: a cell is about a meter across.
constexpr double kMaxExtentM = 10.0;
constexpr size_t kIdBytes = 128;
constexpr size_t kNameBytes = 64;
constexpr size_t kInstructionBytes = 4096;
constexpr size_t kReasonBytes = 1024;
constexpr size_t kMaxSubtasks = 64;   // services/coordinator/scheduling/schedule.h kMaxSchedulingTasks
constexpr size_t kMaxArms = 8;        // common/robot/cell_collision_checker.cc kMaxArms
constexpr size_t kMaxJoints = 16;
constexpr size_t kMaxObjects = 128;   // common/robot/cell_collision_checker.cc kMaxShapes
constexpr size_t kMaxObstacles = 256;
constexpr size_t kMaxWaypoints = 20000;

}  // namespace

DefaultLimits Exs2dDefaultLimits() { return DefaultLimits{}; }

LimitTable::Entries Exs2dLimitEntries() {
  const std::string c = "exs2d.common.v1.";
  const std::string arm = "exs2d.arm.v1.";
  const std::string ground = "exs2d.grounding.v1.";
  const std::string sub = "exs2d.subtask.v1.";
  const std::string coord = "exs2d.coordination.v1.";
  const std::string orch = "exs2d.orchestrator.v1.";
  return {
      // common.v1: geometry
      {c + "Pose.frame", Bytes(kNameBytes)},
      {c + "Se2Pose.frame", Bytes(kNameBytes)},
      {c + "Se2Pose.yaw_rad",
       Range(-kTwoPi, kTwoPi, "radians; (-pi, pi] expected, one turn either way accepted")},
      {c + "Box.id", Bytes(kIdBytes)},
      {c + "Box.size_m.x", Range(0, kMaxExtentM, "box edge, meters")},
      {c + "Box.size_m.y", Range(0, kMaxExtentM, "box edge, meters")},
      {c + "Box.size_m.z", Range(0, kMaxExtentM, "box edge, meters")},
      // common.v1: images and observations
      {c + "Image.data", Bytes(32 * 1024 * 1024, "pixels; a 1920x1080 float depth map is 8.3 MB")},
      {c + "CameraIntrinsics.depth_min_m", Range(0, 100)},
      {c + "CameraIntrinsics.depth_max_m", Range(0, 100)},
      {c + "Observation.cell_id", Bytes(kIdBytes)},
      {c + "Observation.world_id", Bytes(kIdBytes)},
      // common.v1: scenes
      {c + "SceneObject.id", Bytes(kIdBytes)},
      {c + "SceneObject.color", Bytes(kNameBytes)},
      {c + "SceneObject.label", Bytes(kNameBytes)},
      {c + "SceneObject.top_height_m", Range(0, kMaxExtentM, "above the table, meters")},
      {c + "SceneObject.size_m.x", Range(0, kMaxExtentM, "object extent, meters")},
      {c + "SceneObject.size_m.y", Range(0, kMaxExtentM, "object extent, meters")},
      {c + "SceneObject.size_m.z", Range(0, kMaxExtentM, "object extent, meters")},
      {c + "SceneObject.yaw_symmetry_rad", Range(0, kTwoPi, "radians; 0 unknown")},
      {c + "SceneDescription.objects",
       Count(kMaxObjects, "objects of one scene; the collision model holds 128 shapes")},
      {c + "SceneDescription.text", Bytes(16384)},
      // common.v1: subtasks
      {c + "ObjectRef.object_id", Bytes(kIdBytes)},
      {c + "ObjectRef.color", Bytes(kNameBytes)},
      {c + "ObjectRef.label", Bytes(kNameBytes)},
      {c + "ObjectRef.description", Bytes(256)},
      {c + "Subtask.id", Bytes(kIdBytes)},
      {c + "Subtask.text", Bytes(kReasonBytes)},
      {c + "Subtask.predecessors", CountAndBytes(kMaxSubtasks, kIdBytes)},
      {c + "Subtask.simultaneity_group", Bytes(kIdBytes)},
      {c + "SubtaskDag.subtasks", Count(kMaxSubtasks, "the coordinator schedules at most 64 subtasks")},
      {c + "GroundedAction.subtask_id", Bytes(kIdBytes)},
      {c + "GroundedAction.place_yaw_rad", Range(-kTwoPi, kTwoPi, "radians")},
      {c + "GroundedAction.confidence", Range(0, 1, "a probability")},
      {c + "GroundedAction.object_height_m", Range(0, 2, "a picked object, meters")},
      {c + "GroundedAction.object_size_x_m", Range(0, 2, "a picked object, meters")},
      {c + "GroundedAction.object_size_y_m", Range(0, 2, "a picked object, meters")},
      // common.v1: arms and trajectories
      {c + "ArmFault.reason", Bytes(kReasonBytes)},
      {c + "ArmState.name", Bytes(kNameBytes)},
      {c + "ArmState.joint_names", CountAndBytes(kMaxJoints, kNameBytes)},
      {c + "ArmState.joint_positions_rad", Count(kMaxJoints)},
      {c + "ArmState.joint_velocities_rad_per_s", Count(kMaxJoints)},
      {c + "ArmState.held_object_id", Bytes(kIdBytes)},
      {c + "JointTrajectoryPoint.time_from_start_s", Range(0, 3600, "seconds on the round clock")},
      {c + "JointTrajectoryPoint.positions_rad", Count(kMaxJoints)},
      {c + "JointTrajectoryPoint.velocities_rad_per_s", Count(kMaxJoints)},
      {c + "GripperEvent.time_from_start_s", Range(0, 3600, "seconds on the round clock")},
      {c + "ArmTrajectory.arm", Bytes(kNameBytes)},
      {c + "ArmTrajectory.joint_names", CountAndBytes(kMaxJoints, kNameBytes)},
      {c + "ArmTrajectory.points", Count(kMaxWaypoints, "waypoints of one arm in one round")},
      {c + "ArmTrajectory.gripper_events", Count(64)},
      {c + "ArmTrajectory.subtask_id", Bytes(kIdBytes)},
      {c + "ArmTrajectory.pick_object_id", Bytes(kIdBytes)},
      {c + "ArmTrajectory.place_object_id", Bytes(kIdBytes)},
      {c + "DualArmTrajectory.arms", Count(kMaxArms)},
      {c + "DualArmTrajectory.duration_s", Range(0, 3600, "seconds")},
      // arm.v1
      {arm + "ListArmsRequest.world_id", Bytes(kIdBytes)},
      {arm + "GetArmStateRequest.world_id", Bytes(kIdBytes)},
      {arm + "GetArmStateRequest.arm", Bytes(kNameBytes)},
      {arm + "CaptureRequest.world_id", Bytes(kIdBytes)},
      {arm + "ExecuteRoundRequest.world_id", Bytes(kIdBytes)},
      {arm + "ExecuteRoundRequest.round_id", Bytes(256)},
      {arm + "ExecuteRoundRequest.settle_timeout_s", Range(0, 600, "seconds")},
      {arm + "ExecuteRoundRequest.scene_objects",
       Count(kMaxObjects, "objects of one scene; the collision model holds 128 shapes")},
      {arm + "StopRequest.world_id", Bytes(kIdBytes)},
      {arm + "StopRequest.reason", Bytes(kReasonBytes)},
      {arm + "ResetFaultRequest.world_id", Bytes(kIdBytes)},
      {arm + "ResetFaultRequest.arm", Bytes(kNameBytes)},
      {arm + "GetCellModelRequest.world_id", Bytes(kIdBytes)},
      {arm + "CreateWorldRequest.world_id", Bytes(kIdBytes)},
      {arm + "DeleteWorldRequest.world_id", Bytes(kIdBytes)},
      {arm + "ResetWorldRequest.world_id", Bytes(kIdBytes)},
      {arm + "ResetWorldRequest.family", Bytes(kNameBytes)},
      {arm + "EvaluateWorldRequest.world_id", Bytes(kIdBytes)},
      // grounding.v1
      {ground + "ComputeHeightmapRequest.pixel_size_m", Range(0, 1, "meters per pixel; 0 = default")},
      {ground + "DetectRequest.queries", CountAndBytes(64, 256, "the proto's own bound")},
      {ground + "DetectRequest.min_score", Range(0, 1)},
      {ground + "GroundSubtaskRequest.instruction", Bytes(kInstructionBytes)},
      {ground + "GroundSubtaskRequest.observation_id", Bytes(kIdBytes)},
      // subtask.v1
      {sub + "GenerateSubtasksRequest.instruction", Bytes(kInstructionBytes)},
      {sub + "InferPrecedenceRequest.subtasks", Count(kMaxSubtasks)},
      {sub + "InferPrecedenceRequest.instruction", Bytes(kInstructionBytes)},
      // coordination.v1
      {coord + "ComputeLevelsRequest.done_subtask_ids", CountAndBytes(kMaxSubtasks, kIdBytes)},
      {coord + "PlanRoundRequest.done_subtask_ids", CountAndBytes(kMaxSubtasks, kIdBytes)},
      {coord + "PlanRoundRequest.actions", Count(2 * kMaxSubtasks, "ready subtasks and their successors")},
      {coord + "PlanRoundRequest.arms", Count(kMaxArms)},
      {coord + "PlanRoundRequest.excluded_arms", CountAndBytes(kMaxArms, kNameBytes)},
      {coord + "PlanRoundRequest.obstacles", Count(kMaxObstacles)},
      {coord + "PlanRoundRequest.planning_time_s", Range(0, 600, "seconds; 0 = server default")},
      {coord + "PlanScheduleRequest.done_subtask_ids", CountAndBytes(kMaxSubtasks, kIdBytes)},
      {coord + "PlanScheduleRequest.actions", Count(2 * kMaxSubtasks)},
      {coord + "PlanScheduleRequest.arms", Count(kMaxArms)},
      // orchestrator.v1
      {orch + "SimEpisode.family", Bytes(kNameBytes, "task family names are short")},
      {orch + "TaskOptions.deadline_s", Range(0, 86400, "seconds; 0 = server default")},
      {orch + "ExecuteTaskRequest.instruction", Bytes(kInstructionBytes)},
      {orch + "ExecuteTaskRequest.cell_id", Bytes(kIdBytes)},
      {orch + "ExecuteTaskRequest.client_request_id", Bytes(256)},
      {orch + "WatchTaskRequest.task_id", Bytes(kIdBytes)},
      {orch + "GetTaskRequest.task_id", Bytes(kIdBytes)},
      {orch + "ListTasksRequest.page_token", Bytes(512)},
      {orch + "CancelTaskRequest.task_id", Bytes(kIdBytes)},
      {orch + "CancelTaskRequest.reason", Bytes(kReasonBytes)},
      {orch + "DeleteTaskRequest.task_id", Bytes(kIdBytes)},
  };
}

absl::StatusOr<std::shared_ptr<const LimitTable>> Exs2dRequestLimits(bool require_all_keys) {
  return LimitTable::Create(Exs2dDefaultLimits(), Exs2dLimitEntries(), require_all_keys);
}

std::shared_ptr<const RequestValidator> Exs2dRequestValidator() {
  static const std::shared_ptr<const RequestValidator>* const validator = [] {
    absl::StatusOr<std::shared_ptr<const LimitTable>> table = Exs2dRequestLimits();
    if (!table.ok()) {
      // The table is the program's own constant, and its unit test resolves it whole: this is a build bug.
      std::fprintf(stderr, "exs2d request limits: %s\n", std::string(table.status().message()).c_str());
      std::abort();
    }
    return new std::shared_ptr<const RequestValidator>(std::make_shared<RequestValidator>(*std::move(table)));
  }();
  return *validator;
}

}  // namespace exs2d::validation
