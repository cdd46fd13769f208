// Turns a parsed instruction into subtasks over a concrete scene: selects the objects to pick, assigns each a
// target, orders towers and sets precedence, and writes each subtask's text.
//
// Policies (README.md "rules backend"):
// - Picks: "all"/plural takes every matching object; "a"/unqualified takes the first in scene order; "the"
//   with several matches is ambiguous (FAILED_PRECONDITION) unless location words decide.
// - Targets: a bowl, kit hole or block holds one object when the target phrase is "a"/plural ("put the red
//   blocks in a blue bowl" gives each block its own bowl); a zone or kit holds any number; "the blue bowl"
//   (one definite target) takes all picks. A pick goes to the first free target that qualifies in scene order
//   (or the nearest, RulesBackendConfig::target_choice).
// - Colour matching skips picks that have no target of the right colour (distractors).
// - Towers are a chain: the first block goes on the base (zone or block), each next one on the previous; the
//   order follows RulesBackendConfig::stack_order.
// - Location words pick among candidates as LocationWord names them (several words: ranked along the
//   configured view directions). Kit-hole texts carry a location word when several holes share the shape.
//
// Thread-safety: Build is const and may be called concurrently.
// Errors: FAILED_PRECONDITION when the scene lacks what the instruction names or a choice is ambiguous.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_PLAN_BUILDER_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_PLAN_BUILDER_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/domain/scene.h"
#include "common/domain/subtask.h"
#include "services/subtask_generator/backends/rules/instruction_parser.h"
#include "services/subtask_generator/backends/rules/rules_backend_config.h"

namespace exs2d::subtask {

class PlanBuilder {
 public:
  explicit PlanBuilder(const RulesBackendConfig& config);

  absl::StatusOr<std::vector<domain::Subtask>> Build(const ParsedInstruction& parsed,
                                                     const domain::SceneDescription& scene) const;

  // The text of "put `pick` in/on `target`", naming kit holes with a location word when `scene` has several of
  // that shape.
  std::string SubtaskText(const domain::SceneObject& pick, const domain::SceneObject& target,
                          const domain::SceneDescription& scene, bool stacking) const;

  // The location word that singles out `object` among `group`: the group is sorted along the axis (left-right
  // or top-bottom in the configured view) on which it spreads most; the ends are "right"/"left" or
  // "bottom"/"top", a member between them "middle". Empty when the group has one member.
  std::string LocationWord(const domain::SceneObject& object,
                           const std::vector<const domain::SceneObject*>& group) const;

 private:
  using Objects = std::vector<const domain::SceneObject*>;

  bool Matches(const domain::SceneObject& object, const ObjectQuery& query) const;
  bool PassesSymmetry(const domain::SceneObject& object, const ParsedInstruction& parsed) const;
  // The member of `group` that the location words name best.
  const domain::SceneObject* ByLocation(const Objects& group, const std::vector<std::string>& locations) const;
  // The member LocationWord names `locations[0]` when there is one word, else ByLocation.
  const domain::SceneObject* ByLocationWord(const Objects& group, const std::vector<std::string>& locations) const;
  double LocationScore(const domain::SceneObject& object, const Objects& group, const std::string& word) const;

  absl::StatusOr<Objects> SelectPicks(const ParsedInstruction& parsed, const domain::SceneDescription& scene) const;
  absl::StatusOr<std::vector<domain::Subtask>> BuildStack(const ParsedInstruction& parsed, Objects picks,
                                                          const domain::SceneDescription& scene) const;
  absl::StatusOr<std::vector<domain::Subtask>> BuildPlacements(const ParsedInstruction& parsed, const Objects& picks,
                                                               const domain::SceneDescription& scene) const;

  RulesBackendConfig config_;
};

// Precedence implied by placements alone: a subtask that puts something on object X comes after the subtask
// that moves X. Replaces every predecessor list. Pure function.
std::vector<domain::Subtask> InferPlacementPrecedence(std::vector<domain::Subtask> subtasks);

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_PLAN_BUILDER_H_
