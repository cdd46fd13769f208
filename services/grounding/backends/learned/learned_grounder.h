// The learned grounding backend (SA-Map with a learned single-arm agent): the network of
// grounding_network.h, trained from single-arm demonstrations (training/), decides where to pick, where to
// place and how far to turn the object; the detection/mask stage that focuses it is the classical
// perception's object masks (no OWL-ViT / SAM weights can be obtained here; the model backend keeps that
// path for users who have them).
//
// GroundSubtask:
//   1. detection: the classical backend finds the subtask's object and target (their masks and ids);
//   2. masks by mode — adaptive: those object masks; fixed: a fixed square (fixed_mask_size_m) around each
//      detection; none: no mask (the whole view, and the network must choose from the subtask alone);
//   3. pick stream → masked argmax over pixels (unrestricted with mode none); place stream (given the pick)
//      → masked argmax; rotation stream at those two pixels → argmax over R rotations; with the detection
//      masks (adaptive), a target of the object's size takes the turn its mask matches best (MatchTurn)
//      and any other target keeps the network's turn; the place is then shifted at full resolution;
//   4. refinement (adaptive, request.refine): the paper's re-query — the object under the first place
//      estimate is segmented again in a refine_crop_size_m box; when that mask differs from the detection's
//      (IoU < 0.9) and the object matches the target, the place and rotation streams run again on it (the
//      pick stream reads no target mask, so its choice is kept, not recomputed);
//   5. identity and sizes come from the scene object under the chosen pick pixel (NOT_FOUND when the
//      learned pick lies on no object), heights from the heightmap as the classical backend measures them.
//
// Pose semantics (grounder.h): pick.yaw is the yaw of the object under the pick (its perception estimate),
// place.yaw = pick.yaw + the learned turn 2πk/R. Confidence: the geometric mean of the three streams'
// winning probabilities.
//
// Start-up errors (Create): a missing, truncated or wrong-shaped model file is INVALID_ARGUMENT naming the
// file and the tensor (model_file.h). GroundSubtask: FAILED_PRECONDITION for a category the model was never
// taught, and — with mask mode none, where the network alone must understand the subtask — for any untaught
// word (subtask_vocabulary.h); with masks, an untaught colour, label or location word (the evaluation split's
// unseen colours) was read by the detection stage and is left out of the network's conditioning. INTERNAL
// naming the stage ("learned backend, stage pick_forward: libtorch error: ...") when libtorch (c10::Error) or
// anything else throws inside Create, GroundSubtask, Decide, DecideOnStack or DecideWithNetwork: no exception
// leaves this backend. Otherwise grounder.h's codes.
//
// Thread-safety: const and safe concurrently; forward passes run under NoGradGuard on an eval() network.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_LEARNED_GROUNDER_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_LEARNED_GROUNDER_H_

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "services/grounding/backends/classical/classical_grounder.h"
#include "services/grounding/backends/learned/learned_config.h"
#include "services/grounding/backends/learned/model_file.h"
#include "services/grounding/grounder.h"

namespace exs2d::grounding::learned {

// What one pass of the three streams decided, in grid pixels (full resolution, continuous centres).
struct LearnedDecision {
  cv::Point pick_half_cell;  // The pick's cell on the half-resolution grid (x = column, y = row).
  cv::Point2d pick_px;
  cv::Point2d place_px;
  int rotation_bin = 0;
  double pick_probability = 0.0;
  double place_probability = 0.0;
  double rotation_probability = 0.0;
  cv::Mat pick_map;   // CV_32F probabilities on the half-resolution grid (unpadded).
  cv::Mat place_map;
};

// Wall time of each stage of one GroundSubtask, in call order (the profile bench,
// bench/learned_profile_bench.cc). A stage that runs again (the refinement's second pass) is listed again,
// prefixed "refine/".
struct StageTimings {
  std::vector<std::pair<std::string, double>> stages_ms;
  void Add(std::string stage, double ms) { stages_ms.emplace_back(std::move(stage), ms); }
};

class LearnedGrounder final : public Grounder {
 public:
  static absl::StatusOr<std::unique_ptr<LearnedGrounder>> Create(const LearnedConfig& config);

  double pixel_size_m() const override { return detection_->pixel_size_m(); }
  absl::string_view backend_name() const override { return "learned"; }
  const LoadedModel& model() const { return model_; }

  absl::StatusOr<SceneResult> DescribeScene(const Observation& observation, const WorkspaceBounds& workspace,
                                            absl::Time deadline) const override;
  absl::StatusOr<std::vector<Detection>> Detect(const Observation& observation, const WorkspaceBounds& workspace,
                                                const std::vector<std::string>& queries,
                                                absl::Time deadline) const override;
  absl::StatusOr<SegmentResult> Segment(const Observation& observation, const WorkspaceBounds& workspace,
                                        const cv::Rect& box_px, absl::Time deadline) const override;
  absl::StatusOr<GroundingResult> GroundSubtask(const GroundSubtaskRequest& request) const override;
  // GroundSubtask, recording each stage's wall time in `timings` (when not null); the same code path.
  absl::StatusOr<GroundingResult> GroundSubtaskTimed(const GroundSubtaskRequest& request,
                                                     StageTimings* timings) const;

  // The three streams on one heightmap with the given masks (empty = whole view) and token ids; exposed for
  // the training command's validation, which must decode exactly as serving does. detection_masks: the
  // masks are the detection stage's (mask mode ADAPTIVE), so their overlap guides the turn
  // (grounding_network.h, rotation guidance).
  absl::StatusOr<LearnedDecision> Decide(const Heightmap& heightmap, const cv::Mat& pick_mask,
                                         const cv::Mat& target_mask, const std::vector<int64_t>& tokens,
                                         bool restrict_to_masks, bool detection_masks,
                                         StageTimings* timings = nullptr) const;

 private:
  LearnedGrounder(LearnedConfig config, std::unique_ptr<ClassicalGrounder> detection, LoadedModel model)
      : config_(std::move(config)), detection_(std::move(detection)), model_(std::move(model)) {}
  // GroundSubtaskTimed's body; keeps `stage` naming the stage in progress for an error thrown inside it.
  absl::StatusOr<GroundingResult> GroundSubtaskStages(const GroundSubtaskRequest& request,
                                                      StageTimings* timings, std::string& stage) const;

  LearnedConfig config_;
  std::unique_ptr<ClassicalGrounder> detection_;
  LoadedModel model_;
};

// The place refinement after the turn (learned_grounder.cc has the rule): the shift (x = columns, y = rows,
// in full-resolution pixels) of the place pixel at which the turned object mask, carried with the pick, lies
// best on the target mask: within ±4 px, and for a region target (a zone, a bowl: at least twice the
// object's area) that the object does not fully fit yet, up to ±16 px until it lies inside the region's
// mask less a 2 px border. object_mask [C, C] float 0/1 (ObjectCrops' mask channel at the decided turn),
// target_mask [H, W] float 0/1, place_px the decided place (continuous pixel centre), crop_px = C.
cv::Point2d OverlapShift(const torch::Tensor& object_mask, const torch::Tensor& target_mask,
                         cv::Point2d place_px, int crop_px);

// The turn for a target of the object's size (learned_grounder.cc has the rule): bin = the turn (0..R-1)
// whose turned object mask best matches the target mask over the place shifts within ±4 px (IoU), the
// network's most probable among turns within 0.01 IoU of the best; shift (x = columns, y = rows, pixels)
// the place shift at that turn. bin = -1 for a region target (at least twice the object's area: any turn
// fits, OverlapShift places it) or an empty object mask. object_masks [R, C, C] (ObjectCrops' mask channel
// at every turn), target_mask [H, W], rotation_probabilities [R]. pick_shift_px: how far the pick was moved
// after the place was decided (PickOnMask); turn k searches around place_px + that move turned by k's angle,
// and `shift` includes it.
struct TurnMatch {
  int bin = -1;
  cv::Point2d shift;
  double iou = 0.0;
};
TurnMatch MatchTurn(const torch::Tensor& object_masks, const torch::Tensor& target_mask, cv::Point2d place_px,
                    int crop_px, const torch::Tensor& rotation_probabilities,
                    cv::Point2d pick_shift_px = cv::Point2d());

// The pick on the object (learned_grounder.cc has the rule): pick_px (continuous pixel, x = column) kept
// when its pixel lies inside pick_mask [H, W] float 0/1 with its eight neighbours, else the nearest such
// pixel within ±4 px, else the nearest mask pixel there, else pick_px unchanged.
cv::Point2d PickOnMask(const torch::Tensor& pick_mask, cv::Point2d pick_px);

// Decodes the network's outputs exactly as serving does (shared with training's validation). The stack
// version takes network_input.h's full-resolution stack [6, H, W] with its unpadded grid size. known_pick:
// a decision on the same heightmap, pick mask and tokens (only the target mask differs, as in the
// refinement); its pick is kept and the pick stream not run. A throw inside becomes INTERNAL naming the stage
// (the StageTimings names, after stage_prefix).
absl::StatusOr<LearnedDecision> DecideOnStack(GroundingNetwork& network, const torch::Tensor& stack, int rows,
                                              int cols, const std::vector<int64_t>& tokens,
                                              bool restrict_to_masks, bool detection_masks,
                                              StageTimings* timings = nullptr,
                                              absl::string_view stage_prefix = "",
                                              const LearnedDecision* known_pick = nullptr);
absl::StatusOr<LearnedDecision> DecideWithNetwork(GroundingNetwork& network, const Heightmap& heightmap,
                                                  const cv::Mat& pick_mask, const cv::Mat& target_mask,
                                                  const std::vector<int64_t>& tokens, bool restrict_to_masks,
                                                  bool detection_masks, StageTimings* timings = nullptr,
                                                  absl::string_view stage_prefix = "",
                                                  const LearnedDecision* known_pick = nullptr);

}  // namespace exs2d::grounding::learned

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_LEARNED_LEARNED_GROUNDER_H_
