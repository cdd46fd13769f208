// Parses a pick-and-place instruction of the four benchmark families (docs/architecture.md §5) into a structured intent:
// which objects to pick, where they go, and how the two are matched. It understands phrasing beyond the
// templates: synonyms ("cube", "area", "slot"), British and American spellings (from the config), plural and
// quantifier words ("every", "all", "a"), fronted places ("into the blue zone, put ..."), pick-up-and-place
// phrasing, stack phrasing ("on top of each other", "build a tower"), colour matching ("matching colours",
// "of the same colour", "a different colour"), letter symmetry ("with a horizontal axis of symmetry",
// "symmetric top to bottom", negated), kit assembly ("assemble the kit", "the holes they fit in") and location
// words for kit holes ("left", "top right", "middle").
//
// Quantities ("two of the blocks", "a", "one", numerals, "all but one"), exceptions ("except the red one", "but
// not the blue block"), spatial relations ("the block next to the red bowl", "left of", "nearest"), ordering
// ("starting with the red one") and sequences of clauses ("first ..., then ...", "after", "before", "finally")
// are part of the result. Every word must be understood: a word that is neither vocabulary nor a known filler
// ("please", "could you", "now") is a refusal naming it, never dropped.
//
// Thread-safety: Parse is const and may be called concurrently.
// Errors: INVALID_ARGUMENT when the instruction is empty or cannot be understood; the message names the words
// not understood and says what was understood and what is missing.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_INSTRUCTION_PARSER_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_INSTRUCTION_PARSER_H_

#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/domain/scene.h"
#include "services/subtask_generator/backends/rules/rules_backend_config.h"

namespace exs2d::subtask {

enum class Quantity {
  kUnspecified,
  kOne,  // "the red block": one definite object.
  kAny,  // "a blue bowl": any one matching object (for several picks: a different one each).
  kAll,  // "all the blocks", "every block", "the red blocks".
};

enum class SymmetryAxis {
  kNone,        // No symmetry condition.
  kHorizontal,  // Top-bottom mirror axis (B C D E H I K O X).
  kVertical,    // Left-right mirror axis (A H I M O T U V W X Y).
  kHalfTurn,    // Looks the same turned upside down, i.e. rotated by 180 degrees (H I N O S X Z).
};

// A spatial relation to another object that narrows a noun phrase ("the block next to the red bowl").
enum class Relation {
  kNone,
  kNextTo,    // "next to", "beside", "near", "nearest (to)", "closest to": the nearest candidate(s).
  kFarthest,  // "farthest from", "furthest from".
  kLeftOf,    // "left of", "to the left of": on the "left" side of the reference (RulesBackendConfig view).
  kRightOf,   // "right of", "to the right of".
  kInside,    // "in the red bowl", "on the green zone": the candidate's centre lies in the reference's footprint.
};

enum class ColorRelation {
  kNone,
  kSame,       // Each pick goes to a target of its own colour.
  kDifferent,  // Each pick goes to a target of another colour.
};

// One noun phrase: the objects it can denote.
struct ObjectQuery {
  std::set<domain::ObjectCategory> categories;  // Empty: any category.
  std::string noun;                             // The head noun as written (singular), e.g. "block".
  std::string color;                            // Canonical colour, or empty.
  std::string label;                            // "E" or a shape name ("plus"), or empty.
  std::vector<std::string> locations;           // Canonical: "left", "right", "top", "bottom", "middle".
  Quantity quantity = Quantity::kUnspecified;
  int count = 0;      // "two of the blocks", "3 letters", "one block": exactly this many (0: as `quantity` says).
  int leave_out = 0;  // "all but one": every match except this many (the last ones in scene order).
  bool square_head = false;  // The head noun is "square", which names a zone as well as a kit shape.
  bool rest = false;         // "the rest", "the others", "the remaining blocks": what earlier clauses left.
  std::vector<ObjectQuery> excluded;  // "except the red one", "but not the blue block": never these.
  Relation relation = Relation::kNone;
  // The relation's reference object ("the red bowl" of "next to the red bowl"); empty for a bare "nearest",
  // which is relative to the instruction's target.
  std::vector<ObjectQuery> reference;
  // "the red and blue blocks", "the D and the X", "the red, green and orange blocks": an object matching any
  // alternative matches too (each alternative carries its own colour/label; the noun is shared).
  std::vector<ObjectQuery> alternatives;

  // True when the phrase says anything about which objects it means.
  bool HasContent() const { return !categories.empty() || !color.empty() || !label.empty(); }
  // "all green block", "a blue bowl", "the left E hole": for logs and "understood: ..." notes.
  std::string Summary() const;
  // The same words without the article or quantity: "brown zone", "left E hole" ("the scene has no ...").
  std::string Description() const;
};

enum class Intent {
  kPlace,        // Put the picked objects at/in/on the target(s).
  kStack,        // Stack the picked blocks into one tower on the target (chain precedence).
  kAssembleKit,  // Put every kit piece in a kit hole of its shape.
};

struct ParsedInstruction {
  Intent intent = Intent::kPlace;
  ObjectQuery pick;
  ObjectQuery target;
  ColorRelation color_relation = ColorRelation::kNone;
  SymmetryAxis symmetry = SymmetryAxis::kNone;
  bool symmetry_negated = false;  // "letters without a horizontal axis of symmetry".
  // "starting with the red one" / "ending with the blue block": the subtasks whose pick matches go first (last);
  // the others wait for them (precedence edges). Empty or one query each.
  std::vector<ObjectQuery> starting_with;
  std::vector<ObjectQuery> ending_with;
  // Clauses in sequence ("first ..., then ...", "after ...", "before ...", "finally ..."): items of one group
  // may run in any order; every item of group g + 1 waits for group g. Set by ParseAll; 0 for Parse.
  int sequence_group = 0;
  // "one at a time", "one by one", "one after another": every subtask waits for the one before it.
  bool one_at_a_time = false;

  // "stack [all block] on [green zone]": for error messages and logs.
  std::string Summary() const;
};

class InstructionParser {
 public:
  explicit InstructionParser(const RulesBackendConfig& config);

  absl::StatusOr<ParsedInstruction> Parse(absl::string_view instruction) const;

  // Every pick-and-place the instruction asks for: one, or one per item of a list ("put the red E in the left
  // E hole, the blue T in the T hole and the green L in the L hole"), or one per clause of a sequence ("first
  // put ..., then ...", "after ..., ...", "... before ...", "..., finally ..."), with sequence_group set. A
  // plain list is taken only when every item reads as a placement on its own; otherwise the whole instruction
  // is one (Parse). A sequence needs every clause understood: the first clause that is not is the error.
  absl::StatusOr<std::vector<ParsedInstruction>> ParseAll(absl::string_view instruction) const;

 private:
  std::vector<std::string> Tokenize(absl::string_view instruction) const;
  // `allow_and`: "and" joins alternatives (pick phrases); in a place phrase it is a word not understood.
  ObjectQuery ParseNounPhrase(const std::vector<std::string>& words, std::vector<std::string>* unknown,
                              bool allow_and = true) const;
  ObjectQuery ParseSimpleNounPhrase(const std::vector<std::string>& words, std::vector<std::string>* unknown) const;
  // Parse, optionally accepting a clause that names no place ("then the blue one": ParseAll supplies it).
  absl::StatusOr<ParsedInstruction> ParseClause(absl::string_view instruction, bool target_optional) const;

  std::map<std::string, std::string> colors_;  // Any spelling -> canonical colour.
  std::map<std::string, std::string> shapes_;  // Any spelling -> canonical shape.
};

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_RULES_INSTRUCTION_PARSER_H_
