#include "services/grounding/backends/model/owlvit_detector.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "services/grounding/backends/model/model_contracts.h"
#include "services/grounding/backends/model/square_letterbox.h"

namespace exs2d::grounding {
namespace {

double BoxIou(const cv::Rect& a, const cv::Rect& b) {
  const double inter = (a & b).area();
  const double uni = a.area() + b.area() - inter;
  return uni > 0 ? inter / uni : 0.0;
}

}  // namespace

absl::StatusOr<DetectorResult> OwlVitDetector::Detect(const cv::Mat& colormap, const std::vector<std::string>& queries,
                                                      absl::Time deadline) const {
  std::vector<const std::vector<float>*> text;
  for (size_t i = 0; i < queries.size(); ++i) {
    absl::StatusOr<const std::vector<float>*> e = embeddings_->Find(queries[i]);
    if (!e.ok()) return absl::InvalidArgumentError(absl::StrCat("queries[", i, "]: ", e.status().message()));
    text.push_back(*e);
  }
  const SquareLetterbox letterbox(colormap.size(), input_size_);
  std::vector<Tensor> inputs = {letterbox.ToTensor(colormap, contract::kPixelValues, 1.0f / 255.0f,
                                                   contract::kClipMean, contract::kClipStd)};
  ASSIGN_OR_RETURN(std::vector<Tensor> outputs,
                   runtime_->Infer(contract::kDetector, inputs,
                                   {contract::kImageClassEmbeds, contract::kLogitShift, contract::kLogitScale,
                                    contract::kPredBoxes},
                                   deadline));
  ASSIGN_OR_RETURN(const Tensor* embeds, FindTensor(outputs, contract::kImageClassEmbeds, contract::kDetector));
  ASSIGN_OR_RETURN(const Tensor* shift, FindTensor(outputs, contract::kLogitShift, contract::kDetector));
  ASSIGN_OR_RETURN(const Tensor* scale, FindTensor(outputs, contract::kLogitScale, contract::kDetector));
  ASSIGN_OR_RETURN(const Tensor* boxes, FindTensor(outputs, contract::kPredBoxes, contract::kDetector));
  const int64_t d = embeddings_->dim();
  RETURN_IF_ERROR(CheckShape(*embeds, {1, -1, d}, contract::kDetector));
  const int64_t n = embeds->shape[1];
  RETURN_IF_ERROR(CheckShape(*shift, {1, n, 1}, contract::kDetector));
  RETURN_IF_ERROR(CheckShape(*scale, {1, n, 1}, contract::kDetector));
  RETURN_IF_ERROR(CheckShape(*boxes, {1, n, 4}, contract::kDetector));

  // Normalised patch embeddings (OWL-ViT's class head divides by the norm plus a small epsilon).
  std::vector<float> unit(embeds->values);
  for (int64_t p = 0; p < n; ++p) {
    double norm = 1e-6;
    for (int64_t k = 0; k < d; ++k) norm += unit[p * d + k] * unit[p * d + k];
    norm = std::sqrt(norm);
    for (int64_t k = 0; k < d; ++k) unit[p * d + k] = static_cast<float>(unit[p * d + k] / norm);
  }
  const cv::Rect grid(0, 0, colormap.cols, colormap.rows);
  const double side = letterbox.side();
  DetectorResult result;
  for (size_t q = 0; q < queries.size(); ++q) {
    std::vector<Detection> candidates;
    double best = 0.0;
    for (int64_t p = 0; p < n; ++p) {
      double dot = 0.0;
      for (int64_t k = 0; k < d; ++k) dot += unit[p * d + k] * (*text[q])[k];
      const double logit = (dot + shift->values[p]) * scale->values[p];
      const double score = 1.0 / (1.0 + std::exp(-logit));
      best = std::max(best, score);
      if (score < threshold_) continue;
      const float* b = &boxes->values[p * 4];
      const double x0 = (b[0] - 0.5 * b[2]) * side, y0 = (b[1] - 0.5 * b[3]) * side;
      const double x1 = (b[0] + 0.5 * b[2]) * side, y1 = (b[1] + 0.5 * b[3]) * side;
      if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) {
        return absl::InternalError("model detector broke its tensor contract: non-finite pred_boxes");
      }
      // Whole pixels covering the box; FP32 noise (1e-3 px) does not widen it by a pixel.
      constexpr double kSlack = 1e-3;
      cv::Rect box(cv::Point(static_cast<int>(std::floor(x0 + kSlack)), static_cast<int>(std::floor(y0 + kSlack))),
                   cv::Point(static_cast<int>(std::ceil(x1 - kSlack)), static_cast<int>(std::ceil(y1 - kSlack))));
      box &= grid;
      if (box.area() <= 0) continue;
      Detection det;
      det.query = queries[q];
      det.box_px = box;
      det.score = score;
      candidates.push_back(std::move(det));
    }
    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Detection& a, const Detection& b) { return a.score > b.score; });
    std::vector<Detection> kept;
    for (Detection& c : candidates) {
      bool suppressed = false;
      for (const Detection& k : kept) suppressed = suppressed || BoxIou(c.box_px, k.box_px) > nms_iou_;
      if (!suppressed) kept.push_back(std::move(c));
    }
    result.detections.insert(result.detections.end(), kept.begin(), kept.end());
    result.best_scores.push_back(best);
  }
  return result;
}

}  // namespace exs2d::grounding
