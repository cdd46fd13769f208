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
// - Quantities: "two of the blocks" takes the first two that can be placed (scene order); fewer is
//   FAILED_PRECONDITION. "all but one" leaves out the last one(s) in scene order. Exceptions drop matches.
// - Relations: singular "next to X"/"nearest X" takes the candidate nearest X, plural the ones within
//   RulesBackendConfig::next_to_max_distance_m; "left/right of X" the candidates on that side (singular: the
//   nearest of them); "in/on X" those whose centre lies in X's footprint. A bare "nearest" on the pick is relative
//   to the first target candidate, on the target relative to the pick.
// - "starting with X" / "ending with X": in a tower X goes at the bottom / top; otherwise the subtasks moving X
//   come first / last, the others waiting for them (precedence edges).
//
// Thread-safety: Build is const and may be called concurrently.
// Errors: FAILED_PRECONDITION when the scene lacks what the instruction names or a choice is ambiguous.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_PLAN_BUILDER_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_PLAN_BUILDER_H_

#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/domain/scene.h"
#include "common/domain/subtask.h"
#include "services/subtask_generator/backends/rules/instruction_parser.h"
#include "services/subtask_generator/backends/rules/rules_backend_config.h"

namespace exs2d::subtask {

class PlanBuilder {
 public:
  explicit PlanBuilder(const RulesBackendConfig& config);

  // `already_moved`: ids picked by earlier clauses of the same instruction; plural picks ("the rest", "all the
  // blocks") skip them, a definite one naming one of them is an error (an object moves once).
  absl::StatusOr<std::vector<domain::Subtask>> Build(const ParsedInstruction& parsed,
                                                     const domain::SceneDescription& scene,
                                                     const std::set<std::string>& already_moved = {}) const;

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

  // Category, colour, label and exceptions (not relations: they need the scene, see Narrow).
  bool Matches(const domain::SceneObject& object, const ObjectQuery& query) const;
  // The query alone, without its alternatives.
  bool MatchesOne(const domain::SceneObject& object, const ObjectQuery& query) const;
  // `candidates` narrowed by the query's spatial relation; `implicit_reference` stands in for a bare "nearest".
  // FAILED_PRECONDITION when the reference is missing or ambiguous, or nothing stands in that relation.
  absl::StatusOr<Objects> Narrow(const ObjectQuery& query, Objects candidates, const domain::SceneDescription& scene,
                                 const domain::SceneObject* implicit_reference) const;
  bool PassesSymmetry(const domain::SceneObject& object, const ParsedInstruction& parsed) const;
  // The member of `group` that the location words name best.
  const domain::SceneObject* ByLocation(const Objects& group, const std::vector<std::string>& locations) const;
  // The member LocationWord names `locations[0]` when there is one word, else ByLocation.
  const domain::SceneObject* ByLocationWord(const Objects& group, const std::vector<std::string>& locations) const;
  double LocationScore(const domain::SceneObject& object, const Objects& group, const std::string& word) const;

  absl::StatusOr<Objects> SelectPicks(const ParsedInstruction& parsed, const domain::SceneDescription& scene,
                                      const std::set<std::string>& already_moved) const;
  absl::StatusOr<std::vector<domain::Subtask>> BuildStack(const ParsedInstruction& parsed, Objects picks,
                                                          const domain::SceneDescription& scene) const;
  absl::StatusOr<std::vector<domain::Subtask>> BuildPlacements(const ParsedInstruction& parsed, const Objects& picks,
                                                               const domain::SceneDescription& scene) const;

  // starting_with / ending_with as precedence edges over placement subtasks (towers reorder instead).
  absl::Status ApplyOrdering(const ParsedInstruction& parsed, const domain::SceneDescription& scene,
                             std::vector<domain::Subtask>& subtasks) const;

  RulesBackendConfig config_;
};

// Precedence implied by placements alone: a subtask that puts something on object X comes after the subtask
// that moves X. Replaces every predecessor list. Pure function.
std::vector<domain::Subtask> InferPlacementPrecedence(std::vector<domain::Subtask> subtasks);

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_PLAN_BUILDER_H_
