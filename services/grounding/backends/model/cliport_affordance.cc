#include "services/grounding/backends/model/cliport_affordance.h"

#include <cmath>
#include <limits>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "services/grounding/backends/model/model_contracts.h"

namespace exs2d::grounding {

Tensor CliportAffordance::RgbdTensor(const cv::Mat& model_input) {
  Tensor t;
  t.name = contract::kRgbd;
  const int rows = model_input.rows, cols = model_input.cols;
  t.shape = {1, 6, rows, cols};
  t.values.resize(static_cast<size_t>(6) * rows * cols);
  const size_t plane = static_cast<size_t>(rows) * cols;
  for (int r = 0; r < rows; ++r) {
    const float* in = model_input.ptr<float>(r);
    for (int c = 0; c < cols; ++c) {
      const size_t at = static_cast<size_t>(r) * cols + c;
      for (int ch = 0; ch < 6; ++ch) {
        const float v = in[c * 6 + ch];
        t.values[ch * plane + at] = ch < 3 ? (v / 255.0f - contract::kRavensColorMean) / contract::kRavensColorStd
                                           : (v - contract::kRavensDepthMean) / contract::kRavensDepthStd;
      }
    }
  }
  return t;
}

cv::Point CliportAffordance::MaskedArgMax(const cv::Mat& map, const cv::Mat& mask, float* value) {
  cv::Point best(-1, -1);
  float best_value = -std::numeric_limits<float>::infinity();
  double sum_r = 0.0, sum_c = 0.0, count = 0.0;
  for (int r = 0; r < map.rows; ++r) {
    const float* m = map.ptr<float>(r);
    const uint8_t* k = mask.ptr<uint8_t>(r);
    for (int c = 0; c < map.cols; ++c) {
      if (!k[c]) continue;
      sum_r += r, sum_c += c, count += 1.0;
      if (m[c] > best_value) best_value = m[c], best = cv::Point(c, r);
    }
  }
  if (value != nullptr) *value = best_value;
  if (best.x < 0) return best;
  // Ties (flat tops, flat floors) resolve to the pixel nearest the mask centroid, the most central choice.
  const double tolerance = 1e-6 * std::max(1.0f, std::abs(best_value));
  const cv::Point2d centroid(sum_c / count, sum_r / count);
  double best_distance = std::numeric_limits<double>::infinity();
  for (int r = 0; r < map.rows; ++r) {
    const float* m = map.ptr<float>(r);
    const uint8_t* k = mask.ptr<uint8_t>(r);
    for (int c = 0; c < map.cols; ++c) {
      if (!k[c] || m[c] < best_value - tolerance) continue;
      const double d = std::hypot(c - centroid.x, r - centroid.y);
      if (d < best_distance) best_distance = d, best = cv::Point(c, r);
    }
  }
  return best;
}

double CliportAffordance::RotationDelta(int bin, int rotations) {
  const double delta = std::remainder(-2.0 * M_PI * bin / rotations, 2.0 * M_PI);
  return delta <= -M_PI + 1e-12 ? M_PI : delta;
}

absl::StatusOr<PickChoice> CliportAffordance::Pick(const Tensor& rgbd, const cv::Mat& model_mask,
                                                   absl::Time deadline) const {
  const int rows = static_cast<int>(rgbd.shape[2]), cols = static_cast<int>(rgbd.shape[3]);
  ASSIGN_OR_RETURN(std::vector<Tensor> outputs, runtime_->Infer(contract::kPick, {rgbd}, {contract::kPickLogits},
                                                                deadline));
  ASSIGN_OR_RETURN(const Tensor* logits, FindTensor(outputs, contract::kPickLogits, contract::kPick));
  RETURN_IF_ERROR(CheckShape(*logits, {1, 1, rows, cols}, contract::kPick));
  PickChoice choice;
  choice.logits = cv::Mat(rows, cols, CV_32F, const_cast<float*>(logits->values.data())).clone();
  choice.model_px = MaskedArgMax(choice.logits, model_mask, &choice.logit);
  if (choice.model_px.x < 0) return absl::NotFoundError("the pick mask has no pixel inside the model window");
  if (!std::isfinite(choice.logit)) return absl::InternalError("model pick broke its tensor contract: non-finite logits");
  return choice;
}

absl::StatusOr<PlaceChoice> CliportAffordance::Place(const Tensor& rgbd, cv::Point pick_px, const cv::Mat& model_mask,
                                                     absl::Time deadline) const {
  const int rows = static_cast<int>(rgbd.shape[2]), cols = static_cast<int>(rgbd.shape[3]);
  Tensor pick;
  pick.name = contract::kPickPx;
  pick.shape = {1, 2};
  pick.values = {static_cast<float>(pick_px.y), static_cast<float>(pick_px.x)};
  ASSIGN_OR_RETURN(std::vector<Tensor> outputs,
                   runtime_->Infer(contract::kPlace, {rgbd, pick}, {contract::kPlaceLogits}, deadline));
  ASSIGN_OR_RETURN(const Tensor* logits, FindTensor(outputs, contract::kPlaceLogits, contract::kPlace));
  RETURN_IF_ERROR(CheckShape(*logits, {1, rotations_, rows, cols}, contract::kPlace));
  PlaceChoice choice;
  choice.logit = -std::numeric_limits<float>::infinity();
  const size_t plane = static_cast<size_t>(rows) * cols;
  for (int k = 0; k < rotations_; ++k) {
    const cv::Mat slice(rows, cols, CV_32F, const_cast<float*>(logits->values.data() + k * plane));
    float value = 0.0f;
    const cv::Point p = MaskedArgMax(slice, model_mask, &value);
    if (p.x >= 0 && value > choice.logit) {
      choice.logit = value;
      choice.model_px = p;
      choice.rotation = k;
      choice.logits = slice.clone();
    }
  }
  if (choice.logits.empty()) return absl::NotFoundError("the place mask has no pixel inside the model window");
  if (!std::isfinite(choice.logit)) return absl::InternalError("model place broke its tensor contract: non-finite logits");
  choice.delta_yaw_rad = RotationDelta(choice.rotation, rotations_);
  return choice;
}

}  // namespace exs2d::grounding
