#include "services/subtask_generator/backends/rules/instruction_parser.h"

#include <algorithm>
#include <cctype>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "common/status/status_macros.h"

namespace exs2d::subtask {
namespace {

using domain::ObjectCategory;
using Words = std::vector<std::string>;

constexpr absl::string_view kVerbMarker = "<verb>";

const std::set<std::string>& Prepositions() {
  static const auto* const kSet = new std::set<std::string>{"in", "into", "inside", "on", "onto", "to", "at",
                                                            "within", "over", "atop", "upon"};
  return *kSet;
}

const std::set<std::string>& Verbs() {
  static const auto* const kSet = new std::set<std::string>{
      "put",     "place",    "move",    "set",      "drop",   "transfer", "bring",  "get",     "take",
      "insert",  "position", "lay",     "deposit",  "sort",   "arrange",  "assemble", "complete", "fill",
      "finish",  "pick",     "grab",    "lift",     "carry",  "relocate", "load",   "pack",    "build",
      "make",    "form",     "solve",   "assembling", "placing", "putting", "moving", "fit",
      "return",  "shift",    "push",    "stick",    "organize", "organise", "group", "gather",
      "collect", "sorting",  "fitting", "match",    "pair",   "up",       "and",    "then",   "also", "create",
      "find",    "select",   "choose",  "identify", "locate", "pile",     "stack",  "moved",  "placed"};
  return *kSet;
}

const std::set<std::string>& Fillers() {
  static const auto* const kSet = new std::set<std::string>{
      "please", "kindly", "can",  "could", "would", "will", "you",   "robot", "now",   "go",   "ahead",
      "want",   "need",   "like", "let",   "us",    "lets", "should", "must", "be",   "are",  "is",    "so",
      "it",     "them",   "they", "we",    "just",  "carefully", "gently", "quickly", "simply", "try", "do",
      "for",    "me",     "there", "here", "away", "down"};
  return *kSet;
}

// Removes every occurrence of `sequence` from `words`; true when one was found.
bool RemoveSequence(Words& words, const Words& sequence) {
  bool found = false;
  for (size_t i = 0; i + sequence.size() <= words.size();) {
    if (std::equal(sequence.begin(), sequence.end(), words.begin() + static_cast<long>(i))) {
      words.erase(words.begin() + static_cast<long>(i), words.begin() + static_cast<long>(i + sequence.size()));
      found = true;
    } else {
      ++i;
    }
  }
  return found;
}

void ReplaceSequence(Words& words, const Words& sequence, const Words& replacement) {
  for (size_t i = 0; i + sequence.size() <= words.size();) {
    if (std::equal(sequence.begin(), sequence.end(), words.begin() + static_cast<long>(i))) {
      words.erase(words.begin() + static_cast<long>(i), words.begin() + static_cast<long>(i + sequence.size()));
      words.insert(words.begin() + static_cast<long>(i), replacement.begin(), replacement.end());
      i += replacement.size();
    } else {
      ++i;
    }
  }
}

bool Contains(const Words& words, absl::string_view word) {
  return std::find(words.begin(), words.end(), word) != words.end();
}

bool ContainsSequence(const Words& words, const Words& sequence) {
  return std::search(words.begin(), words.end(), sequence.begin(), sequence.end()) != words.end();
}

// Singular head nouns and their categories.
const std::map<std::string, std::set<ObjectCategory>>& CategoryNouns() {
  static const auto* const kMap = new std::map<std::string, std::set<ObjectCategory>>{
      {"block", {ObjectCategory::kBlock}},     {"cube", {ObjectCategory::kBlock}},
      {"brick", {ObjectCategory::kBlock}},     {"bowl", {ObjectCategory::kBowl}},
      {"cup", {ObjectCategory::kBowl}},        {"dish", {ObjectCategory::kBowl}},
      {"zone", {ObjectCategory::kZone}},       {"area", {ObjectCategory::kZone}},
      {"region", {ObjectCategory::kZone}},     {"target", {ObjectCategory::kZone}},
      {"pad", {ObjectCategory::kZone}},        {"mat", {ObjectCategory::kZone}},
      {"patch", {ObjectCategory::kZone}},      {"letter", {ObjectCategory::kLetter, ObjectCategory::kKitPiece}},
      {"character", {ObjectCategory::kLetter, ObjectCategory::kKitPiece}},
      {"hole", {ObjectCategory::kKitHole}},    {"slot", {ObjectCategory::kKitHole}},
      {"cavity", {ObjectCategory::kKitHole}},  {"cutout", {ObjectCategory::kKitHole}},
      {"socket", {ObjectCategory::kKitHole}},  {"recess", {ObjectCategory::kKitHole}},
      {"opening", {ObjectCategory::kKitHole}}, {"kit", {ObjectCategory::kKit}},
      {"tray", {ObjectCategory::kKit}},        {"board", {ObjectCategory::kKit}},
  };
  return *kMap;
}

// Nouns that name any movable object.
const std::set<std::string>& GenericNouns() {
  static const auto* const kSet = new std::set<std::string>{"piece", "shape", "object", "item", "thing", "one"};
  return *kSet;
}

// Plural -> singular for the nouns above.
const std::map<std::string, std::string>& Plurals() {
  static const auto* const kMap = new std::map<std::string, std::string>{
      {"blocks", "block"},     {"cubes", "cube"},       {"bricks", "brick"},   {"bowls", "bowl"},
      {"cups", "cup"},         {"dishes", "dish"},      {"zones", "zone"},     {"areas", "area"},
      {"regions", "region"},   {"targets", "target"},   {"pads", "pad"},       {"mats", "mat"},
      {"letters", "letter"},   {"characters", "character"}, {"holes", "hole"}, {"slots", "slot"},
      {"cavities", "cavity"},  {"cutouts", "cutout"},   {"sockets", "socket"}, {"openings", "opening"},
      {"kits", "kit"},         {"pieces", "piece"},     {"shapes", "shape"},   {"objects", "object"},
      {"items", "item"},       {"things", "thing"},     {"ones", "one"},       {"recesses", "recess"},
  };
  return *kMap;
}

const std::map<std::string, std::string>& LocationWords() {
  static const auto* const kMap = new std::map<std::string, std::string>{
      {"left", "left"},     {"leftmost", "left"},    {"right", "right"},   {"rightmost", "right"},
      {"top", "top"},       {"upper", "top"},        {"topmost", "top"},   {"uppermost", "top"},
      {"bottom", "bottom"}, {"lower", "bottom"},     {"bottommost", "bottom"}, {"lowermost", "bottom"},
      {"middle", "middle"}, {"center", "middle"},    {"centre", "middle"}, {"central", "middle"},
  };
  return *kMap;
}

const std::set<std::string>& SymmetryWords() {
  static const auto* const kSet = new std::set<std::string>{
      "symmetry", "symmetric", "symmetrical", "symmetrically", "mirror", "mirrored", "asymmetric",
      "asymmetrical", "symmetries", "reflection", "reflective"};
  return *kSet;
}

// Words that may belong to a symmetry clause ("with a horizontal axis of symmetry", "that are not symmetric
// top to bottom").
const std::set<std::string>& SymmetryClauseWords() {
  static const auto* const kSet = new std::set<std::string>{
      "with", "that", "which", "are", "is", "have", "has", "having", "a", "an", "no", "not", "without",
      "horizontal", "horizontally", "vertical", "vertically", "axis", "axes", "line", "lines", "plane", "of",
      "top", "bottom", "left", "right", "up", "down", "side", "along", "about", "across", "lack", "lacking",
      "lacks", "non", "being", "whose", "own", "any", "one", "image", "its", "their", "to", "mirror",
      "symmetry", "symmetric", "symmetrical", "symmetrically", "mirrored", "asymmetric", "asymmetrical",
      "symmetries", "reflection", "reflective", "do", "does", "dont", "doesnt", "t", "and", "halves", "half",
      "each", "other", "themselves", "parts", "part", "same", "look", "looks", "identical", "flipped",
      "upside"};
  return *kSet;
}

const std::set<std::string>& ColorSameWords() {
  static const auto* const kSet = new std::set<std::string>{
      "matching", "match", "matches", "matched", "same", "corresponding", "its", "their", "own",
      "identical", "respective", "by", "correct"};
  return *kSet;
}

const std::set<std::string>& ColorDifferentWords() {
  static const auto* const kSet = new std::set<std::string>{
      "different", "other", "another", "mismatching", "mismatched", "nonmatching", "non", "wrong", "not",
      "unmatched", "differing"};
  return *kSet;
}

// Words of a colour clause besides the relation words ("with the same colour as the block").
const std::set<std::string>& ColorClauseWords() {
  static const auto* const kSet = new std::set<std::string>{"with", "of", "that", "which", "has", "have",
                                                            "having", "a", "an", "the", "in", "is", "are",
                                                            "whose", "to", "according", "based", "on"};
  return *kSet;
}

// Words that say "the hole (or bowl) that suits the piece".
const std::set<std::string>& FitWords() {
  static const auto* const kSet = new std::set<std::string>{
      "fit", "fits", "matching", "corresponding", "respective", "own", "its", "their", "correct",
      "proper", "appropriate", "belong", "belongs", "suitable", "matched", "match", "same"};
  return *kSet;
}

std::string QuantityName(Quantity quantity) {
  switch (quantity) {
    case Quantity::kOne: return "the";
    case Quantity::kAny: return "a";
    case Quantity::kAll: return "all";
    default: return "";
  }
}

}  // namespace

std::string ObjectQuery::Summary() const {
  Words words;
  if (quantity != Quantity::kUnspecified) words.push_back(QuantityName(quantity));
  for (const std::string& location : locations) words.push_back(location);
  if (!color.empty()) words.push_back(color);
  if (!label.empty()) words.push_back(label);
  if (!noun.empty()) {
    words.push_back(noun);
  } else if (categories.empty()) {
    words.push_back("object");
  }
  return absl::StrJoin(words, " ");
}

std::string ParsedInstruction::Summary() const {
  std::string verb = intent == Intent::kStack ? "stack" : intent == Intent::kAssembleKit ? "assemble" : "put";
  std::string text = absl::StrCat(verb, " [", pick.HasContent() ? pick.Summary() : "?", "]");
  if (symmetry != SymmetryAxis::kNone) {
    absl::StrAppend(&text, symmetry_negated ? " without " : " with ",
                    symmetry == SymmetryAxis::kHorizontal ? "a horizontal" : "a vertical", " symmetry axis");
  }
  absl::StrAppend(&text, " into [", target.HasContent() ? target.Summary() : "?", "]");
  if (color_relation == ColorRelation::kSame) absl::StrAppend(&text, " of the same colour");
  if (color_relation == ColorRelation::kDifferent) absl::StrAppend(&text, " of a different colour");
  return text;
}

InstructionParser::InstructionParser(const RulesBackendConfig& config) {
  for (const std::string& color : config.colors) colors_[absl::AsciiStrToLower(color)] = absl::AsciiStrToLower(color);
  for (const auto& [word, color] : config.color_synonyms) {
    colors_[absl::AsciiStrToLower(word)] = absl::AsciiStrToLower(color);
  }
  for (const std::string& shape : config.shapes) shapes_[absl::AsciiStrToLower(shape)] = absl::AsciiStrToLower(shape);
  for (const auto& [word, shape] : config.shape_synonyms) {
    shapes_[absl::AsciiStrToLower(word)] = absl::AsciiStrToLower(shape);
  }
}

std::vector<std::string> InstructionParser::Tokenize(absl::string_view instruction) const {
  std::string text;
  text.reserve(instruction.size());
  for (size_t i = 0; i < instruction.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(instruction[i]);
    if (c == '\'') {
      // "block's" -> "block", "don't" -> "dont".
      if (i + 1 < instruction.size() && (instruction[i + 1] == 's' || instruction[i + 1] == 'S') &&
          (i + 2 == instruction.size() || !std::isalnum(static_cast<unsigned char>(instruction[i + 2])))) {
        ++i;
      }
      continue;
    }
    text.push_back(std::isalnum(c) ? static_cast<char>(std::tolower(c)) : ' ');
  }
  Words words;
  for (absl::string_view piece : absl::StrSplit(text, ' ', absl::SkipEmpty())) {
    std::string word(piece);
    if (word == "colour" || word == "colours" || word == "colors" || word == "coloured" || word == "colored" ||
        word == "colouring" || word == "coloring") {
      word = "color";
    }
    words.push_back(std::move(word));
  }
  return words;
}

ObjectQuery InstructionParser::ParseNounPhrase(const Words& words, Words* unknown) const {
  ObjectQuery query;
  bool plural = false;
  bool generic = false;
  for (size_t i = 0; i < words.size(); ++i) {
    const std::string& word = words[i];
    const std::string previous = i > 0 ? words[i - 1] : "";
    const bool previous_marks_label =
        previous == "the" || previous == "letter" || colors_.count(previous) > 0 || LocationWords().count(previous) > 0;
    // A lone letter is a label; "a" only after a word that announces one ("the A", "red A", "letter A").
    if (word.size() == 1 && std::isalpha(static_cast<unsigned char>(word[0])) &&
        (word != "a" || previous_marks_label)) {
      query.label = absl::AsciiStrToUpper(word);
      continue;
    }
    if (word == "the" || word == "this" || word == "that") {
      if (query.quantity == Quantity::kUnspecified) query.quantity = Quantity::kOne;
    } else if (word == "a" || word == "an" || word == "any" || word == "some" || word == "another") {
      query.quantity = Quantity::kAny;
    } else if (word == "all" || word == "every" || word == "each" || word == "both" || word == "those" ||
               word == "these" || word == "remaining") {
      query.quantity = Quantity::kAll;
    } else if (auto color = colors_.find(word); color != colors_.end()) {
      query.color = color->second;
    } else if (auto shape = shapes_.find(word); shape != shapes_.end()) {
      query.label = shape->second;
    } else if (auto location = LocationWords().find(word); location != LocationWords().end()) {
      query.locations.push_back(location->second);
    } else if (auto singular = Plurals().find(word); singular != Plurals().end()) {
      plural = true;
      const std::string& noun = singular->second;
      if (GenericNouns().count(noun) > 0) {
        generic = true;
        if (query.noun.empty()) query.noun = noun;
      } else {
        query.noun = noun;
        query.categories = CategoryNouns().at(noun);
      }
    } else if (auto noun = CategoryNouns().find(word); noun != CategoryNouns().end()) {
      query.noun = word;
      query.categories = noun->second;
    } else if (GenericNouns().count(word) > 0) {
      generic = true;
      if (query.noun.empty()) query.noun = word;
    } else if (word == "of" || word == "shaped" || word == "with" || word == "and" || Prepositions().count(word) ||
               word == "side" || word == "hand" || word == "most" || word == "corner" || word == "part" ||
               word == "end" || word == "one" || word == "single" || word == "small" || word == "empty" ||
               word == "same" || word == "fit" || word == "fits" || word == "belong" || word == "belongs" ||
               word == "matching" || word == "corresponding" || word == "respective" || word == "own" ||
               word == "its" || word == "their" || word == "correct" || word == "proper" ||
               word == "appropriate" || word == "suitable" || word == "where" || word == "which" ||
               word == "kit" || word == "from" || word == "as" || word == "table") {
      // Connectives and words that carry no selection of their own.
    } else if (Fillers().count(word) > 0) {
    } else {
      unknown->push_back(word);
    }
  }
  if (generic && query.categories.empty()) {
    query.categories = {ObjectCategory::kBlock, ObjectCategory::kLetter, ObjectCategory::kKitPiece};
  }
  // "the red plus block" names a kit piece; Ravens calls kit pieces "blocks".
  if (!query.label.empty() && query.categories.count(ObjectCategory::kBlock) > 0) {
    query.categories.insert(ObjectCategory::kKitPiece);
    query.categories.insert(ObjectCategory::kLetter);
  }
  // A bare label ("the red E") may be a letter or a kit piece.
  if (!query.label.empty() && query.categories.empty()) {
    query.categories = {ObjectCategory::kLetter, ObjectCategory::kKitPiece, ObjectCategory::kBlock};
  }
  if (plural) query.quantity = Quantity::kAll;
  return query;
}

absl::StatusOr<std::vector<ParsedInstruction>> InstructionParser::ParseAll(absl::string_view instruction) const {
  std::vector<std::string> segments;
  std::string current;
  const std::string lower = absl::AsciiStrToLower(instruction);
  for (size_t i = 0; i < lower.size(); ++i) {
    const bool comma = lower[i] == ',' || lower[i] == ';';
    const bool conjunction = lower.compare(i, 5, " and ") == 0;
    if (comma || conjunction) {
      if (!absl::StripAsciiWhitespace(current).empty()) segments.push_back(current);
      current.clear();
      if (conjunction) i += 4;
      continue;
    }
    current.push_back(lower[i]);
  }
  if (!absl::StripAsciiWhitespace(current).empty()) segments.push_back(current);
  // A leading vocative or filler ("robot, put ...") is no item of its own.
  while (segments.size() >= 2 && !Parse(segments[0]).ok()) {
    segments[1] = absl::StrCat(segments[0], " ", segments[1]);
    segments.erase(segments.begin());
  }
  if (segments.size() >= 2) {
    std::vector<ParsedInstruction> items;
    for (size_t i = 0; i < segments.size(); ++i) {
      absl::StatusOr<ParsedInstruction> item = Parse(segments[i]);
      if (!item.ok() && i > 0) item = Parse(absl::StrCat("put ", segments[i]));
      if (!item.ok() || item->intent != Intent::kPlace || item->symmetry != SymmetryAxis::kNone ||
          item->color_relation != ColorRelation::kNone) {
        items.clear();
        break;
      }
      items.push_back(*std::move(item));
    }
    if (!items.empty()) return items;
  }
  ASSIGN_OR_RETURN(ParsedInstruction whole, Parse(instruction));
  return std::vector<ParsedInstruction>{std::move(whole)};
}

absl::StatusOr<ParsedInstruction> InstructionParser::Parse(absl::string_view instruction) const {
  Words words = Tokenize(instruction);
  if (words.empty()) return absl::InvalidArgumentError("instruction is empty");
  ParsedInstruction parsed;

  // Stack phrasing.
  bool stack = false;
  for (const Words& phrase :
       {Words{"on", "top", "of", "each", "other"}, Words{"on", "top", "of", "one", "another"},
        Words{"one", "on", "top", "of", "another"}, Words{"one", "on", "top", "of", "the", "other"},
        Words{"on", "top", "of", "one", "other"}, Words{"on", "each", "other"}, Words{"one", "above", "another"},
        Words{"into", "a", "single"}, Words{"in", "a", "single"}}) {
    stack |= RemoveSequence(words, phrase);
  }
  for (const std::string stack_word : {"stack", "stacks", "stacked", "stacking", "pile", "piled", "piling",
                                       "tower", "towers", "heap"}) {
    if (Contains(words, stack_word)) {
      stack = true;
      // The stack word is the verb of "stack the blocks": keep a verb in its place.
      ReplaceSequence(words, {stack_word}, {"put"});
    }
  }
  ReplaceSequence(words, {"on", "top", "of"}, {"on"});
  ReplaceSequence(words, {"in", "to"}, {"into"});
  ReplaceSequence(words, {"on", "to"}, {"onto"});
  if (words.size() > 1 && words[0] == "i") words.erase(words.begin());

  // Symmetry clause.
  for (size_t s = 0; s < words.size(); ++s) {
    if (SymmetryWords().count(words[s]) == 0) continue;
    size_t begin = s;
    while (begin > 0 && SymmetryClauseWords().count(words[begin - 1]) > 0) --begin;
    size_t end = s + 1;
    while (end < words.size() && SymmetryClauseWords().count(words[end]) > 0) {
      if (words[end] == "to" && !(end + 1 < words.size() && (words[end + 1] == "bottom" || words[end + 1] == "right" ||
                                                             words[end + 1] == "side" || words[end + 1] == "down"))) {
        break;
      }
      ++end;
    }
    const Words clause(words.begin() + static_cast<long>(begin), words.begin() + static_cast<long>(end));
    const bool horizontal = Contains(clause, "horizontal") || Contains(clause, "horizontally") ||
                            ContainsSequence(clause, {"top", "bottom"}) || ContainsSequence(clause, {"top", "to", "bottom"}) ||
                            ContainsSequence(clause, {"top", "and", "bottom"}) || ContainsSequence(clause, {"up", "down"}) ||
                            ContainsSequence(clause, {"upside", "down"});
    const bool vertical = Contains(clause, "vertical") || Contains(clause, "vertically") ||
                          ContainsSequence(clause, {"left", "right"}) ||
                          ContainsSequence(clause, {"left", "to", "right"}) ||
                          ContainsSequence(clause, {"left", "and", "right"}) ||
                          ContainsSequence(clause, {"side", "to", "side"});
    if (horizontal == vertical) {
      return absl::InvalidArgumentError(absl::StrCat(
          "instruction \"", instruction, "\": understood a symmetry condition \"", absl::StrJoin(clause, " "),
          "\" but not its axis; say \"horizontal axis of symmetry\" (top-bottom mirror) or \"vertical axis of "
          "symmetry\" (left-right mirror)"));
    }
    parsed.symmetry = horizontal ? SymmetryAxis::kHorizontal : SymmetryAxis::kVertical;
    for (const std::string negation : {"not", "no", "without", "asymmetric", "asymmetrical", "lack", "lacking",
                                       "lacks", "non", "dont", "doesnt"}) {
      if (Contains(clause, negation)) parsed.symmetry_negated = true;
    }
    // "letters with no axis of symmetry" keeps begin's "with": drop the whole clause.
    words.erase(words.begin() + static_cast<long>(begin), words.begin() + static_cast<long>(end));
    break;
  }

  // Colour relation clause.
  bool generic_match = false;
  for (size_t c = 0; c < words.size(); ++c) {
    if (words[c] != "color") continue;
    size_t begin = c;
    bool same = false;
    bool different = false;
    while (begin > 0 && c - begin < 6) {
      const std::string& word = words[begin - 1];
      if (ColorSameWords().count(word) > 0) {
        same = true;
      } else if (ColorDifferentWords().count(word) > 0) {
        different = true;
      } else if (ColorClauseWords().count(word) == 0 && CategoryNouns().count(word) == 0 &&
                 Plurals().count(word) == 0) {
        break;
      }
      --begin;
    }
    // Stop the clause's left end at its first connective, so "the blocks in the bowls with matching colours"
    // keeps "the bowls".
    while (begin < c && (CategoryNouns().count(words[begin]) > 0 || Plurals().count(words[begin]) > 0 ||
                         Prepositions().count(words[begin]) > 0 || words[begin] == "the" || words[begin] == "a")) {
      ++begin;
    }
    size_t end = c + 1;
    // "... the same colour as the block" / "... colour to the block": the comparison names the pick again.
    if (end < words.size() && (words[end] == "as" || words[end] == "than" || words[end] == "from")) {
      ++end;
      while (end < words.size() && Prepositions().count(words[end]) == 0 && words[end] != "<verb>") ++end;
    }
    if (end < words.size() && (words[end] == "match" || words[end] == "matching" || words[end] == "matches" ||
                               words[end] == "matched")) {
      same = true;
      ++end;
    }
    if (!same && !different) same = words.size() > c + 1 && words[c + 1] == "match";
    if (!same && !different) {
      // A bare "colour" ("sort the blocks into the bowls by colour" handled by "by"): assume matching.
      same = true;
    }
    parsed.color_relation = different ? ColorRelation::kDifferent : ColorRelation::kSame;
    words.erase(words.begin() + static_cast<long>(begin), words.begin() + static_cast<long>(end));
    break;
  }

  // Kit assembly.
  const bool mentions_kit = Contains(words, "kit") || Contains(words, "kits");
  bool assemble = false;
  for (const std::string verb : {"assemble", "complete", "fill", "finish", "solve", "assembling", "build"}) {
    if (Contains(words, verb) && mentions_kit) assemble = true;
  }
  for (const std::string& word : words) {
    if (FitWords().count(word) > 0) generic_match = true;
  }

  // Mark verbs, drop fillers, pronouns and trailing clauses like "they fit in".
  Words cleaned;
  for (const std::string& word : words) {
    if (Verbs().count(word) > 0) {
      // "I want you to put": an infinitive's "to" is no place.
      if (!cleaned.empty() && cleaned.back() == "to") cleaned.pop_back();
      if (cleaned.empty() || cleaned.back() != kVerbMarker) cleaned.emplace_back(kVerbMarker);
    } else if (Fillers().count(word) > 0) {
    } else {
      cleaned.push_back(word);
    }
  }
  while (!cleaned.empty() && (Prepositions().count(cleaned.back()) > 0 || cleaned.back() == kVerbMarker ||
                              FitWords().count(cleaned.back()) > 0)) {
    cleaned.pop_back();
  }

  Words pick_words;
  Words target_words;
  Words unknown;
  size_t first = 0;
  while (first < cleaned.size() && cleaned[first] == kVerbMarker) ++first;
  if (first < cleaned.size() && Prepositions().count(cleaned[first]) > 0) {
    // Fronted place: "into the blue zone, put the letters ...".
    size_t verb = first + 1;
    while (verb < cleaned.size() && cleaned[verb] != kVerbMarker) ++verb;
    target_words.assign(cleaned.begin() + static_cast<long>(first + 1), cleaned.begin() + static_cast<long>(verb));
    for (size_t i = verb; i < cleaned.size(); ++i) {
      if (cleaned[i] != kVerbMarker) pick_words.push_back(cleaned[i]);
    }
  } else {
    Words flat;
    for (const std::string& word : cleaned) {
      if (word != kVerbMarker) flat.push_back(word);
    }
    bool split = false;
    for (size_t p = 0; p < flat.size(); ++p) {
      if (Prepositions().count(flat[p]) == 0) continue;
      Words left(flat.begin(), flat.begin() + static_cast<long>(p));
      Words right(flat.begin() + static_cast<long>(p + 1), flat.end());
      Words ignored;
      if (ParseNounPhrase(left, &ignored).HasContent() && ParseNounPhrase(right, &ignored).HasContent()) {
        pick_words = std::move(left);
        target_words = std::move(right);
        split = true;
        break;
      }
    }
    if (!split) pick_words = std::move(flat);
  }
  parsed.pick = ParseNounPhrase(pick_words, &unknown);
  parsed.target = ParseNounPhrase(target_words, &unknown);

  // Ravens calls kit pieces "blocks": "put all the blocks inside the holes they fit in".
  if (parsed.target.categories.count(ObjectCategory::kKitHole) > 0 &&
      parsed.pick.categories.count(ObjectCategory::kBlock) > 0) {
    parsed.pick.categories.insert(ObjectCategory::kKitPiece);
    parsed.pick.categories.insert(ObjectCategory::kLetter);
  }
  // A pick phrase that names the kit ("assemble the kit") is no pick phrase.
  if (assemble && (!parsed.pick.HasContent() || parsed.pick.categories == std::set<ObjectCategory>{ObjectCategory::kKit})) {
    parsed.intent = Intent::kAssembleKit;
    parsed.pick = ObjectQuery{};
    parsed.pick.categories = {ObjectCategory::kKitPiece};
    parsed.pick.noun = "piece";
    parsed.pick.quantity = Quantity::kAll;
    parsed.target = ObjectQuery{};
    parsed.target.categories = {ObjectCategory::kKitHole};
    parsed.target.noun = "hole";
    parsed.target.quantity = Quantity::kAll;
    return parsed;
  }
  if (parsed.target.categories == std::set<ObjectCategory>{ObjectCategory::kKitHole} && parsed.target.label.empty() &&
      parsed.pick.quantity == Quantity::kAll && parsed.pick.label.empty() && parsed.pick.color.empty()) {
    parsed.intent = Intent::kAssembleKit;
  }
  // "put the blocks in the matching bowls": matching with no other cue means matching colours.
  if (generic_match && parsed.color_relation == ColorRelation::kNone &&
      parsed.target.categories.count(ObjectCategory::kKitHole) == 0 && parsed.target.color.empty()) {
    parsed.color_relation = ColorRelation::kSame;
  }
  if (stack) parsed.intent = Intent::kStack;

  const std::string unknown_note =
      unknown.empty() ? "" : absl::StrCat("; words not understood: ", absl::StrJoin(unknown, ", "));
  if (!parsed.pick.HasContent()) {
    return absl::InvalidArgumentError(absl::StrCat("instruction \"", instruction,
                                                   "\" is not understood: no object to pick was found (understood: ",
                                                   parsed.Summary(), unknown_note, ")"));
  }
  if (!parsed.target.HasContent() && parsed.intent != Intent::kStack) {
    return absl::InvalidArgumentError(absl::StrCat("instruction \"", instruction,
                                                   "\" is not understood: no place to put the objects was found "
                                                   "(understood: ", parsed.Summary(), unknown_note, ")"));
  }
  if (!unknown.empty() && (parsed.pick.categories.empty() || (parsed.target.HasContent() && parsed.target.categories.empty()))) {
    return absl::InvalidArgumentError(absl::StrCat("instruction \"", instruction, "\" is not understood (understood: ",
                                                   parsed.Summary(), unknown_note, ")"));
  }
  return parsed;
}

}  // namespace exs2d::subtask
