// Camera "librealsense": an Intel RealSense camera (the paper's D455) through the RealSense SDK, using the
// SDK's own depth-to-colour alignment (rs2::align) and the intrinsics and depth scale the device reports (the
// cell file's intrinsics are only checked for the image size; its camera pose is used). Compiled only when
// CMake finds librealsense2 (EXS2D_HAVE_LIBREALSENSE); it is not a Debian 12 package — see this folder's
// README for installing it.
//
// Not compiled or exercised in this repository's CI (no librealsense2 there).
//
// Thread-safety: Capture is serialized by an internal mutex.
// Status codes: Create: UNAVAILABLE when no device (or not the one with `serial`) is connected or the streams
// cannot start. Capture: UNAVAILABLE naming the device when no new frameset comes within 1 s or the frame
// number did not advance.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_CAMERA_REALSENSE_CAMERA_H_
#define EXS2D_SERVICES_ARM_GATEWAY_CAMERA_REALSENSE_CAMERA_H_

#include <librealsense2/rs.hpp>
#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/synchronization/mutex.h"
#include "services/arm_gateway/camera/camera.h"

namespace exs2d::arm_gateway::camera {

class RealsenseCamera final : public Camera {
 public:
  static absl::StatusOr<std::unique_ptr<RealsenseCamera>> Create(const std::string& serial,
                                                                 const CameraModel& cell_camera);
  ~RealsenseCamera() override;

  absl::string_view driver_name() const override { return "librealsense"; }
  absl::StatusOr<CapturedFrame> Capture() override;

 private:
  RealsenseCamera() : align_(RS2_STREAM_COLOR) {}

  std::string device_;
  CameraModel model_;
  double depth_scale_m_ = 0.001;
  absl::Mutex mu_;
  rs2::pipeline pipeline_;
  rs2::align align_;
  unsigned long long last_frame_number_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace exs2d::arm_gateway::camera

#endif  // EXS2D_SERVICES_ARM_GATEWAY_CAMERA_REALSENSE_CAMERA_H_
