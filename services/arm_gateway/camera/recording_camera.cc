#include "services/arm_gateway/camera/recording_camera.h"

#include "common/status/status_macros.h"

namespace exs2d::arm_gateway::camera {

absl::StatusOr<std::unique_ptr<RecordingCamera>> RecordingCamera::Create(std::unique_ptr<Camera> camera,
                                                                         const std::string& folder,
                                                                         double depth_scale_m) {
  if (camera == nullptr) return absl::InvalidArgumentError("record: no camera to record from");
  ASSIGN_OR_RETURN(std::unique_ptr<SessionWriter> writer, SessionWriter::Create(folder, depth_scale_m));
  return std::unique_ptr<RecordingCamera>(new RecordingCamera(std::move(camera), std::move(writer)));
}

absl::StatusOr<CapturedFrame> RecordingCamera::Capture() {
  absl::MutexLock lock(&mu_);
  ASSIGN_OR_RETURN(CapturedFrame frame, camera_->Capture());
  RETURN_IF_ERROR(writer_->Append(frame));
  return frame;
}

}  // namespace exs2d::arm_gateway::camera
