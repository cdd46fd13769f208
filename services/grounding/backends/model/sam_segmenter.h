// Box-prompted segmentation with a SAM-style model under the segmenter contract (model_contracts.h). The
// mask logits are mapped back to the grid and thresholded at 0; the mask is then confined to the prompt box
// grown by 25% (SAM's masks follow the box; this keeps a bad model from flooding the grid) and reduced to its
// largest component.
//
// Thread-safety: const, safe concurrently. Status codes: INVALID_ARGUMENT for a box off the grid, INTERNAL for
// an output that breaks the contract, the runtime's codes otherwise.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_SAM_SEGMENTER_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_SAM_SEGMENTER_H_

#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "services/grounding/backends/model/inference_runtime.h"
#include "services/grounding/grounder.h"

namespace exs2d::grounding {

class SamSegmenter {
 public:
  SamSegmenter(const InferenceRuntime* runtime, int input_size) : runtime_(runtime), input_size_(input_size) {}

  // `colormap`: CV_8UC3 RGB on the grid; `box`: heightmap pixels. The mask is grid-sized (may be empty).
  absl::StatusOr<SegmentResult> Segment(const cv::Mat& colormap, const cv::Rect& box, absl::Time deadline) const;

 private:
  const InferenceRuntime* runtime_;
  int input_size_;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_SAM_SEGMENTER_H_
