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
      "for",    "me",     "there", "here", "away", "down", "okay", "ok", "hey", "hi", "hello", "thanks", "thank",
      "pls",    "plz",    "if",    "mind", "possible", "yourself", "goes", "belongs"};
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
      {"spot", {ObjectCategory::kZone}},       {"marking", {ObjectCategory::kZone}},
      {"outline", {ObjectCategory::kZone}},    {"field", {ObjectCategory::kZone}},
      {"section", {ObjectCategory::kZone}},    {"container", {ObjectCategory::kBowl}},
      {"basin", {ObjectCategory::kBowl}},      {"receptacle", {ObjectCategory::kBowl}},
      {"pot", {ObjectCategory::kBowl}},        {"glyph", {ObjectCategory::kLetter, ObjectCategory::kKitPiece}},
      {"gap", {ObjectCategory::kKitHole}},     {"indentation", {ObjectCategory::kKitHole}},
      {"compartment", {ObjectCategory::kKitHole}},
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
      {"spots", "spot"},       {"markings", "marking"}, {"outlines", "outline"}, {"fields", "field"},
      {"sections", "section"}, {"containers", "container"}, {"basins", "basin"}, {"receptacles", "receptacle"},
      {"pots", "pot"},         {"glyphs", "glyph"},     {"gaps", "gap"},       {"indentations", "indentation"},
      {"compartments", "compartment"}, {"others", "one"},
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
      "upside", "the", "when", "turned", "turn", "rotated", "rotation", "rotational", "rotationally", "180",
      "degrees", "degree", "still", "even", "remain", "remains", "stay", "stays", "appear", "appears", "flip",
      "unchanged", "under", "by", "seem", "seems", "if", "you", "them", "it", "around", "round"};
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

// "two" -> 2, "3" -> 3; 0 when `word` is no number.
int NumberWord(const std::string& word) {
  static const auto* const kMap = new std::map<std::string, int>{
      {"one", 1}, {"two", 2},   {"three", 3}, {"four", 4}, {"five", 5},   {"six", 6},  {"seven", 7},
      {"eight", 8}, {"nine", 9}, {"ten", 10}, {"single", 1}, {"pair", 2}, {"couple", 2}};
  if (auto it = kMap->find(word); it != kMap->end()) return it->second;
  if (!word.empty() && word.size() <= 2 && std::all_of(word.begin(), word.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
    return std::stoi(word);
  }
  return 0;
}

constexpr absl::string_view kRelNext = "<next_to>";
constexpr absl::string_view kRelFar = "<farthest_from>";
constexpr absl::string_view kRelLeft = "<left_of>";
constexpr absl::string_view kRelRight = "<right_of>";

Relation RelationOf(absl::string_view token) {
  if (token == kRelNext) return Relation::kNextTo;
  if (token == kRelFar) return Relation::kFarthest;
  if (token == kRelLeft) return Relation::kLeftOf;
  if (token == kRelRight) return Relation::kRightOf;
  return Relation::kNone;
}

// Multi-word relation phrases -> one token, longest first.
void MarkRelations(Words& words) {
  const std::vector<std::pair<Words, absl::string_view>> phrases = {
      {{"to", "the", "left", "of"}, kRelLeft},   {{"on", "the", "left", "of"}, kRelLeft},
      {{"to", "the", "left", "side", "of"}, kRelLeft}, {{"left", "of"}, kRelLeft},
      {{"to", "the", "right", "of"}, kRelRight}, {{"on", "the", "right", "of"}, kRelRight},
      {{"to", "the", "right", "side", "of"}, kRelRight}, {{"right", "of"}, kRelRight},
      {{"next", "to"}, kRelNext},   {{"close", "to"}, kRelNext},   {{"closest", "to"}, kRelNext},
      {{"nearest", "to"}, kRelNext}, {{"near", "to"}, kRelNext},   {{"beside"}, kRelNext},
      {{"near"}, kRelNext},         {{"nearest"}, kRelNext},      {{"closest"}, kRelNext},
      {{"alongside"}, kRelNext},    {{"farthest", "from"}, kRelFar}, {{"furthest", "from"}, kRelFar},
      {{"farthest", "away", "from"}, kRelFar}, {{"farthest"}, kRelFar}, {{"furthest"}, kRelFar}};
  for (const auto& [phrase, token] : phrases) ReplaceSequence(words, phrase, {std::string(token)});
}

bool IsRelationToken(const std::string& word) { return RelationOf(word) != Relation::kNone; }

std::string RelationName(Relation relation) {
  switch (relation) {
    case Relation::kNextTo: return "next to";
    case Relation::kFarthest: return "farthest from";
    case Relation::kLeftOf: return "left of";
    case Relation::kRightOf: return "right of";
    case Relation::kInside: return "in";
    default: return "";
  }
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
  if (count > 0) {
    words.push_back(absl::StrCat(count));
  } else if (quantity != Quantity::kUnspecified) {
    words.push_back(QuantityName(quantity));
  }
  if (leave_out > 0) words.push_back(absl::StrCat("but ", leave_out));
  const std::string description = Description();
  if (!description.empty()) words.push_back(description);
  return absl::StrJoin(words, " ");
}

std::string ObjectQuery::Description() const {
  Words words;
  if (rest) words.push_back("other");
  for (const std::string& location : locations) words.push_back(location);
  if (!color.empty()) words.push_back(color);
  if (!label.empty()) words.push_back(label);
  if (!noun.empty()) {
    words.push_back(noun);
  } else if (categories.empty() && label.empty()) {
    words.push_back("object");
  }
  if (relation != Relation::kNone) {
    words.push_back(RelationName(relation));
    words.push_back(reference.empty() ? "the target" : absl::StrCat("the ", reference.front().Description()));
  }
  for (const ObjectQuery& alternative : alternatives) {
    words.push_back(absl::StrCat("and ", alternative.Description()));
  }
  for (const ObjectQuery& exception : excluded) {
    words.push_back(absl::StrCat("except the ", exception.Description()));
  }
  return absl::StrJoin(words, " ");
}

std::string ParsedInstruction::Summary() const {
  std::string verb = intent == Intent::kStack ? "stack" : intent == Intent::kAssembleKit ? "assemble" : "put";
  std::string text = absl::StrCat(verb, " [", pick.HasContent() ? pick.Summary() : "?", "]");
  if (symmetry != SymmetryAxis::kNone) {
    if (symmetry == SymmetryAxis::kHalfTurn) {
      absl::StrAppend(&text, symmetry_negated ? " that do not look" : " that look", " the same upside down");
    } else {
      absl::StrAppend(&text, symmetry_negated ? " without " : " with ",
                      symmetry == SymmetryAxis::kHorizontal ? "a horizontal" : "a vertical", " symmetry axis");
    }
  }
  absl::StrAppend(&text, " into [", target.HasContent() ? target.Summary() : "?", "]");
  if (color_relation == ColorRelation::kSame) absl::StrAppend(&text, " of the same colour");
  if (color_relation == ColorRelation::kDifferent) absl::StrAppend(&text, " of a different colour");
  if (!starting_with.empty()) absl::StrAppend(&text, ", starting with [", starting_with.front().Summary(), "]");
  if (!ending_with.empty()) absl::StrAppend(&text, ", ending with [", ending_with.front().Summary(), "]");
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

ObjectQuery InstructionParser::ParseNounPhrase(const Words& words, Words* unknown, bool allow_and) const {
  // Coordination: "the red and blue blocks", "the D and the X", "red, green and orange" (the comma is gone, so
  // two colours in a row join too). Only before a relation or a modifier ("next to the red and blue bowls" is
  // left to the reference's own phrase).
  Words joined;
  std::vector<Words> conjuncts(1);
  bool coordinated = false;
  for (size_t i = 0; i < words.size(); ++i) {
    const std::string& word = words[i];
    if (IsRelationToken(word) || (Prepositions().count(word) > 0 && !conjuncts.back().empty())) {
      conjuncts.back().insert(conjuncts.back().end(), words.begin() + static_cast<long>(i), words.end());
      break;
    }
    const bool colour_after_colour = colors_.count(word) > 0 && !conjuncts.back().empty() &&
                                     colors_.count(conjuncts.back().back()) > 0;
    if ((word == "and" || word == "or") && !conjuncts.back().empty() && i + 1 < words.size()) {
      if (word == "and" && !allow_and) {
        unknown->push_back("and");
        continue;
      }
      conjuncts.emplace_back();
      coordinated = true;
      continue;
    }
    if (colour_after_colour) {
      conjuncts.emplace_back();
      coordinated = true;
    }
    conjuncts.back().push_back(word);
  }
  if (!coordinated) return ParseSimpleNounPhrase(words, unknown);
  std::vector<ObjectQuery> parts;
  for (const Words& conjunct : conjuncts) parts.push_back(ParseSimpleNounPhrase(conjunct, unknown));
  const ObjectQuery& last = parts.back();
  for (ObjectQuery& part : parts) {
    if (part.categories.empty()) {
      part.categories = last.categories;
      part.noun = last.noun;
    }
    if (!part.HasContent()) unknown->push_back("and");
    part.quantity = Quantity::kAll;
  }
  ObjectQuery query = parts.front();
  query.alternatives.assign(parts.begin() + 1, parts.end());
  return query;
}

ObjectQuery InstructionParser::ParseSimpleNounPhrase(const Words& words, Words* unknown) const {
  ObjectQuery query;
  bool plural = false;
  bool generic = false;
  bool head_seen = false;  // A category noun was read: a following preposition starts a modifier.
  for (size_t i = 0; i < words.size(); ++i) {
    const std::string& word = words[i];
    const std::string previous = i > 0 ? words[i - 1] : "";
    const std::string next = i + 1 < words.size() ? words[i + 1] : "";
    const bool previous_marks_label =
        previous == "the" || previous == "letter" || colors_.count(previous) > 0 || LocationWords().count(previous) > 0;
    // A lone letter is a label; "a" only after a word that announces one ("the A", "red A", "letter A").
    if (word.size() == 1 && std::isalpha(static_cast<unsigned char>(word[0])) &&
        (word != "a" || previous_marks_label)) {
      query.label = absl::AsciiStrToUpper(word);
      continue;
    }
    if (const Relation relation = RelationOf(word); relation != Relation::kNone) {
      query.relation = relation;
      // "the nearest block": a superlative before the head noun, relative to the instruction's target.
      if (!head_seen && (relation == Relation::kNextTo || relation == Relation::kFarthest)) {
        const bool reference_follows = next == "the" || next == "a" || next == "an" || next == "that";
        if (!reference_follows) continue;
      }
      const Words rest(words.begin() + static_cast<long>(i + 1), words.end());
      if (rest.empty()) break;  // "the bowl nearest to it": relative to the other object of the instruction.
      ObjectQuery reference = ParseNounPhrase(rest, unknown);
      if (!reference.HasContent()) {
        unknown->push_back(absl::StrCat(RelationName(relation), " what"));
      } else {
        query.reference.push_back(std::move(reference));
      }
      break;
    }
    // "their holes in the kit", "the block on the green zone": a modifier naming another object.
    if (head_seen && (Prepositions().count(word) > 0 || word == "of") && word != "to") {
      const Words rest(words.begin() + static_cast<long>(i + 1), words.end());
      Words reference_unknown;
      ObjectQuery reference = ParseNounPhrase(rest, &reference_unknown);
      const bool names_object = !reference.categories.empty() && !reference.noun.empty() &&
                                GenericNouns().count(reference.noun) == 0;
      if (names_object) {
        unknown->insert(unknown->end(), reference_unknown.begin(), reference_unknown.end());
        // Holes and pieces are in (or belong to) the kit: the kit narrows nothing.
        const bool just_the_kit = reference.categories == std::set<ObjectCategory>{ObjectCategory::kKit} &&
                                  reference.color.empty();
        if (!just_the_kit) {
          query.relation = Relation::kInside;
          query.reference.push_back(std::move(reference));
        }
        break;
      }
    }
    // After the head noun only modifiers follow ("the hole on the left", "the kit hole of the same shape");
    // another determiner or colour would be a second object phrase glued on: not understood, never absorbed.
    if (head_seen && (word == "the" || word == "a" || word == "an" || word == "all" || word == "every" ||
                      word == "each" || word == "some" || word == "any" || word == "another" ||
                      colors_.count(word) > 0 || word == "others" || word == "rest")) {
      const bool modifier_follows = word == "the" && (LocationWords().count(next) > 0 || FitWords().count(next) > 0 ||
                                                      next == "same" || next == "kit" || next == "table");
      if (!modifier_follows) {
        for (size_t j = i; j < words.size(); ++j) {
          if (words[j] != "the" && words[j] != "a" && words[j] != "an" && Fillers().count(words[j]) == 0) {
            unknown->push_back(words[j]);
            break;
          }
        }
        break;
      }
    }
    if (word == "first" && NumberWord(next) > 0) continue;  // "the first two blocks"
    if (word == "everything" || word == "anything" || word == "else") {
      generic = true;
      query.quantity = Quantity::kAll;
      if (word == "else") query.rest = true;
      continue;
    }
    if (const int number = NumberWord(word); number > 0) {
      // "one" is a count before a noun or "of" ("one block", "one of the bowls"), else a pronoun ("the red one").
      const bool pronoun = word == "one" &&
                           (previous == "the" || previous == "that" || previous == "this" || previous == "each" ||
                            previous == "every" || previous == "any" || previous == "another" ||
                            colors_.count(previous) > 0 || LocationWords().count(previous) > 0 ||
                            (next != "of" && CategoryNouns().count(next) == 0 && Plurals().count(next) == 0 &&
                             GenericNouns().count(next) == 0 && colors_.count(next) == 0 && shapes_.count(next) == 0 &&
                             !(next.size() == 1 && std::isalpha(static_cast<unsigned char>(next[0])))));
      if (!pronoun) {
        if (word == "pair" || word == "couple") {
          if (next != "of") unknown->push_back(word);
        }
        query.count = number;
        query.quantity = number == 1 ? Quantity::kAny : Quantity::kAll;
        continue;
      }
    }
    if (word == "the" || word == "this" || word == "that") {
      if (query.quantity == Quantity::kUnspecified) query.quantity = Quantity::kOne;
    } else if (word == "a" || word == "an" || word == "any" || word == "some" || word == "another") {
      if (query.count == 0) query.quantity = Quantity::kAny;
    } else if (word == "all" || word == "every" || word == "each" || word == "both" || word == "those" ||
               word == "these") {
      if (query.count == 0) query.quantity = Quantity::kAll;
    } else if (word == "rest" || word == "remaining" || word == "other" || word == "others" ||
               word == "leftover") {
      // "the rest", "the other blocks", "the remaining ones": everything earlier clauses did not move.
      query.rest = true;
      query.quantity = Quantity::kAll;
      if (word == "rest" || word == "others") generic = true;
      if (word == "others") plural = true;
    } else if ((word == "square" || word == "squares") && CategoryNouns().count(next) == 0 &&
               Plurals().count(next) == 0 && GenericNouns().count(next) == 0) {
      // "the green square": a zone, or a square kit piece; the scene decides (PlanBuilder).
      query.label = "square";
      query.square_head = true;
      if (word == "squares") plural = true;
      head_seen = true;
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
        head_seen = true;
      }
    } else if (auto noun = CategoryNouns().find(word); noun != CategoryNouns().end()) {
      query.noun = word;
      query.categories = noun->second;
      head_seen = true;
    } else if (GenericNouns().count(word) > 0) {
      generic = true;
      if (query.noun.empty()) query.noun = word;
    } else if (word == "of" || word == "shaped" || word == "with" || word == "and" || Prepositions().count(word) ||
               word == "side" || word == "hand" || word == "most" || word == "corner" || word == "part" ||
               word == "end" || word == "one" || word == "small" || word == "empty" ||
               word == "same" || word == "fit" || word == "fits" || word == "belong" || word == "belongs" ||
               word == "matching" || word == "corresponding" || word == "respective" || word == "own" ||
               word == "its" || word == "their" || word == "correct" || word == "proper" ||
               word == "appropriate" || word == "suitable" || word == "where" || word == "which" ||
               word == "kit" || word == "from" || word == "as" || word == "table" || word == "free" ||
               word == "open" || word == "available" || word == "shape" || word == "form") {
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
  // A bare label ("the red E") may be a letter or a kit piece; a bare "square" may also be a zone.
  if (!query.label.empty() && query.categories.empty()) {
    query.categories = {ObjectCategory::kLetter, ObjectCategory::kKitPiece, ObjectCategory::kBlock};
    if (query.square_head) query.categories.insert(ObjectCategory::kZone);
  }
  if (query.square_head && query.categories.count(ObjectCategory::kZone) == 0 &&
      query.categories.count(ObjectCategory::kKitPiece) == 0) {
    query.square_head = false;  // "the square hole": a shape, not a zone.
  }
  if (plural && query.count == 0) query.quantity = Quantity::kAll;
  return query;
}

namespace {

struct Segment {
  Words words;
  bool sequence_before = false;  // This segment waits for the one before it.
  bool split_by_connective = false;  // Half of "Y after X" / "Y before X": never merged back.
  std::string joiner;  // "and" or "then" when the segment began with it (restored when segments merge).
};

bool StartsWith(const Words& words, const Words& prefix) {
  return words.size() >= prefix.size() && std::equal(prefix.begin(), prefix.end(), words.begin());
}

bool EndsWith(const Words& words, const Words& suffix) {
  return words.size() >= suffix.size() && std::equal(suffix.rbegin(), suffix.rend(), words.rbegin());
}

// Strips a leading sequence marker; true when one was there. `first` is set for "first", "to start with".
bool StripLeadingMarker(Words& words, bool* first) {
  static const auto* const kFirst = new std::vector<Words>{
      {"first", "of", "all"}, {"to", "start", "with"}, {"to", "begin", "with"}, {"to", "start"}, {"to", "begin"},
      {"firstly"}, {"first"}, {"initially"}};
  static const auto* const kLater = new std::vector<Words>{
      {"and", "then"}, {"after", "that"}, {"after", "this"}, {"after", "which"}, {"once", "done"},
      {"when", "done"}, {"once", "that", "is", "done"}, {"when", "that", "is", "done"}, {"and", "finally"},
      {"and", "lastly"}, {"and", "last"}, {"then"}, {"next"}, {"afterwards"}, {"afterward"}, {"finally"},
      {"lastly"}, {"last"}, {"second"}, {"secondly"}, {"third"}, {"thirdly"}, {"subsequently"}, {"later"}};
  for (const Words& marker : *kFirst) {
    if (StartsWith(words, marker)) {
      words.erase(words.begin(), words.begin() + static_cast<long>(marker.size()));
      *first = true;
      return false;
    }
  }
  for (const Words& marker : *kLater) {
    if (StartsWith(words, marker)) {
      words.erase(words.begin(), words.begin() + static_cast<long>(marker.size()));
      return true;
    }
  }
  return false;
}

bool IsOrderingModifier(const Words& words) {
  for (const Words& marker : std::vector<Words>{{"starting", "with"}, {"beginning", "with"}, {"start", "with"},
                                                {"begin", "with"}, {"ending", "with"}, {"finishing", "with"},
                                                {"end", "with"}, {"finish", "with"}, {"and", "start", "with"},
                                                {"and", "begin", "with"}, {"and", "end", "with"}}) {
    if (StartsWith(words, marker)) return true;
  }
  return false;
}

}  // namespace

absl::StatusOr<std::vector<ParsedInstruction>> InstructionParser::ParseAll(absl::string_view instruction) const {
  // Words with the clause punctuation kept as "," tokens ('.', ';', '!', '?' end a clause too).
  std::string spaced;
  const std::string lower = absl::AsciiStrToLower(instruction);
  for (size_t i = 0; i < lower.size(); ++i) {
    const char c = lower[i];
    const bool decimal = c == '.' && i > 0 && i + 1 < lower.size() && std::isdigit(static_cast<unsigned char>(lower[i - 1])) &&
                         std::isdigit(static_cast<unsigned char>(lower[i + 1]));
    if ((c == ',' || c == ';' || c == '.' || c == '!' || c == '?' || c == ':') && !decimal) {
      spaced += " , ";
    } else {
      spaced.push_back(c);
    }
  }
  std::vector<Segment> segments(1);
  for (absl::string_view piece : absl::StrSplit(spaced, ' ', absl::SkipEmpty())) {
    const std::string word(piece);
    if (word == "," || word == "and" || word == "then") {
      if (!segments.back().words.empty()) segments.emplace_back();
      // "and" and "then" stay at the start of the segment: StripLeadingMarker reads them.
      if (word != ",") segments.back().words.push_back(word);
      continue;
    }
    segments.back().words.push_back(word);
  }
  if (segments.back().words.empty()) segments.pop_back();

  // Sequence markers, before/after, ordering modifiers.
  std::vector<Segment> ordered;
  bool next_waits = false;  // The previous segment said "first" or "after ...".
  for (size_t i = 0; i < segments.size(); ++i) {
    Segment segment = std::move(segments[i]);
    if (!segment.words.empty() && (segment.words[0] == "and" || segment.words[0] == "then")) {
      segment.joiner = segment.words[0];
    }
    if (StartsWith(segment.words, {"and"}) && !StartsWith(segment.words, {"and", "then"}) &&
        !StartsWith(segment.words, {"and", "finally"}) && !StartsWith(segment.words, {"and", "lastly"}) &&
        !StartsWith(segment.words, {"and", "last"}) && !IsOrderingModifier(segment.words)) {
      segment.words.erase(segment.words.begin());
    }
    if (IsOrderingModifier(segment.words) && !ordered.empty()) {
      ordered.back().words.insert(ordered.back().words.end(), segment.words.begin(), segment.words.end());
      continue;
    }
    bool first = false;
    const bool later = StripLeadingMarker(segment.words, &first);
    if (segment.words.empty()) {
      // "first, put ...", "then, ...": the marker alone; it applies to what follows.
      if (later && i + 1 < segments.size()) segments[i + 1].sequence_before = true;
      next_waits = next_waits || first;
      continue;
    }
    segment.sequence_before = later || next_waits || segment.sequence_before;
    next_waits = first;
    // "..., red first" / "..., the blue one last": an ordering of the clause before.
    if ((EndsWith(segment.words, {"first"}) || EndsWith(segment.words, {"last"})) && segment.words.size() > 1 &&
        !ordered.empty()) {
      const Words noun_phrase(segment.words.begin(), segment.words.end() - 1);
      Words ignored;
      if (!Parse(absl::StrJoin(noun_phrase, " ")).ok() && ParseNounPhrase(noun_phrase, &ignored).HasContent() &&
          ignored.empty()) {
        Words& previous = ordered.back().words;
        previous.push_back(segment.words.back() == "first" ? "starting" : "ending");
        previous.push_back("with");
        previous.insert(previous.end(), noun_phrase.begin(), noun_phrase.end());
        continue;
      }
    }
    if (EndsWith(segment.words, {"first"}) && segment.words.size() > 1) {
      segment.words.pop_back();
      next_waits = true;
    }
    if (i + 1 == segments.size() && EndsWith(segment.words, {"last"}) && segment.words.size() > 1 && !ordered.empty()) {
      segment.words.pop_back();
      segment.sequence_before = true;
    }
    // "after X, Y" / "once X, Y": X first. "before X, Y": Y first.
    if ((StartsWith(segment.words, {"after"}) || StartsWith(segment.words, {"once"})) && segment.words.size() > 1 &&
        i + 1 < segments.size()) {
      segment.words.erase(segment.words.begin());
      next_waits = true;
    } else if (StartsWith(segment.words, {"before"}) && segment.words.size() > 1 && i + 1 < segments.size()) {
      segment.words.erase(segment.words.begin());
      Segment then_segment = std::move(segments[i + 1]);
      bool ignored = false;
      StripLeadingMarker(then_segment.words, &ignored);
      then_segment.sequence_before = segment.sequence_before;
      segment.sequence_before = true;
      ordered.push_back(std::move(then_segment));
      ordered.push_back(std::move(segment));
      ++i;
      next_waits = false;
      continue;
    }
    // "Y after X" / "Y before X" inside one clause.
    bool split = false;
    for (const std::string connective : {"after", "before"}) {
      auto at = std::find(segment.words.begin() + 1, segment.words.end(), connective);
      if (split || at == segment.words.end() || at + 1 == segment.words.end()) continue;
      Segment head{Words(segment.words.begin(), at), false, true, ""};
      Segment tail{Words(at + 1, segment.words.end()), false, true, ""};
      if (!Parse(absl::StrJoin(head.words, " ")).ok()) continue;
      absl::StatusOr<ParsedInstruction> tail_parsed = Parse(absl::StrJoin(tail.words, " "));
      if (!tail_parsed.ok()) tail_parsed = Parse(absl::StrCat("put ", absl::StrJoin(tail.words, " ")));
      // "... after the letter E": a clause naming no place borrows the other one's (items loop below).
      if (!tail_parsed.ok()) {
        tail_parsed = ParseClause(absl::StrCat("put ", absl::StrJoin(tail.words, " ")), /*target_optional=*/true);
      }
      if (!tail_parsed.ok()) continue;
      Segment& earlier = connective == "after" ? tail : head;
      Segment& later_one = connective == "after" ? head : tail;
      earlier.sequence_before = segment.sequence_before;
      later_one.sequence_before = true;
      ordered.push_back(std::move(earlier));
      ordered.push_back(std::move(later_one));
      split = true;
    }
    if (!split) ordered.push_back(std::move(segment));
  }
  bool sequence = false;
  for (const Segment& segment : ordered) sequence |= segment.sequence_before;

  // A leading vocative or filler ("robot, put ...", "into the blue zone, put ...") is no item of its own.
  const auto text_of = [](const Segment& segment) { return absl::StrJoin(segment.words, " "); };
  while (ordered.size() >= 2 && !ordered[0].split_by_connective && !ordered[1].split_by_connective &&
         !Parse(text_of(ordered[0])).ok()) {
    // "put the blocks apart from the red and the blue ones in ...": the "and" goes back where it was.
    if (ordered[1].joiner == "and" && !StartsWith(ordered[1].words, {"and"})) {
      ordered[1].words.insert(ordered[1].words.begin(), "and");
    }
    ordered[1].words.insert(ordered[1].words.begin(), ordered[0].words.begin(), ordered[0].words.end());
    ordered[1].sequence_before = ordered[0].sequence_before;
    ordered.erase(ordered.begin());
  }
  if (ordered.size() < 2) {
    ASSIGN_OR_RETURN(ParsedInstruction whole, Parse(ordered.empty() ? instruction : text_of(ordered.front())));
    return std::vector<ParsedInstruction>{std::move(whole)};
  }

  std::vector<ParsedInstruction> items;
  absl::Status first_error = absl::OkStatus();
  int group = 0;
  for (size_t i = 0; i < ordered.size(); ++i) {
    const std::string text = text_of(ordered[i]);
    absl::StatusOr<ParsedInstruction> item = Parse(text);
    if (!item.ok()) {
      absl::StatusOr<ParsedInstruction> with_verb = Parse(absl::StrCat("put ", text));
      if (with_verb.ok()) item = std::move(with_verb);
    }
    // "pick up the blue block, then put it in the yellow bowl": one clause over two segments.
    if (!item.ok() && i + 1 < ordered.size() && !Parse(text_of(ordered[i + 1])).ok()) {
      absl::StatusOr<ParsedInstruction> joined = Parse(absl::StrCat(text, " ", text_of(ordered[i + 1])));
      if (joined.ok()) {
        item = std::move(joined);
        ++i;
      }
    }
    // "put the red block in the red bowl, then the blue one": the place carries over.
    if (!item.ok() && !items.empty()) {
      absl::StatusOr<ParsedInstruction> no_place = ParseClause(absl::StrCat("put ", text), /*target_optional=*/true);
      if (no_place.ok() && !no_place->target.HasContent() && no_place->intent == Intent::kPlace) {
        const ParsedInstruction& previous = items.back();
        no_place->target = previous.target;
        no_place->color_relation = previous.color_relation;
        // "the red block in the red bowl, then the blue one": the parallel reading is "its own colour's bowl".
        if (!previous.target.color.empty() && previous.target.color == previous.pick.color) {
          no_place->target.color.clear();
          no_place->color_relation = ColorRelation::kSame;
        }
        item = std::move(no_place);
      }
    }
    // "put the letter B in the zone after the letter E": the earlier clause takes the later one's place.
    if (!item.ok() && items.empty() && i + 1 < ordered.size()) {
      absl::StatusOr<ParsedInstruction> no_place = ParseClause(absl::StrCat("put ", text), /*target_optional=*/true);
      absl::StatusOr<ParsedInstruction> next = Parse(text_of(ordered[i + 1]));
      if (no_place.ok() && next.ok() && !no_place->target.HasContent() && no_place->intent == Intent::kPlace) {
        no_place->target = next->target;
        no_place->color_relation = next->color_relation;
        if (!next->target.color.empty() && next->target.color == next->pick.color) {
          no_place->target.color.clear();
          no_place->color_relation = ColorRelation::kSame;
        }
        item = std::move(no_place);
      }
    }
    if (!item.ok()) {
      if (first_error.ok()) first_error = item.status();
      break;
    }
    if (ordered[i].sequence_before && !items.empty()) ++group;
    item->sequence_group = group;
    items.push_back(*std::move(item));
  }
  if (sequence) {
    if (!first_error.ok()) return first_error;
    return items;
  }
  // A plain list is taken only when every item is a simple placement; otherwise it is one instruction.
  bool list = first_error.ok();
  for (const ParsedInstruction& item : items) {
    if (item.intent != Intent::kPlace || item.symmetry != SymmetryAxis::kNone ||
        item.color_relation != ColorRelation::kNone) {
      list = false;
    }
  }
  if (list && items.size() >= 2) return items;
  ASSIGN_OR_RETURN(ParsedInstruction whole, Parse(instruction));
  return std::vector<ParsedInstruction>{std::move(whole)};
}

absl::StatusOr<ParsedInstruction> InstructionParser::Parse(absl::string_view instruction) const {
  return ParseClause(instruction, /*target_optional=*/false);
}

absl::StatusOr<ParsedInstruction> InstructionParser::ParseClause(absl::string_view instruction,
                                                                 bool target_optional) const {
  Words words = Tokenize(instruction);
  if (words.empty()) return absl::InvalidArgumentError("instruction is empty");
  ParsedInstruction parsed;
  Words unknown;

  // "one at a time", "one by one": a chain.
  for (const Words& phrase : {Words{"one", "at", "a", "time"}, Words{"one", "by", "one"},
                              Words{"one", "after", "another"}, Words{"one", "after", "the", "other"},
                              Words{"in", "sequence"}, Words{"sequentially"}, Words{"in", "turn"}}) {
    if (RemoveSequence(words, phrase)) parsed.one_at_a_time = true;
  }
  // "with the red block at the bottom" / "with the blue one on top": tower order.
  for (const auto& [marker, bottom] :
       std::vector<std::pair<Words, bool>>{{{"at", "the", "bottom"}, true}, {{"on", "the", "bottom"}, true},
                                           {{"as", "the", "base"}, true},    {{"at", "the", "base"}, true},
                                           {{"on", "top"}, false},           {{"at", "the", "top"}, false}}) {
    auto at = std::search(words.begin(), words.end(), marker.begin(), marker.end());
    if (at == words.end() || at + static_cast<long>(marker.size()) != words.end()) continue;  // only at the end
    auto with = std::find(words.begin(), at, "with");
    if (with == at || at - with > 7) continue;
    Words phrase(with + 1, at);
    Words phrase_unknown;
    ObjectQuery query = ParseNounPhrase(phrase, &phrase_unknown);
    if (!query.HasContent()) continue;
    unknown.insert(unknown.end(), phrase_unknown.begin(), phrase_unknown.end());
    (bottom ? parsed.starting_with : parsed.ending_with).push_back(std::move(query));
    words.erase(with, words.end());
  }

  // Ordering modifiers: "starting with the red one", "beginning with the blue block", "ending with ...".
  for (const auto& [marker, first] :
       std::vector<std::pair<Words, bool>>{{{"starting", "with"}, true},  {{"beginning", "with"}, true},
                                           {{"start", "with"}, true},     {{"begin", "with"}, true},
                                           {{"starting", "from"}, true},  {{"first", "with"}, true},
                                           {{"ending", "with"}, false},   {{"finishing", "with"}, false},
                                           {{"end", "with"}, false},      {{"finish", "with"}, false}}) {
    auto at = std::search(words.begin(), words.end(), marker.begin(), marker.end());
    if (at == words.end()) continue;
    auto stop = at + static_cast<long>(marker.size());
    while (stop != words.end() && Prepositions().count(*stop) == 0 && Verbs().count(*stop) == 0) ++stop;
    Words phrase(at + static_cast<long>(marker.size()), stop);
    Words phrase_unknown;
    MarkRelations(phrase);
    ObjectQuery query = ParseNounPhrase(phrase, &phrase_unknown);
    unknown.insert(unknown.end(), phrase_unknown.begin(), phrase_unknown.end());
    if (!query.HasContent()) unknown.push_back(absl::StrCat(absl::StrJoin(marker, " "), " what"));
    (first ? parsed.starting_with : parsed.ending_with).push_back(std::move(query));
    words.erase(at, stop);
    // "and start with": the joining "and" goes too.
    if (at != words.begin() && *(at - 1) == "and") words.erase(at - 1);
  }
  if (words.empty()) return absl::InvalidArgumentError(absl::StrCat("instruction \"", instruction, "\" says only how to order, not what to do"));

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
  // "robot, I would like you to ...": the pronoun, not the letter I.
  for (const std::string verb : {"want", "would", "need", "d", "like", "wish", "am", "m"}) {
    ReplaceSequence(words, {"i", verb}, {verb});
  }

  // Symmetry clause.
  for (size_t s = 0; s < words.size(); ++s) {
    const bool upside_down = words[s] == "upside" && s + 1 < words.size() && words[s + 1] == "down";
    if (SymmetryWords().count(words[s]) == 0 && !upside_down && words[s] != "rotational" &&
        words[s] != "rotationally") {
      continue;
    }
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
    // "letters that look the same upside down", "with rotational symmetry": a half turn, unless the clause
    // speaks of a mirror or an axis ("flipped upside down", "mirror symmetric upside down").
    bool mirror_words = false;
    for (const std::string mirror : {"axis", "axes", "line", "lines", "plane", "mirror", "mirrored", "flipped", "flip",
                                     "reflection", "reflective", "horizontal", "horizontally", "vertical",
                                     "vertically", "halves", "half"}) {
      if (Contains(clause, mirror)) mirror_words = true;
    }
    const bool half_turn = (ContainsSequence(clause, {"upside", "down"}) && !mirror_words) ||
                           Contains(clause, "rotational") || Contains(clause, "rotationally") ||
                           ContainsSequence(clause, {"half", "turn"}) || Contains(clause, "180");
    if (half_turn) {
      parsed.symmetry = SymmetryAxis::kHalfTurn;
    } else if (horizontal == vertical) {
      return absl::InvalidArgumentError(absl::StrCat(
          "instruction \"", instruction, "\": understood a symmetry condition \"", absl::StrJoin(clause, " "),
          "\" but not its axis; say \"horizontal axis of symmetry\" (top-bottom mirror) or \"vertical axis of "
          "symmetry\" (left-right mirror)"));
    }
    if (!half_turn) parsed.symmetry = horizontal ? SymmetryAxis::kHorizontal : SymmetryAxis::kVertical;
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
      } else if (ColorClauseWords().count(word) == 0) {
        // Also a noun ends the clause: "match every block to its bowl by colour" keeps "its bowl".
        break;
      }
      --begin;
    }
    // Stop the clause's left end at its first connective, so "the blocks in the bowls with matching colours"
    // keeps "the bowls" (and "its bowl by colour" keeps "its").
    while (begin < c && (Prepositions().count(words[begin]) > 0 || words[begin] == "the" || words[begin] == "a" ||
                         words[begin] == "its" || words[begin] == "their")) {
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

  MarkRelations(words);
  // "match the blocks with the bowls", "pair each block with its bowl": "with" names the place.
  if (Contains(words, "match") || Contains(words, "pair")) ReplaceSequence(words, {"with"}, {"to"});

  // Exceptions: "except (for) the red one", "but not the blue block", "other than", "apart from", "excluding",
  // "all but the red block", "all but one" (a count), "not the green one".
  std::vector<ObjectQuery> exceptions;
  int leave_out = 0;
  for (size_t e = 0; e < words.size(); ++e) {
    size_t marker_size = 0;
    const std::string& w = words[e];
    const std::string next = e + 1 < words.size() ? words[e + 1] : "";
    const std::string previous = e > 0 ? words[e - 1] : "";
    if ((w == "except" || w == "apart" || w == "save") && (next == "for" || next == "from")) {
      marker_size = 2;
    } else if (w == "except" || w == "excepting" || w == "excluding" || w == "besides" || w == "minus" ||
               w == "sparing") {
      marker_size = 1;
    } else if (w == "other" && next == "than") {
      marker_size = 2;
    } else if ((w == "but" || w == "and") && next == "not") {
      marker_size = 2;
    } else if (w == "leaving" && next == "out") {
      marker_size = 2;
    } else if (w == "but" && (previous == "all" || previous == "every" || previous == "each" ||
                              Plurals().count(previous) > 0 || next == "the" || next == "a" || next == "an" ||
                              colors_.count(next) > 0 || NumberWord(next) > 0)) {
      marker_size = 1;
    } else if (w == "not" && (next == "the" || next == "a" || next == "any" || colors_.count(next) > 0)) {
      marker_size = 1;
    } else if (w == "without" && (next == "the" || next == "a" || next == "any")) {
      marker_size = 1;
    }
    if (marker_size == 0) continue;
    size_t stop = e + marker_size;
    while (stop < words.size() && Prepositions().count(words[stop]) == 0 &&
           (Verbs().count(words[stop]) == 0 || words[stop] == "and") && !IsRelationToken(words[stop])) {
      ++stop;
    }
    const Words phrase(words.begin() + static_cast<long>(e + marker_size), words.begin() + static_cast<long>(stop));
    const std::string marker_text = absl::StrJoin(words.begin() + static_cast<long>(e),
                                                  words.begin() + static_cast<long>(e + marker_size), " ");
    if (!phrase.empty() && NumberWord(phrase[0]) > 0 && (phrase.size() == 1 || phrase[1] == "of")) {
      leave_out = NumberWord(phrase[0]);  // "all but one", "all but two of the blocks"
      stop = e + marker_size + 1;
      if (stop < words.size() && words[stop] == "of") ++stop;
    } else {
      // "except the red and the blue ones": one exception per item; the last item's noun is shared.
      std::vector<Words> items(1);
      for (const std::string& word : phrase) {
        if ((word == "and" || word == "or" || word == "nor") && !items.back().empty()) {
          items.emplace_back();
        } else {
          items.back().push_back(word);
        }
      }
      std::vector<ObjectQuery> parsed_items;
      for (const Words& item : items) {
        Words phrase_unknown;
        parsed_items.push_back(ParseNounPhrase(item, &phrase_unknown));
        unknown.insert(unknown.end(), phrase_unknown.begin(), phrase_unknown.end());
      }
      for (ObjectQuery& exception : parsed_items) {
        if (exception.categories.empty() && !parsed_items.back().categories.empty()) {
          exception.categories = parsed_items.back().categories;
          exception.noun = parsed_items.back().noun;
        }
        if (!exception.HasContent()) {
          unknown.push_back(
              absl::StrCat(marker_text, phrase.empty() ? " what" : absl::StrCat(" ", absl::StrJoin(phrase, " "))));
          break;
        }
        exceptions.push_back(std::move(exception));
      }
    }
    // "all but the red one": "all" stays as the quantity.
    words.erase(words.begin() + static_cast<long>(e), words.begin() + static_cast<long>(stop));
    --e;  // Wraps at 0; the loop's ++e brings it back.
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
  // "fill the kit with the pieces": the pieces are what assembling moves anyway.
  if (assemble) {
    for (const Words& phrase : {Words{"with", "all", "the", "pieces"}, Words{"with", "the", "pieces"},
                                Words{"with", "pieces"}, Words{"with", "the", "shapes"}, Words{"with", "its", "pieces"},
                                Words{"with", "the", "parts"}}) {
      RemoveSequence(words, phrase);
    }
  }

  // Mark verbs, drop fillers, pronouns and trailing clauses like "they fit in".
  Words cleaned;
  for (size_t w = 0; w < words.size(); ++w) {
    const std::string& word = words[w];
    // "the red and blue blocks": an "and" that joins no verb joins noun phrases.
    if ((word == "and" || word == "or") && w + 1 < words.size() && Verbs().count(words[w + 1]) == 0 &&
        !cleaned.empty() && cleaned.back() != kVerbMarker) {
      cleaned.push_back(word);
      continue;
    }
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
  parsed.target = ParseNounPhrase(target_words, &unknown, /*allow_and=*/false);

  // Ravens calls kit pieces "blocks": "put all the blocks inside the holes they fit in".
  if (parsed.target.categories.count(ObjectCategory::kKitHole) > 0 &&
      parsed.pick.categories.count(ObjectCategory::kBlock) > 0) {
    parsed.pick.categories.insert(ObjectCategory::kKitPiece);
    parsed.pick.categories.insert(ObjectCategory::kLetter);
  }
  // A pick phrase that names the kit ("assemble the kit") is no pick phrase.
  const bool assemble_kit =
      assemble && (!parsed.pick.HasContent() || parsed.pick.categories == std::set<ObjectCategory>{ObjectCategory::kKit});
  // Every word counts: one that is not understood would change the meaning if dropped.
  if (!unknown.empty()) {
    std::vector<std::string> quoted;
    for (const std::string& word : unknown) quoted.push_back(absl::StrCat("\"", word, "\""));
    return absl::InvalidArgumentError(absl::StrCat(
        "instruction \"", instruction, "\" is not understood: ", unknown.size() == 1 ? "the word " : "the words ",
        absl::StrJoin(quoted, ", "), unknown.size() == 1 ? " is" : " are", " not understood (understood: ",
        parsed.Summary(), ")"));
  }
  if (!assemble_kit && parsed.pick.relation != Relation::kNone && !parsed.target.HasContent()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "instruction \"", instruction, "\" is not understood: putting an object \"",
        RelationName(parsed.pick.relation),
        "\" another is not supported; name where it goes (a zone, a bowl, a kit hole or a block) (understood: ",
        parsed.Summary(), ")"));
  }
  // Exceptions narrow the picks, unless they name only fixed things ("any bowl but the blue one").
  for (ObjectQuery& exception : exceptions) {
    bool fixed_only = !exception.categories.empty();
    for (ObjectCategory category : exception.categories) {
      if (category != ObjectCategory::kBowl && category != ObjectCategory::kZone &&
          category != ObjectCategory::kKitHole && category != ObjectCategory::kKit) {
        fixed_only = false;
      }
    }
    (fixed_only ? parsed.target : parsed.pick).excluded.push_back(std::move(exception));
  }
  if (leave_out > 0) {
    if (parsed.pick.quantity != Quantity::kAll) {
      return absl::InvalidArgumentError(absl::StrCat("instruction \"", instruction, "\" is not understood: \"but ",
                                                     leave_out, "\" needs \"all\" before it (understood: ",
                                                     parsed.Summary(), ")"));
    }
    parsed.pick.leave_out = leave_out;
  }
  if (assemble_kit) {
    std::vector<ObjectQuery> excluded = std::move(parsed.pick.excluded);
    parsed.intent = Intent::kAssembleKit;
    parsed.pick = ObjectQuery{};
    parsed.pick.categories = {ObjectCategory::kKitPiece};
    parsed.pick.noun = "piece";
    parsed.pick.quantity = Quantity::kAll;
    parsed.target = ObjectQuery{};
    parsed.target.categories = {ObjectCategory::kKitHole};
    parsed.target.noun = "hole";
    parsed.target.quantity = Quantity::kAll;
    parsed.pick.excluded = std::move(excluded);
    parsed.pick.leave_out = leave_out;
    return parsed;
  }
  // "put the pieces into the kit": into their holes.
  if (parsed.target.categories == std::set<ObjectCategory>{ObjectCategory::kKit} && parsed.target.color.empty() &&
      parsed.pick.categories.count(ObjectCategory::kKitPiece) > 0 && parsed.pick.label.empty() &&
      parsed.pick.quantity == Quantity::kAll) {
    parsed.target = ObjectQuery{};
    parsed.target.categories = {ObjectCategory::kKitHole};
    parsed.target.noun = "hole";
    parsed.target.quantity = Quantity::kAll;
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

  if (!parsed.pick.HasContent()) {
    return absl::InvalidArgumentError(absl::StrCat("instruction \"", instruction,
                                                   "\" is not understood: no object to pick was found (understood: ",
                                                   parsed.Summary(), ")"));
  }
  if (!parsed.target.HasContent() && parsed.intent != Intent::kStack && !target_optional) {
    return absl::InvalidArgumentError(absl::StrCat("instruction \"", instruction,
                                                   "\" is not understood: no place to put the objects was found "
                                                   "(understood: ", parsed.Summary(), ")"));
  }
  return parsed;
}

}  // namespace exs2d::subtask
