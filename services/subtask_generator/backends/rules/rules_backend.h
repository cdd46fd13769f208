// The embedded "rules" subtask backend: parses the instruction (InstructionParser) and builds the subtasks
// from the structured scene description (PlanBuilder). Needs no model and no image; deterministic.
//
// Thread-safety: immutable after Create; every method may be called concurrently.
// Errors: INVALID_ARGUMENT for a bad scene (ValidateScene) or an instruction it does not understand (the
// message says what it understood); FAILED_PRECONDITION when the scene lacks what the instruction names;
// DEADLINE_EXCEEDED when called after the deadline, CANCELLED when the caller has already gone away
// (CallBounds).
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_RULES_BACKEND_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_RULES_BACKEND_H_

#include <memory>
#include <vector>

#include "absl/status/statusor.h"
#include "services/subtask_generator/backends/rules/instruction_parser.h"
#include "services/subtask_generator/backends/rules/plan_builder.h"
#include "services/subtask_generator/backends/rules/rules_backend_config.h"
#include "services/subtask_generator/backends/rules/two_arm_phrasing.h"
#include "services/subtask_generator/subtask_backend.h"

namespace exs2d::subtask {

class RulesBackend final : public SubtaskBackend {
 public:
  static constexpr absl::string_view kName = "rules";

  // INVALID_ARGUMENT when the config's vocabulary is unusable (no colours, a synonym naming no colour,
  // directions that are not unit vectors...).
  static absl::StatusOr<std::unique_ptr<RulesBackend>> Create(const RulesBackendConfig& config);

  absl::string_view Name() const override { return kName; }

  absl::StatusOr<SubtaskPlan> GenerateSubtasks(const EncodedImage& image,
                                               const domain::SceneDescription& scene,
                                               absl::string_view instruction,
                                               const CallBounds& bounds) override;

  // A caption listing the scene's objects ("a red block, a blue block and a green zone").
  absl::StatusOr<SceneCaption> DescribeScene(const EncodedImage& image, const domain::SceneDescription& scene,
                                             const CallBounds& bounds) override;

  // Placement precedence (InferPlacementPrecedence): whatever is put on an object that another subtask moves
  // waits for that subtask.
  absl::StatusOr<SubtaskPlan> InferPrecedence(const std::vector<domain::Subtask>& subtasks,
                                              const EncodedImage& image,
                                              const domain::SceneDescription& scene,
                                              const CallBounds& bounds) override;

 private:
  explicit RulesBackend(const RulesBackendConfig& config);

  InstructionParser parser_;
  PlanBuilder builder_;
  TwoArmPhrasing two_arm_;  // rolls and lids, trays and stands (issue 16's families)
};

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_RULES_BACKEND_H_
