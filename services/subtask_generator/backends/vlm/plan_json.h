// The JSON contract between the vlm backend and the model: the response_format schemas that ask for a plan
// or for precedence, the object list shown in prompts, and the readers that turn the model's JSON back into
// subtasks. The readers trust nothing: every field is type-checked and every problem is reported.
//
// Plan answer:        {"subtasks": [{"id": "s1", "text": "...", "pick": "<object id>", "target": "<object id>",
//                                    "predecessors": ["..."]}], "refusal": null}
// Refusal answer:     {"subtasks": [], "refusal": {"word": "heavy", "reason": "no object is said to be heavy"}}
// Precedence answer:  {"subtasks": [{"id": "s1", "predecessors": ["..."]}]}
//
// Pure functions, thread-safe; no exception escapes. Errors: INVALID_ARGUMENT naming the offending field.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_PLAN_JSON_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_PLAN_JSON_H_

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "absl/status/statusor.h"
#include "common/domain/scene.h"
#include "common/domain/subtask.h"

namespace exs2d::subtask {

// response_format for a plan; pick and target are constrained to the scene's object ids.
nlohmann::json PlanResponseFormat(const domain::SceneDescription& scene);
// response_format for precedence over the given subtask ids.
nlohmann::json PrecedenceResponseFormat(const std::vector<domain::Subtask>& subtasks);

// One JSON object per line: id, category, colour, label, x_m, y_m (world frame).
std::string ObjectsForPrompt(const domain::SceneDescription& scene);
// One JSON object per line: id, text, pick, target.
std::string SubtasksForPrompt(const std::vector<domain::Subtask>& subtasks);

// Subtasks from a plan answer, with pick/target ObjectRefs filled from `scene`. Checks the schema only; the
// caller runs ValidatePlan for ids, predecessors, cycles and objects.
absl::StatusOr<std::vector<domain::Subtask>> ReadPlan(const nlohmann::json& answer,
                                                      const domain::SceneDescription& scene);

// The model's refusal: the word it could not follow (or what the scene lacks) and why.
struct PlanRefusal {
  std::string word;
  std::string reason;
};

// The refusal of a plan answer; empty when "refusal" is absent or null. INVALID_ARGUMENT for a malformed one.
absl::StatusOr<std::optional<PlanRefusal>> ReadRefusal(const nlohmann::json& answer);

// `subtasks` with predecessors from a precedence answer. Every input id must appear exactly once and only
// known ids may appear.
absl::StatusOr<std::vector<domain::Subtask>> ReadPrecedence(const nlohmann::json& answer,
                                                            std::vector<domain::Subtask> subtasks);

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_PLAN_JSON_H_
