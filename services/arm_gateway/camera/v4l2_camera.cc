#include "services/arm_gateway/camera/v4l2_camera.h"

#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "services/arm_gateway/camera/temporal_median.h"

namespace exs2d::arm_gateway::camera {

absl::StatusOr<std::unique_ptr<V4l2Camera>> V4l2Camera::Create(const V4l2CameraOptions& options,
                                                               std::unique_ptr<FrameSource> color,
                                                               std::unique_ptr<FrameSource> depth) {
  if (color == nullptr || depth == nullptr) return absl::InvalidArgumentError("v4l2 camera: missing frame source");
  if (options.median_frames < 1 || options.median_frames > 15) {
    return absl::InvalidArgumentError(
        absl::StrCat("camera.driver.median_frames: must be in 1..15, got ", options.median_frames));
  }
  if (options.max_frame_age <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("camera.driver.max_frame_age_s: must be > 0");
  }

  ASSIGN_OR_RETURN(DepthRegistration registration,
                   DepthRegistration::Create(options.depth, options.color.intrinsics, options.depth_in_color,
                                             options.depth_scale_m));
  return std::unique_ptr<V4l2Camera>(
      new V4l2Camera(options, std::move(registration), std::move(color), std::move(depth)));
}

absl::StatusOr<TimedImage> V4l2Camera::GrabFresh(FrameSource& source, std::optional<absl::Time>* last) {
  ASSIGN_OR_RETURN(TimedImage frame, source.Grab());
  const absl::Time now = options_.clock ? options_.clock() : absl::Now();
  if (last->has_value() && frame.exposure_time <= **last) {
    return absl::UnavailableError(absl::StrCat("camera device ", source.device(),
                                               ": no new frame (the newest was already returned)"));
  }
  const absl::Duration age = now - frame.exposure_time;
  if (age > options_.max_frame_age) {
    return absl::UnavailableError(absl::StrCat("camera device ", source.device(), ": the newest frame is ",
                                               absl::FormatDuration(age), " old (limit ",
                                               absl::FormatDuration(options_.max_frame_age), ")"));
  }
  *last = frame.exposure_time;
  return frame;
}

absl::StatusOr<CapturedFrame> V4l2Camera::Capture() {
  absl::MutexLock lock(&mu_);
  std::vector<cv::Mat> depth_frames;
  for (int i = 0; i < options_.median_frames; ++i) {
    ASSIGN_OR_RETURN(TimedImage depth, GrabFresh(*depth_, &last_depth_));
    if (depth.image.type() != CV_16UC1) {
      return absl::DataLossError(absl::StrCat("camera device ", depth_->device(),
                                              ": depth frame is not 16-bit single channel (Z16)"));
    }
    depth_frames.push_back(std::move(depth.image));
  }
  ASSIGN_OR_RETURN(TimedImage color, GrabFresh(*color_, &last_color_));
  if (color.image.type() != CV_8UC3 || color.image.cols != options_.color.intrinsics.width_px ||
      color.image.rows != options_.color.intrinsics.height_px) {
    return absl::DataLossError(absl::StrCat(
        "camera device ", color_->device(), ": colour frame is ", color.image.cols, "x", color.image.rows,
        " type ", color.image.type(), ", expected ", options_.color.intrinsics.width_px, "x",
        options_.color.intrinsics.height_px, " 8-bit BGR"));
  }
  ASSIGN_OR_RETURN(cv::Mat depth_raw, TemporalMedianDepth(depth_frames));
  absl::StatusOr<cv::Mat> registered = registration_.Register(depth_raw);
  if (!registered.ok()) {
    return absl::DataLossError(absl::StrCat("camera device ", depth_->device(), ": ", registered.status().message()));
  }
  CapturedFrame frame;
  cv::cvtColor(color.image, frame.color_rgb8, cv::COLOR_BGR2RGB);
  frame.depth_m = std::move(*registered);
  SetCamera(options_.color, &frame);
  frame.capture_time = color.exposure_time;
  return frame;
}

}  // namespace exs2d::arm_gateway::camera
