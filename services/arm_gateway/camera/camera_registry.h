// Builds the cell's camera from the cell file's camera block (CONVENTIONS: implementations registered by
// name, chosen by config): `camera.driver.type` picks v4l2, librealsense (only in builds that found
// librealsense2; CameraDriverNames() lists what this build has) or replay; `camera.driver.record_folder`
// wraps the camera in a RecordingCamera. CameraModelFromCell gives the colour intrinsics and the camera pose
// of the cell file.
//
// The drivers sit in a BackendRegistry (common/service/backend_registry.h), the shape every service's
// backends share, so a driver this build lacks is refused like an unknown backend anywhere:
//   INVALID_ARGUMENT "config key 'camera.driver.type': unknown camera driver 'librealsense' (known: v4l2,
//   replay); this binary was built without librealsense2 (not found at configure time)"
//
// Thread-safety: pure functions. Status codes: FAILED_PRECONDITION when the cell has no camera.driver (naming
// the key); that INVALID_ARGUMENT for a driver this build lacks; what the driver's Create returns otherwise
// (UNAVAILABLE for a device that cannot be opened).
#ifndef EXS2D_SERVICES_ARM_GATEWAY_CAMERA_CAMERA_REGISTRY_H_
#define EXS2D_SERVICES_ARM_GATEWAY_CAMERA_CAMERA_REGISTRY_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/cell/cell_config.h"
#include "services/arm_gateway/camera/camera.h"

namespace exs2d::arm_gateway::camera {

CameraModel CameraModelFromCell(const cell::CameraConfig& config);

std::vector<std::string> CameraDriverNames();

absl::StatusOr<std::unique_ptr<Camera>> MakeCamera(const cell::CameraConfig& config);

}  // namespace exs2d::arm_gateway::camera

#endif  // EXS2D_SERVICES_ARM_GATEWAY_CAMERA_CAMERA_REGISTRY_H_
