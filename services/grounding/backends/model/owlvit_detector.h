// Open-vocabulary detection with an OWL-ViT-style model under the detector contract (model_contracts.h):
// the colormap goes through the image tower, the class head is computed here from the per-patch embeddings
// and each query's text embedding (QueryEmbeddings), then per-query thresholding and NMS. Boxes come back in
// heightmap pixels.
//
// Thread-safety: const, safe concurrently (the runtime is). Status codes: INVALID_ARGUMENT for a query
// without an embedding, INTERNAL for an output that breaks the contract, the runtime's codes otherwise.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_OWLVIT_DETECTOR_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_OWLVIT_DETECTOR_H_

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "services/grounding/backends/model/inference_runtime.h"
#include "services/grounding/backends/model/query_embeddings.h"
#include "services/grounding/grounder.h"

namespace exs2d::grounding {

struct DetectorResult {
  std::vector<Detection> detections;  // Every query's detections above the threshold, best first per query.
  std::vector<double> best_scores;    // Per query, the best score seen (also below the threshold).
};

class OwlVitDetector {
 public:
  OwlVitDetector(const InferenceRuntime* runtime, const QueryEmbeddings* embeddings, int input_size,
                 double threshold, double nms_iou)
      : runtime_(runtime), embeddings_(embeddings), input_size_(input_size), threshold_(threshold),
        nms_iou_(nms_iou) {}

  // `colormap`: CV_8UC3 RGB on the grid.
  absl::StatusOr<DetectorResult> Detect(const cv::Mat& colormap, const std::vector<std::string>& queries,
                                        absl::Time deadline) const;

 private:
  const InferenceRuntime* runtime_;
  const QueryEmbeddings* embeddings_;
  int input_size_;
  double threshold_;
  double nms_iou_;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_OWLVIT_DETECTOR_H_
