// FrameSource on a V4L2 video device through OpenCV's VideoCapture (CAP_V4L2 backend). `depth` opens the device
// for 16-bit Z16 frames (FOURCC "Z16 ", no RGB conversion: CV_16UC1 as the device sends them); otherwise frames
// are converted to BGR (CV_8UC3). The exposure time is the V4L2 buffer timestamp (CAP_PROP_POS_MSEC, on the
// monotonic clock) moved to wall time; a device without one gets the time the read returned.
//
// Never exercised against a real device in this repository's tests (no video device in CI; v4l2loopback is not
// available): the V4l2Camera pipeline above it is tested through injected FrameSources.
//
// Thread-safety: not thread-safe (see FrameSource).
// Status codes: Open: UNAVAILABLE naming the device when it cannot be opened or refuses the size / format.
// Grab: UNAVAILABLE naming the device when no frame comes.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_CAMERA_OPENCV_FRAME_SOURCE_H_
#define EXS2D_SERVICES_ARM_GATEWAY_CAMERA_OPENCV_FRAME_SOURCE_H_

#include <memory>
#include <string>

#include <opencv2/videoio.hpp>

#include "absl/status/statusor.h"
#include "services/arm_gateway/camera/frame_source.h"

namespace exs2d::arm_gateway::camera {

class OpenCvFrameSource final : public FrameSource {
 public:
  static absl::StatusOr<std::unique_ptr<OpenCvFrameSource>> Open(const std::string& device, int width_px,
                                                                 int height_px, bool depth);

  const std::string& device() const override { return device_; }
  absl::StatusOr<TimedImage> Grab() override;

 private:
  explicit OpenCvFrameSource(std::string device) : device_(std::move(device)) {}

  std::string device_;
  cv::VideoCapture capture_;
};

}  // namespace exs2d::arm_gateway::camera

#endif  // EXS2D_SERVICES_ARM_GATEWAY_CAMERA_OPENCV_FRAME_SOURCE_H_
