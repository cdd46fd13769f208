#include "services/grounding/backends/model/sam_segmenter.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "services/grounding/backends/model/model_contracts.h"
#include "services/grounding/backends/model/square_letterbox.h"
#include "services/grounding/perception/masks.h"

namespace exs2d::grounding {

absl::StatusOr<SegmentResult> SamSegmenter::Segment(const cv::Mat& colormap, const cv::Rect& box_px,
                                                    absl::Time deadline) const {
  const cv::Rect grid(0, 0, colormap.cols, colormap.rows);
  const cv::Rect box = box_px & grid;
  if (box.area() <= 0) {
    return absl::InvalidArgumentError(absl::StrCat("box: (", box_px.x, ", ", box_px.y, ", ", box_px.width, "x",
                                                   box_px.height, ") does not overlap the ", grid.width, "x",
                                                   grid.height, " heightmap"));
  }
  const SquareLetterbox letterbox(colormap.size(), input_size_);
  Tensor prompt;
  prompt.name = contract::kBox;
  prompt.shape = {1, 4};
  const double s = letterbox.scale();
  prompt.values = {static_cast<float>(box.x * s), static_cast<float>(box.y * s),
                   static_cast<float>((box.x + box.width) * s), static_cast<float>((box.y + box.height) * s)};
  std::vector<Tensor> inputs = {
      letterbox.ToTensor(colormap, contract::kImage, 1.0f, contract::kSamMean, contract::kSamStd), prompt};
  ASSIGN_OR_RETURN(std::vector<Tensor> outputs, runtime_->Infer(contract::kSegmenter, inputs,
                                                                {contract::kMasks, contract::kIouPredictions},
                                                                deadline));
  ASSIGN_OR_RETURN(const Tensor* masks, FindTensor(outputs, contract::kMasks, contract::kSegmenter));
  ASSIGN_OR_RETURN(const Tensor* iou, FindTensor(outputs, contract::kIouPredictions, contract::kSegmenter));
  RETURN_IF_ERROR(CheckShape(*masks, {1, 1, input_size_, input_size_}, contract::kSegmenter));
  RETURN_IF_ERROR(CheckShape(*iou, {1, 1}, contract::kSegmenter));
  const cv::Mat logits(input_size_, input_size_, CV_32F, const_cast<float*>(masks->values.data()));
  const cv::Mat on_grid = letterbox.ToGrid(logits);
  cv::Mat mask = on_grid > 0.0f;
  const int margin_x = std::max(2, box.width / 4), margin_y = std::max(2, box.height / 4);
  const cv::Rect allowed = cv::Rect(box.x - margin_x, box.y - margin_y, box.width + 2 * margin_x,
                                    box.height + 2 * margin_y) & grid;
  cv::Mat confined(mask.size(), CV_8UC1, cv::Scalar(0));
  mask(allowed).copyTo(confined(allowed));
  SegmentResult result;
  result.mask = LargestComponent(confined);
  const float quality = iou->values[0];
  if (!std::isfinite(quality)) {
    return absl::InternalError("model segmenter broke its tensor contract: iou_predictions is not finite");
  }
  result.score = std::clamp(static_cast<double>(quality), 0.0, 1.0);
  return result;
}

}  // namespace exs2d::grounding
