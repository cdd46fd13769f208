// Camera "replay": plays back a recorded session folder (session_folder.h) frame by frame, so the hardware path
// (the elephant backend, the orchestrator's loop) runs end to end on recorded frames. Each Capture returns the
// next frame; after the last one it starts again (`loop`) or answers UNAVAILABLE naming the folder.
//
// The intrinsics are the session's (the camera that recorded them); the camera pose is the cell file's.
// capture_time is the time of the Capture call (the replayed frame stands for "now"); the recorded exposure
// time is only in the session file.
//
// Thread-safety: Capture is serialized by an internal mutex.
// Status codes: Create: what LoadSession returns, FAILED_PRECONDITION for a session without frames or whose
// image size differs from the cell file's camera. Capture: UNAVAILABLE at the end without `loop`; DATA_LOSS for
// an unreadable frame.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_CAMERA_REPLAY_CAMERA_H_
#define EXS2D_SERVICES_ARM_GATEWAY_CAMERA_REPLAY_CAMERA_H_

#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "services/arm_gateway/camera/camera.h"
#include "services/arm_gateway/camera/session_folder.h"

namespace exs2d::arm_gateway::camera {

class ReplayCamera final : public Camera {
 public:
  // `cell_camera`: the cell file's camera (pose; its size must match the session's).
  static absl::StatusOr<std::unique_ptr<ReplayCamera>> Create(const std::string& folder, bool loop,
                                                              const CameraModel& cell_camera);

  absl::string_view driver_name() const override { return "replay"; }
  absl::StatusOr<CapturedFrame> Capture() override;

  size_t frame_count() const { return session_.frames.size(); }

 private:
  ReplayCamera(Session session, bool loop, const Eigen::Isometry3d& pose_world)
      : session_(std::move(session)), loop_(loop), pose_world_(pose_world) {}

  const Session session_;
  const bool loop_;
  const Eigen::Isometry3d pose_world_;
  absl::Mutex mu_;
  size_t next_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace exs2d::arm_gateway::camera

#endif  // EXS2D_SERVICES_ARM_GATEWAY_CAMERA_REPLAY_CAMERA_H_
