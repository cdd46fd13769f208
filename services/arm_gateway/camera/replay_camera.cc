#include "services/arm_gateway/camera/replay_camera.h"

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"

namespace exs2d::arm_gateway::camera {

absl::StatusOr<std::unique_ptr<ReplayCamera>> ReplayCamera::Create(const std::string& folder, bool loop,
                                                                   const CameraModel& cell_camera) {
  ASSIGN_OR_RETURN(Session session, LoadSession(folder));
  if (session.frames.empty()) {
    return absl::FailedPreconditionError(absl::StrCat("replay session ", folder, ": no frames"));
  }
  const geometry::CameraIntrinsics& recorded = session.intrinsics;
  const geometry::CameraIntrinsics& cell = cell_camera.intrinsics;
  if (recorded.width_px != cell.width_px || recorded.height_px != cell.height_px) {
    return absl::FailedPreconditionError(
        absl::StrCat("replay session ", folder, ": frames are ", recorded.width_px, "x", recorded.height_px,
                     ", the cell file's camera is ", cell.width_px, "x", cell.height_px));
  }
  return std::unique_ptr<ReplayCamera>(new ReplayCamera(std::move(session), loop, cell_camera.pose_world));
}

absl::StatusOr<CapturedFrame> ReplayCamera::Capture() {
  size_t index = 0;
  {
    absl::MutexLock lock(&mu_);
    if (next_ >= session_.frames.size()) {
      if (!loop_) {
        return absl::UnavailableError(absl::StrCat("replay session ", session_.folder, ": all ",
                                                   session_.frames.size(), " frames were played (loop: false)"));
      }
      next_ = 0;
    }
    index = next_++;
  }
  ASSIGN_OR_RETURN(CapturedFrame frame, LoadSessionFrame(session_, index));
  frame.camera_in_world = pose_world_;
  frame.capture_time = absl::Now();
  return frame;
}

}  // namespace exs2d::arm_gateway::camera
