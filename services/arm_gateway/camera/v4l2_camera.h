// Camera "v4l2": an RGB-D camera exposing its colour and depth streams as two V4L2 video devices (a RealSense
// D455 over UVC: colour YUYV/MJPG, depth Z16), read through FrameSources (OpenCvFrameSource on real devices).
//
// Capture: grabs `median_frames` depth frames and one colour frame (after them, so the colour is the newest),
// checks each is fresh — its exposure time later than the last one returned from that device (a device that
// keeps handing out the same buffer is stuck) and at most `max_frame_age` old — takes the temporal median of the
// depth (temporal_median.h), registers it into the colour frame (depth_registration.h, scale and extrinsic
// from the cell file) and converts the colour to RGB. capture_time is the colour frame's exposure time.
//
// Units and frames: see camera.h; intrinsics, depth scale and depth-to-colour extrinsic from the cell file's
// camera block (CameraDriverConfig).
//
// Thread-safety: Capture is serialized by an internal mutex.
// Status codes: Create: INVALID_ARGUMENT (bad intrinsics, scale, median_frames). Capture: UNAVAILABLE naming the
// device for a missing, repeated or stale frame; DATA_LOSS for a wrong size or pixel format.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_CAMERA_V4L2_CAMERA_H_
#define EXS2D_SERVICES_ARM_GATEWAY_CAMERA_V4L2_CAMERA_H_

#include <functional>
#include <memory>
#include <optional>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "services/arm_gateway/camera/camera.h"
#include "services/arm_gateway/camera/depth_registration.h"
#include "services/arm_gateway/camera/frame_source.h"

namespace exs2d::arm_gateway::camera {

struct V4l2CameraOptions {
  CameraModel color;  // Colour intrinsics (= the CameraModel reported) and the camera pose in the world.
  geometry::CameraIntrinsics depth;  // The depth stream's pinhole; its depth range is unused.
  Eigen::Isometry3d depth_in_color = Eigen::Isometry3d::Identity();
  double depth_scale_m = 0.001;
  int median_frames = 1;  // 1..15.
  absl::Duration max_frame_age = absl::Milliseconds(500);
  std::function<absl::Time()> clock;  // Empty = absl::Now (tests inject one).
};

class V4l2Camera final : public Camera {
 public:
  static absl::StatusOr<std::unique_ptr<V4l2Camera>> Create(const V4l2CameraOptions& options,
                                                            std::unique_ptr<FrameSource> color,
                                                            std::unique_ptr<FrameSource> depth);

  absl::string_view driver_name() const override { return "v4l2"; }
  absl::StatusOr<CapturedFrame> Capture() override;

 private:
  V4l2Camera(const V4l2CameraOptions& options, DepthRegistration registration, std::unique_ptr<FrameSource> color,
             std::unique_ptr<FrameSource> depth)
      : options_(options), registration_(std::move(registration)), color_(std::move(color)),
        depth_(std::move(depth)) {}

  // Grab from `source`, refusing a frame not newer than `*last` or older than max_frame_age.
  absl::StatusOr<TimedImage> GrabFresh(FrameSource& source, std::optional<absl::Time>* last)
      ABSL_EXCLUSIVE_LOCKS_REQUIRED(mu_);

  const V4l2CameraOptions options_;
  const DepthRegistration registration_;
  absl::Mutex mu_;
  std::unique_ptr<FrameSource> color_ ABSL_GUARDED_BY(mu_);
  std::unique_ptr<FrameSource> depth_ ABSL_GUARDED_BY(mu_);
  std::optional<absl::Time> last_color_ ABSL_GUARDED_BY(mu_);
  std::optional<absl::Time> last_depth_ ABSL_GUARDED_BY(mu_);
};

}  // namespace exs2d::arm_gateway::camera

#endif  // EXS2D_SERVICES_ARM_GATEWAY_CAMERA_V4L2_CAMERA_H_
