// The hardware cell's RGB-D camera behind one interface (CONVENTIONS: the folder is the API). Implementations,
// registered by name and chosen by the cell file's `camera.driver.type` (camera_registry.h):
//   v4l2          OpenCV VideoCapture on a colour and a Z16 depth video device (v4l2_camera.h)
//   librealsense  Intel RealSense SDK, only built when librealsense2 is found (realsense_camera.h)
//   replay        a recorded session folder (replay_camera.h; written by RecordingCamera / SessionWriter)
// The simulated cell renders its own frames (backends/sim) and does not use this interface.
//
// Frames and units: the colour image is CV_8UC3 in RGB order; depth is CV_32FC1 in meters along the colour
// camera's optical axis, registered into the colour image (pixel (u, v) of both images is the same ray); 0
// marks pixels without depth. CameraModel carries the colour intrinsics and the camera pose in the world.
//
// Thread-safety: Capture may be called from any thread; implementations serialize calls internally.
//
// Status codes of Capture: UNAVAILABLE naming the device (or folder) when a frame is missing or stale — an
// old frame is never returned as new; DATA_LOSS for a frame of the wrong size or pixel format; INTERNAL for
// an OpenCV failure. Create functions return INVALID_ARGUMENT naming the config key for bad options.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_CAMERA_CAMERA_H_
#define EXS2D_SERVICES_ARM_GATEWAY_CAMERA_CAMERA_H_

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "services/arm_gateway/arm_backend.h"

namespace exs2d::arm_gateway::camera {

class Camera {
 public:
  virtual ~Camera() = default;

  // "v4l2", "librealsense", "replay" (a recording wrapper reports the camera it wraps).
  virtual absl::string_view driver_name() const = 0;

  // One registered RGB-D frame, newer than any frame returned before.
  virtual absl::StatusOr<CapturedFrame> Capture() = 0;
};

}  // namespace exs2d::arm_gateway::camera

#endif  // EXS2D_SERVICES_ARM_GATEWAY_CAMERA_CAMERA_H_
