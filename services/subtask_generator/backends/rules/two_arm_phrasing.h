// The rules backend's phrasing of the two families of issue 16 (sim/tasks: "roll-in-bowl-then-lid",
// "carry-tray-to-stand"), which the general instruction parser does not cover: rolls into the bowls of their
// colour, then each bowl's lid ("put each roll in its bowl and cover it with its lid"), and a tray carried by
// both handles at once onto a stand ("lift the tray with both arms and set it on the stand"), and the cloth
// of "fold-cloth" folded in half by its two near corners at once ("fold the cloth in half").
//
// An instruction is taken here when it names rolls and lids, a tray and a stand, or a cloth (or towel); every
// other instruction goes to the general parser (Matches is false). Every word must be understood, as in the
// general parser: a word outside this phrasing's vocabulary is INVALID_ARGUMENT naming it.
//
// Plans: one "put the red roll in the red bowl" per roll whose bowl it is not in yet, then "cover the red
// bowl with the red lid" per bowl whose lid is not on yet, after that bowl's roll subtask (when there is
// one). The tray: "put the left handle of the blue tray on the gray stand" and the right one, in
// simultaneity group "carry_tray" (one round, one per arm). Left is the +y end (RulesBackendConfig's
// default view: the arms face +x). The cloth: "fold the near left corner of the orange cloth onto its far
// left corner" and the right one, in simultaneity group "fold_cloth"; near is the arms' side (low x). Scene
// objects: cloths are kit pieces labelled "cloth"; rolls are blocks labelled "roll", lids kit pieces labelled
// "lid", trays kit pieces labelled "tray", stands zones labelled "stand" (the sim families' conventions).
//
// Thread-safety: stateless; safe from any thread. Errors: INVALID_ARGUMENT naming the word not understood,
// or the object the scene lacks ("the scene has no red bowl for the red roll").
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_TWO_ARM_PHRASING_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_TWO_ARM_PHRASING_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/domain/scene.h"
#include "common/domain/subtask.h"

namespace exs2d::subtask {

class TwoArmPhrasing final {
 public:
  // `colors`: the colour words the backend knows (RulesBackendConfig::colors).
  explicit TwoArmPhrasing(std::vector<std::string> colors) : colors_(std::move(colors)) {}

  // True when the instruction names rolls and lids, a tray and a stand, or a cloth.
  bool Matches(absl::string_view instruction) const;

  absl::StatusOr<std::vector<domain::Subtask>> Build(absl::string_view instruction,
                                                     const domain::SceneDescription& scene) const;

 private:
  std::vector<std::string> colors_;
};

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_TWO_ARM_PHRASING_H_
