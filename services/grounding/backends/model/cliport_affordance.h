// CLIPort / Transporter pick and place Q-maps under the pick and place contracts (model_contracts.h), with
// the mask guidance of SA-Map: pick = argmax over the pixels of the pick mask, place = argmax over the pixels
// of the place mask x R rotations. Everything is in the model window of a ModelInputAdapter (320 x 160);
// masks come in on the cell grid and are resampled into the window.
//
// Thread-safety: const, safe concurrently. Status codes: NOT_FOUND when a mask has no pixel inside the model
// window, INTERNAL for an output that breaks the contract, the runtime's codes otherwise.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_CLIPORT_AFFORDANCE_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_CLIPORT_AFFORDANCE_H_

#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "services/grounding/backends/model/inference_runtime.h"
#include "services/grounding/backends/model/tensor.h"
#include "services/grounding/perception/model_input_adapter.h"

namespace exs2d::grounding {

struct PickChoice {
  cv::Point model_px;  // (col, row) in the model window.
  float logit = 0.0f;
  cv::Mat logits;      // CV_32F model-window pick map (unmasked).
};

struct PlaceChoice {
  cv::Point model_px;
  int rotation = 0;           // Bin k.
  double delta_yaw_rad = 0.0;  // -2πk/R wrapped into (-π, π].
  float logit = 0.0f;
  cv::Mat logits;             // CV_32F model-window map of the chosen rotation (unmasked).
};

class CliportAffordance {
 public:
  CliportAffordance(const InferenceRuntime* runtime, int rotations) : runtime_(runtime), rotations_(rotations) {}

  // The rgbd tensor of a model input (ModelInputAdapter::ToModelInput: rows x cols CV_32FC(6)).
  static Tensor RgbdTensor(const cv::Mat& model_input);
  // Masked argmax helpers, exposed for tests: the maximum of `map` over the non-zero pixels of `mask`
  // (on ties, the tied pixel nearest the mask centroid); (-1, -1) when the mask is empty.
  static cv::Point MaskedArgMax(const cv::Mat& map, const cv::Mat& mask, float* value);
  // Ravens' rotation decoding: bin k of R → -2πk/R wrapped into (-π, π].
  static double RotationDelta(int bin, int rotations);

  absl::StatusOr<PickChoice> Pick(const Tensor& rgbd, const cv::Mat& model_mask, absl::Time deadline) const;
  absl::StatusOr<PlaceChoice> Place(const Tensor& rgbd, cv::Point pick_px, const cv::Mat& model_mask,
                                    absl::Time deadline) const;

 private:
  const InferenceRuntime* runtime_;
  int rotations_;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_CLIPORT_AFFORDANCE_H_
