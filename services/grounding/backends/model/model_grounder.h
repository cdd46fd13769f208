// The model grounding backend (docs/architecture.md §1 step 2, the paper's SA-Map): an OWL-ViT-style detector finds the
// subtask's object and target on the heightmap colormap, a SAM-style segmenter turns each box into a mask,
// and the masks focus CLIPort's pick and place Q-maps (pick = masked argmax over pixels, place = masked
// argmax over pixels x R rotations). Mask modes: adaptive = SAM masks (plus the refinement: SAM re-prompted
// with a crop around the first place estimate), fixed = a fixed square around each detection, none = the
// whole view. Tensor contracts: model_contracts.h; runtimes: OpenCV DNN (onnx) or KServe v2 (kserve).
//
// Pose semantics, frames, deadlines and status codes: grounder.h. The model backend's pick yaw is 0 (CLIPort
// picks with the tool's default yaw) and its place yaw is the decoded rotation; the object turns by the
// difference. Confidence = detection scores x mask scores. DescribeScene runs the detector over
// config.describe_queries and names objects from the query words.
//
// Thread-safety: const and safe concurrently (the runtime is).
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_MODEL_GROUNDER_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_MODEL_GROUNDER_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/grounding/backends/model/cliport_affordance.h"
#include "services/grounding/backends/model/inference_runtime.h"
#include "services/grounding/backends/model/model_config.h"
#include "services/grounding/backends/model/owlvit_detector.h"
#include "services/grounding/backends/model/query_embeddings.h"
#include "services/grounding/backends/model/sam_segmenter.h"
#include "services/grounding/grounder.h"
#include "services/grounding/perception/heightmap.h"

namespace exs2d::grounding {

class ModelGrounder final : public Grounder {
 public:
  // Builds the configured runtime (onnx: loads every model; kserve: waits up to ready_timeout_s for the server
  // and checks model metadata). INVALID_ARGUMENT for a bad config or model file, UNAVAILABLE for a server that
  // does not become ready, FAILED_PRECONDITION for a served model that breaks its contract.
  static absl::StatusOr<std::unique_ptr<ModelGrounder>> Create(const ModelBackendConfig& config);
  // With an injected runtime (tests, custom runtimes).
  static absl::StatusOr<std::unique_ptr<ModelGrounder>> Create(const ModelBackendConfig& config,
                                                               std::unique_ptr<InferenceRuntime> runtime);

  double pixel_size_m() const override { return config_.pixel_size_m; }
  absl::string_view backend_name() const override { return "model"; }
  const InferenceRuntime& runtime() const { return *runtime_; }

  absl::StatusOr<SceneResult> DescribeScene(const Observation& observation, const WorkspaceBounds& workspace,
                                            absl::Time deadline) const override;
  absl::StatusOr<std::vector<Detection>> Detect(const Observation& observation, const WorkspaceBounds& workspace,
                                                const std::vector<std::string>& queries,
                                                absl::Time deadline) const override;
  absl::StatusOr<SegmentResult> Segment(const Observation& observation, const WorkspaceBounds& workspace,
                                        const cv::Rect& box_px, absl::Time deadline) const override;
  absl::StatusOr<GroundingResult> GroundSubtask(const GroundSubtaskRequest& request) const override;

 private:
  ModelGrounder(ModelBackendConfig config, std::unique_ptr<InferenceRuntime> runtime,
                std::unique_ptr<QueryEmbeddings> embeddings);
  absl::StatusOr<Heightmap> MakeHeightmap(const Observation& observation, const WorkspaceBounds& workspace) const;

  ModelBackendConfig config_;
  std::unique_ptr<InferenceRuntime> runtime_;
  std::unique_ptr<QueryEmbeddings> embeddings_;
  OwlVitDetector detector_;
  SamSegmenter segmenter_;
  CliportAffordance affordance_;
  std::vector<std::string> colors_;
  std::vector<std::string> labels_;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_MODEL_MODEL_GROUNDER_H_
