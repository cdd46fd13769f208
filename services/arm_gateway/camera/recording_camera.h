// "record" mode: wraps any Camera and writes every frame it captures to a session folder (session_folder.h)
// before returning it, so a lab session can be replayed later with the `replay` camera. Chosen by
// `camera.driver.record_folder` in the cell file (any driver type).
//
// Thread-safety: Capture is serialized by an internal mutex.
// Status codes: Create: what SessionWriter::Create returns (FAILED_PRECONDITION for a folder that already holds a
// session). Capture: the wrapped camera's error; INTERNAL naming the path when the frame cannot be written (the
// recording must not silently miss frames).
#ifndef EXS2D_SERVICES_ARM_GATEWAY_CAMERA_RECORDING_CAMERA_H_
#define EXS2D_SERVICES_ARM_GATEWAY_CAMERA_RECORDING_CAMERA_H_

#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "services/arm_gateway/camera/camera.h"
#include "services/arm_gateway/camera/session_folder.h"

namespace exs2d::arm_gateway::camera {

class RecordingCamera final : public Camera {
 public:
  static absl::StatusOr<std::unique_ptr<RecordingCamera>> Create(std::unique_ptr<Camera> camera,
                                                                 const std::string& folder,
                                                                 double depth_scale_m = 0.001);

  absl::string_view driver_name() const override { return camera_->driver_name(); }
  absl::StatusOr<CapturedFrame> Capture() override;

 private:
  RecordingCamera(std::unique_ptr<Camera> camera, std::unique_ptr<SessionWriter> writer)
      : camera_(std::move(camera)), writer_(std::move(writer)) {}

  const std::unique_ptr<Camera> camera_;
  absl::Mutex mu_;
  std::unique_ptr<SessionWriter> writer_ ABSL_GUARDED_BY(mu_);
};

}  // namespace exs2d::arm_gateway::camera

#endif  // EXS2D_SERVICES_ARM_GATEWAY_CAMERA_RECORDING_CAMERA_H_
