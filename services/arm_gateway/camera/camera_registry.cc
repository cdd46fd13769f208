#include "services/arm_gateway/camera/camera_registry.h"

#include <functional>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/time/time.h"
#include "common/service/backend_registry.h"
#include "common/status/status_macros.h"
#include "services/arm_gateway/camera/opencv_frame_source.h"
#include "services/arm_gateway/camera/recording_camera.h"
#include "services/arm_gateway/camera/replay_camera.h"
#include "services/arm_gateway/camera/v4l2_camera.h"
#ifdef EXS2D_HAVE_LIBREALSENSE
#include "services/arm_gateway/camera/realsense_camera.h"
#endif

namespace exs2d::arm_gateway::camera {
namespace {

absl::StatusOr<std::unique_ptr<Camera>> MakeV4l2(const cell::CameraConfig& config) {
  const cell::CameraDriverConfig& driver = config.driver;
  V4l2CameraOptions options;
  options.color = CameraModelFromCell(config);
  const geometry::CameraIntrinsics& d = driver.depth_intrinsics;
  options.depth = d;
  options.depth_in_color = driver.depth_in_color;
  options.depth_scale_m = driver.depth_scale_m;
  options.median_frames = driver.median_frames;
  options.max_frame_age = absl::Seconds(driver.max_frame_age_s);
  ASSIGN_OR_RETURN(std::unique_ptr<OpenCvFrameSource> color,
                   OpenCvFrameSource::Open(driver.color_device, options.color.intrinsics.width_px,
                                           options.color.intrinsics.height_px,
                                           /*depth=*/false));
  ASSIGN_OR_RETURN(std::unique_ptr<OpenCvFrameSource> depth,
                   OpenCvFrameSource::Open(driver.depth_device, d.width_px, d.height_px, /*depth=*/true));
  ASSIGN_OR_RETURN(std::unique_ptr<V4l2Camera> camera, V4l2Camera::Create(options, std::move(color), std::move(depth)));
  return std::unique_ptr<Camera>(std::move(camera));
}

absl::StatusOr<std::unique_ptr<Camera>> MakeReplay(const cell::CameraConfig& config) {
  ASSIGN_OR_RETURN(std::unique_ptr<ReplayCamera> camera,
                   ReplayCamera::Create(config.driver.replay_folder, config.driver.replay_loop,
                                        CameraModelFromCell(config)));
  return std::unique_ptr<Camera>(std::move(camera));
}

#ifdef EXS2D_HAVE_LIBREALSENSE
absl::StatusOr<std::unique_ptr<Camera>> MakeRealsense(const cell::CameraConfig& config) {
  ASSIGN_OR_RETURN(std::unique_ptr<RealsenseCamera> camera,
                   RealsenseCamera::Create(config.driver.serial, CameraModelFromCell(config)));
  return std::unique_ptr<Camera>(std::move(camera));
}
#endif

// The camera drivers by name, in the shape every service's backends share
// (common/service/backend_registry.h).
const BackendRegistry<std::unique_ptr<Camera>, cell::CameraConfig>& Registry() {
  static const auto* registry = [] {
    auto* r = new BackendRegistry<std::unique_ptr<Camera>, cell::CameraConfig>("camera driver",
                                                                               "camera.driver.type");
    r->Register("v4l2", MakeV4l2).Register("replay", MakeReplay);
#ifdef EXS2D_HAVE_LIBREALSENSE
    r->Register("librealsense", MakeRealsense);
#endif
    return r;
  }();
  return *registry;
}

}  // namespace

CameraModel CameraModelFromCell(const cell::CameraConfig& config) {
  return CameraModel{config.intrinsics, config.camera_in_world()};
}

std::vector<std::string> CameraDriverNames() { return Registry().names(); }

absl::StatusOr<std::unique_ptr<Camera>> MakeCamera(const cell::CameraConfig& config) {
  if (config.driver.type.empty()) {
    return absl::FailedPreconditionError(
        "camera.driver: the cell file names no camera driver (add camera.driver with type v4l2, librealsense or "
        "replay; see services/arm_gateway/camera/README.md)");
  }
  if (absl::Status known = Registry().CheckKnown(config.driver.type); !known.ok()) {
    if (config.driver.type != "librealsense") return known;
    return absl::InvalidArgumentError(absl::StrCat(
        known.message(), "; this binary was built without librealsense2 (not found at configure time)"));
  }
  ASSIGN_OR_RETURN(std::unique_ptr<Camera> camera, Registry().Create(config.driver.type, config));
  if (config.driver.record_folder.empty()) return camera;
  ASSIGN_OR_RETURN(std::unique_ptr<RecordingCamera> recording,
                   RecordingCamera::Create(std::move(camera), config.driver.record_folder));
  return std::unique_ptr<Camera>(std::move(recording));
}

}  // namespace exs2d::arm_gateway::camera
