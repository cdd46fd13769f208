#include "tools/kinesthetic/kinesthetic_recorder.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"

namespace exs2d::kinesthetic {
namespace {

demos::DemoPose PoseOf(const Eigen::Isometry3d& tool_in_world, const std::string& object_id) {
  demos::DemoPose pose;
  pose.position_m = tool_in_world.translation();
  const Eigen::Vector3d x = tool_in_world.linear().col(0);
  pose.yaw_rad = std::atan2(x.y(), x.x());
  pose.object_id = object_id;
  return pose;
}

}  // namespace

absl::StatusOr<std::unique_ptr<KinestheticRecorder>> KinestheticRecorder::Create(
    const KinestheticRecorderOptions& options, arm_gateway::elephant::Pro630Client* controller,
    arm_gateway::camera::Camera* camera, demos::DemoWriter* writer) {
  if (controller == nullptr || camera == nullptr || writer == nullptr) {
    return absl::InvalidArgumentError("kinesthetic recorder: needs a controller, a camera and a dataset writer");
  }
  if (!options.tool_pose_in_base) return absl::InvalidArgumentError("tool_pose_in_base: required (the arm's FK)");
  return std::unique_ptr<KinestheticRecorder>(new KinestheticRecorder(options, controller, camera, writer));
}

absl::StatusOr<Eigen::Isometry3d> KinestheticRecorder::ToolPose() {
  ASSIGN_OR_RETURN(Eigen::VectorXd joints, controller_->GetAngles());
  return options_.base_in_world * options_.tool_pose_in_base(joints);
}

absl::Status KinestheticRecorder::BeginEpisode(const std::string& id, const std::string& family,
                                               const std::string& instruction) {
  if (in_episode_) return absl::FailedPreconditionError("an episode is open; end it first");
  RETURN_IF_ERROR(controller_->SetFreeMove(true));
  in_episode_ = true;
  header_written_ = false;
  episode_id_ = id;
  family_ = family;
  instruction_ = instruction;
  step_index_ = 0;
  pending_.reset();
  return absl::OkStatus();
}

absl::Status KinestheticRecorder::MarkPick(const domain::ObjectRef& object, const std::string& subtask_text) {
  if (!in_episode_) return absl::FailedPreconditionError("MarkPick outside an episode");
  ASSIGN_OR_RETURN(arm_gateway::CapturedFrame frame, camera_->Capture());
  ASSIGN_OR_RETURN(Eigen::Isometry3d tool, ToolPose());
  demos::DemoStep step;
  step.index = step_index_;
  step.observation = std::move(frame);
  step.observation.cell_id = options_.cell_id;
  step.subtask.id = absl::StrCat("s", step_index_ + 1);
  step.subtask.text = subtask_text;
  step.subtask.pick = object;
  step.pick = PoseOf(tool, object.object_id);
  pending_ = std::move(step);
  return absl::OkStatus();
}

absl::Status KinestheticRecorder::MarkPlace(const domain::ObjectRef& target) {
  if (!pending_) return absl::FailedPreconditionError("MarkPlace before MarkPick: record the pick first");
  ASSIGN_OR_RETURN(Eigen::Isometry3d tool, ToolPose());
  pending_->subtask.target = target;
  pending_->place = PoseOf(tool, target.object_id);
  // The episode starts in the dataset with its first complete step (a dataset episode has at least one).
  if (!header_written_) {
    demos::EpisodeHeader header;
    header.id = episode_id_;
    header.family = family_;
    header.split = "train";
    header.instruction = instruction_;
    header.cell_id = options_.cell_id;
    header.workspace = options_.workspace;
    header.intrinsics = pending_->observation.intrinsics;
    header.camera_in_world = pending_->observation.camera_in_world;
    RETURN_IF_ERROR(writer_->BeginEpisode(header));
    header_written_ = true;
  }
  RETURN_IF_ERROR(writer_->AddStep(*pending_));
  pending_.reset();
  ++step_index_;
  return absl::OkStatus();
}

absl::Status KinestheticRecorder::EndEpisode() {
  if (!in_episode_) return absl::FailedPreconditionError("no episode is open");
  in_episode_ = false;
  pending_.reset();
  absl::Status ended = header_written_ ? writer_->EndEpisode() : absl::OkStatus();
  absl::Status released = controller_->SetFreeMove(false);
  if (!ended.ok()) return ended;
  return released;
}

}  // namespace exs2d::kinesthetic
