#include "services/subtask_generator/backends/rules/two_arm_phrasing.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "services/subtask_generator/object_refs.h"

namespace exs2d::subtask {
namespace {

using domain::ObjectCategory;
using domain::SceneObject;

// A roll counts as in its bowl within this of the bowl's centre, a lid as on within this (and above the rim).
constexpr double kRollInBowlM = 0.04;
constexpr double kLidOnBowlM = 0.02;

std::vector<std::string> Words(absl::string_view instruction) {
  std::string text = absl::AsciiStrToLower(instruction);
  for (char& c : text) {
    if (!absl::ascii_isalnum(static_cast<unsigned char>(c))) c = ' ';
  }
  return absl::StrSplit(text, ' ', absl::SkipEmpty());
}

bool Has(const std::vector<std::string>& words, std::initializer_list<absl::string_view> any) {
  return std::any_of(words.begin(), words.end(),
                     [&](const std::string& w) { return std::find(any.begin(), any.end(), w) != any.end(); });
}

const std::set<std::string>& CommonWords() {
  static const auto* const kWords = new std::set<std::string>{
      "put",     "place",    "set",   "move",    "the",    "a",    "each",  "every",  "all",
      "its",     "their",    "it",    "them",    "in",     "into", "on",    "onto",   "to",
      "with",    "of",       "and",   "then",    "that",   "same", "color", "colour", "colors",
      "colours", "matching", "match", "matches", "please", "now",  "by",    "own",    "corresponding"};
  return *kWords;
}

const std::set<std::string>& CoverWords() {
  static const auto* const kWords = new std::set<std::string>{
      "roll", "rolls", "bowl", "bowls", "lid", "lids", "cover", "covers", "drop", "close", "top", "inside"};
  return *kWords;
}

const std::set<std::string>& CarryWords() {
  static const auto* const kWords = new std::set<std::string>{
      "tray",    "stand",    "lift",  "carry",   "both",  "arms", "hands",    "handles", "handle",
      "without", "dropping", "block", "holding", "level", "two",  "together", "at",      "once"};
  return *kWords;
}

const std::set<std::string>& FoldWords() {
  static const auto* const kWords = new std::set<std::string>{
      "fold", "cloth", "towel", "half", "near", "far",   "edge", "edges", "corner",   "corners", "two",
      "away", "from",  "you",   "both", "arms", "hands", "at",   "once",  "together", "over",    "up"};
  return *kWords;
}

bool IsCloth(const SceneObject& o) { return o.category == ObjectCategory::kKitPiece && o.label == "cloth"; }

bool IsRoll(const SceneObject& o) { return o.category == ObjectCategory::kBlock && o.label == "roll"; }
bool IsLid(const SceneObject& o) { return o.category == ObjectCategory::kKitPiece && o.label == "lid"; }
bool IsTray(const SceneObject& o) { return o.category == ObjectCategory::kKitPiece && o.label == "tray"; }
bool IsStand(const SceneObject& o) { return o.category == ObjectCategory::kZone && o.label == "stand"; }

const SceneObject* Find(const domain::SceneDescription& scene, ObjectCategory category,
                        const std::string& color, bool (*extra)(const SceneObject&)) {
  for (const SceneObject& o : scene.objects) {
    if (o.category == category && o.color == color && (extra == nullptr || extra(o))) return &o;
  }
  return nullptr;
}

double Distance(const SceneObject& a, const SceneObject& b) {
  return std::hypot(a.pose.x_m - b.pose.x_m, a.pose.y_m - b.pose.y_m);
}

domain::ObjectRef Ref(const SceneObject& object, const std::string& noun) {
  domain::ObjectRef ref = MakeObjectRef(object);
  ref.label = object.label;
  ref.description = object.color.empty() ? noun : absl::StrCat(object.color, " ", noun);
  return ref;
}

}  // namespace

bool TwoArmPhrasing::Matches(absl::string_view instruction) const {
  const std::vector<std::string> words = Words(instruction);
  return (Has(words, {"roll", "rolls"}) && Has(words, {"lid", "lids"})) ||
         (Has(words, {"tray"}) && Has(words, {"stand"})) || Has(words, {"cloth", "towel"});
}

absl::StatusOr<std::vector<domain::Subtask>> TwoArmPhrasing::Build(
    absl::string_view instruction, const domain::SceneDescription& scene) const {
  const std::vector<std::string> words = Words(instruction);
  const bool cover = Has(words, {"roll", "rolls"}) && Has(words, {"lid", "lids"});
  const bool fold = !cover && Has(words, {"cloth", "towel"});
  const std::set<std::string>& own = cover ? CoverWords() : fold ? FoldWords() : CarryWords();
  std::vector<std::string> unknown;
  for (const std::string& word : words) {
    if (CommonWords().count(word) || own.count(word)) continue;
    if (std::find(colors_.begin(), colors_.end(), word) != colors_.end()) continue;
    unknown.push_back(word);
  }
  if (!unknown.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("instruction \"", instruction,
                     "\": words not understood: ", absl::StrJoin(unknown, ", "), " (understood: ",
                     cover  ? "rolls into bowls, then lids"
                     : fold ? "a cloth folded in half, near corners onto far corners"
                            : "a tray onto a stand",
                     ")"));
  }
  std::vector<domain::Subtask> subtasks;
  auto next_id = [&]() { return absl::StrCat("s", subtasks.size() + 1); };
  if (cover) {
    std::vector<const SceneObject*> rolls;
    for (const SceneObject& o : scene.objects) {
      if (IsRoll(o)) rolls.push_back(&o);
    }
    if (rolls.empty()) return absl::InvalidArgumentError("the scene has no roll");
    std::vector<std::pair<const SceneObject*, std::string>> lids;  // lid -> the roll subtask it waits for
    for (const SceneObject* roll : rolls) {
      const SceneObject* bowl = Find(scene, ObjectCategory::kBowl, roll->color, nullptr);
      if (bowl == nullptr) {
        return absl::InvalidArgumentError(
            absl::StrCat("the scene has no ", roll->color, " bowl for the ", roll->color, " roll"));
      }
      const SceneObject* lid = Find(scene, ObjectCategory::kKitPiece, roll->color, IsLid);
      if (lid == nullptr) {
        return absl::InvalidArgumentError(
            absl::StrCat("the scene has no ", roll->color, " lid for the ", roll->color, " bowl"));
      }
      std::string roll_subtask;
      if (Distance(*roll, *bowl) > kRollInBowlM || roll->top_height_m > bowl->top_height_m) {
        domain::Subtask subtask;
        subtask.id = next_id();
        subtask.pick = Ref(*roll, "roll");
        subtask.target = Ref(*bowl, "bowl");
        subtask.text =
            absl::StrCat("put the ", subtask.pick.description, " in the ", subtask.target.description);
        roll_subtask = subtask.id;
        subtasks.push_back(std::move(subtask));
      }
      if (Distance(*lid, *bowl) > kLidOnBowlM || lid->top_height_m < bowl->top_height_m) {
        lids.push_back({lid, roll_subtask});
      }
    }
    for (const auto& [lid, roll_subtask] : lids) {
      const SceneObject* bowl = Find(scene, ObjectCategory::kBowl, lid->color, nullptr);
      domain::Subtask subtask;
      subtask.id = next_id();
      subtask.pick = Ref(*lid, "lid");
      subtask.target = Ref(*bowl, "bowl");
      subtask.text =
          absl::StrCat("cover the ", subtask.target.description, " with the ", subtask.pick.description);
      if (!roll_subtask.empty()) subtask.predecessors.push_back(roll_subtask);
      subtasks.push_back(std::move(subtask));
    }
    if (subtasks.empty())
      return absl::InvalidArgumentError("every roll is in its bowl and every lid on already");
    return subtasks;
  }
  if (fold) {
    const SceneObject* cloth = nullptr;
    for (const SceneObject& o : scene.objects) {
      if (IsCloth(o) && cloth == nullptr) cloth = &o;
    }
    if (cloth == nullptr) return absl::InvalidArgumentError("the scene has no cloth");
    for (const char* side : {"left", "right"}) {
      domain::Subtask subtask;
      subtask.id = next_id();
      subtask.pick = Ref(*cloth, "cloth");
      subtask.target = subtask.pick;
      subtask.text = absl::StrCat("fold the near ", side, " corner of the ", subtask.pick.description,
                                  " onto its far ", side, " corner");
      subtask.simultaneity_group = "fold_cloth";
      subtasks.push_back(std::move(subtask));
    }
    return subtasks;
  }
  const SceneObject* tray = nullptr;
  const SceneObject* stand = nullptr;
  for (const SceneObject& o : scene.objects) {
    if (IsTray(o) && tray == nullptr) tray = &o;
    if (IsStand(o) && stand == nullptr) stand = &o;
  }
  if (tray == nullptr) return absl::InvalidArgumentError("the scene has no tray");
  if (stand == nullptr) return absl::InvalidArgumentError("the scene has no stand");
  for (const char* side : {"left", "right"}) {
    domain::Subtask subtask;
    subtask.id = next_id();
    subtask.pick = Ref(*tray, "tray");
    subtask.target = Ref(*stand, "stand");
    subtask.text = absl::StrCat("put the ", side, " handle of the ", subtask.pick.description, " on the ",
                                subtask.target.description);
    subtask.simultaneity_group = "carry_tray";
    subtasks.push_back(std::move(subtask));
  }
  return subtasks;
}

}  // namespace exs2d::subtask
