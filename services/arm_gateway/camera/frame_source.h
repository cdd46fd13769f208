// One video stream of a camera (a V4L2 device), the narrow seam under V4l2Camera: the OpenCV implementation
// (OpenCvFrameSource) reads a real device; tests inject frames through their own FrameSource.
//
// Grab returns the newest frame with the time it was exposed (the driver's buffer timestamp where the device
// gives one, else the time the read returned) and the device's name for messages.
//
// Thread-safety: not thread-safe; V4l2Camera calls it under its own lock.
// Status codes of Grab: UNAVAILABLE naming the device when no frame can be read.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_CAMERA_FRAME_SOURCE_H_
#define EXS2D_SERVICES_ARM_GATEWAY_CAMERA_FRAME_SOURCE_H_

#include <string>

#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace exs2d::arm_gateway::camera {

struct TimedImage {
  cv::Mat image;
  absl::Time exposure_time;
};

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  virtual const std::string& device() const = 0;
  virtual absl::StatusOr<TimedImage> Grab() = 0;
};

}  // namespace exs2d::arm_gateway::camera

#endif  // EXS2D_SERVICES_ARM_GATEWAY_CAMERA_FRAME_SOURCE_H_
