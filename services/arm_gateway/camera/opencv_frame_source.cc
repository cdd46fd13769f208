#include "services/arm_gateway/camera/opencv_frame_source.h"

#include <time.h>

#include "absl/strings/str_cat.h"

namespace exs2d::arm_gateway::camera {

absl::StatusOr<std::unique_ptr<OpenCvFrameSource>> OpenCvFrameSource::Open(const std::string& device, int width_px,
                                                                           int height_px, bool depth) {
  std::unique_ptr<OpenCvFrameSource> source(new OpenCvFrameSource(device));
  try {
    if (!source->capture_.open(device, cv::CAP_V4L2)) {
      return absl::UnavailableError(absl::StrCat("camera device ", device, ": cannot be opened (V4L2)"));
    }
    if (depth) {
      source->capture_.set(cv::CAP_PROP_FOURCC, cv::VideoWriter::fourcc('Z', '1', '6', ' '));
      source->capture_.set(cv::CAP_PROP_CONVERT_RGB, 0);
    }
    source->capture_.set(cv::CAP_PROP_FRAME_WIDTH, width_px);
    source->capture_.set(cv::CAP_PROP_FRAME_HEIGHT, height_px);
    // The newest frame, not one queued seconds ago.
    source->capture_.set(cv::CAP_PROP_BUFFERSIZE, 1);
    const int width = static_cast<int>(source->capture_.get(cv::CAP_PROP_FRAME_WIDTH));
    const int height = static_cast<int>(source->capture_.get(cv::CAP_PROP_FRAME_HEIGHT));
    if (width != width_px || height != height_px) {
      return absl::UnavailableError(absl::StrCat("camera device ", device, ": delivers ", width, "x", height,
                                                 ", the cell file says ", width_px, "x", height_px));
    }
  } catch (const cv::Exception& e) {
    return absl::UnavailableError(absl::StrCat("camera device ", device, ": ", e.what()));
  }
  return source;
}

absl::StatusOr<TimedImage> OpenCvFrameSource::Grab() {
  TimedImage frame;
  try {
    if (!capture_.read(frame.image) || frame.image.empty()) {
      return absl::UnavailableError(absl::StrCat("camera device ", device_, ": no frame"));
    }
    const double buffer_ms = capture_.get(cv::CAP_PROP_POS_MSEC);
    timespec monotonic{};
    clock_gettime(CLOCK_MONOTONIC, &monotonic);
    const absl::Time now = absl::Now();
    if (buffer_ms > 0.0) {
      const double now_ms = monotonic.tv_sec * 1e3 + monotonic.tv_nsec * 1e-6;
      frame.exposure_time = now - absl::Milliseconds(now_ms - buffer_ms);
    } else {
      frame.exposure_time = now;
    }
  } catch (const cv::Exception& e) {
    return absl::UnavailableError(absl::StrCat("camera device ", device_, ": ", e.what()));
  }
  return frame;
}

}  // namespace exs2d::arm_gateway::camera
