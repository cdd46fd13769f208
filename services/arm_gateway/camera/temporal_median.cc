#include "services/arm_gateway/camera/temporal_median.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace exs2d::arm_gateway::camera {

absl::StatusOr<cv::Mat> TemporalMedianDepth(const std::vector<cv::Mat>& frames) {
  if (frames.empty()) return absl::InvalidArgumentError("median_frames: no depth frames to take the median of");
  for (size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].type() != CV_16UC1 || frames[i].size() != frames[0].size()) {
      return absl::DataLossError(absl::StrCat("depth frame ", i, " is not CV_16UC1 of ", frames[0].cols, "x",
                                              frames[0].rows));
    }
  }
  if (frames.size() == 1) return frames[0].clone();
  const size_t needed = (frames.size() + 1) / 2;
  cv::Mat out(frames[0].size(), CV_16UC1, cv::Scalar(0));
  std::vector<uint16_t> samples;
  samples.reserve(frames.size());
  for (int v = 0; v < out.rows; ++v) {
    uint16_t* out_row = out.ptr<uint16_t>(v);
    for (int u = 0; u < out.cols; ++u) {
      samples.clear();
      for (const cv::Mat& frame : frames) {
        const uint16_t value = frame.ptr<uint16_t>(v)[u];
        if (value != 0) samples.push_back(value);
      }
      if (samples.size() < needed) continue;
      const size_t middle = (samples.size() - 1) / 2;
      std::nth_element(samples.begin(), samples.begin() + middle, samples.end());
      out_row[u] = samples[middle];
    }
  }
  return out;
}

}  // namespace exs2d::arm_gateway::camera
