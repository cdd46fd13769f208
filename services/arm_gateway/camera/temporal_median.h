// Per-pixel temporal median of raw depth frames (the D455's depth flickers a few millimetres frame to frame and
// drops pixels at edges): the median of the valid (non-zero) samples of each pixel over the frames given; a
// pixel valid in fewer than half of the frames is 0 (invalid), so a flickering edge does not survive.
//
// Units: CV_16UC1 raw depth in and out (no scale applied). An even count of valid samples takes the lower
// middle one (a value that was actually measured).
//
// Thread-safety: a pure function.
// Status codes: INVALID_ARGUMENT for no frames; DATA_LOSS for frames that are not CV_16UC1 of one size.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_CAMERA_TEMPORAL_MEDIAN_H_
#define EXS2D_SERVICES_ARM_GATEWAY_CAMERA_TEMPORAL_MEDIAN_H_

#include <vector>

#include <opencv2/core.hpp>

#include "absl/status/statusor.h"

namespace exs2d::arm_gateway::camera {

absl::StatusOr<cv::Mat> TemporalMedianDepth(const std::vector<cv::Mat>& frames);

}  // namespace exs2d::arm_gateway::camera

#endif  // EXS2D_SERVICES_ARM_GATEWAY_CAMERA_TEMPORAL_MEDIAN_H_
