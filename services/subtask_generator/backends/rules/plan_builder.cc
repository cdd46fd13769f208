#include "services/subtask_generator/backends/rules/plan_builder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/status/status_macros.h"
#include "services/subtask_generator/object_refs.h"

namespace exs2d::subtask {
namespace {

using domain::ObjectCategory;
using domain::SceneObject;

double Distance(const SceneObject& a, const SceneObject& b) {
  return std::hypot(a.pose.x_m - b.pose.x_m, a.pose.y_m - b.pose.y_m);
}

bool IsMovable(const SceneObject& object) {
  return object.category != ObjectCategory::kZone && object.category != ObjectCategory::kKit &&
         object.category != ObjectCategory::kKitHole;
}

// A target that holds at most one object.
bool HoldsOne(const SceneObject& object) {
  return object.category == ObjectCategory::kBowl || object.category == ObjectCategory::kKitHole ||
         object.category == ObjectCategory::kBlock || object.category == ObjectCategory::kKitPiece ||
         object.category == ObjectCategory::kLetter;
}

std::string Preposition(const SceneObject& target, bool stacking) {
  if (stacking) return "on";
  switch (target.category) {
    case ObjectCategory::kBowl:
    case ObjectCategory::kZone:
    case ObjectCategory::kKitHole:
    case ObjectCategory::kKit:
      return "in";
    default:
      return "on";
  }
}

std::string SceneInventory(const domain::SceneDescription& scene) {
  std::vector<std::string> names;
  for (const SceneObject& object : scene.objects) names.push_back(DescribeObject(object));
  return absl::StrJoin(names, ", ");
}

}  // namespace

PlanBuilder::PlanBuilder(const RulesBackendConfig& config) : config_(config) {}

bool PlanBuilder::Matches(const SceneObject& object, const ObjectQuery& query) const {
  for (const ObjectQuery& exception : query.excluded) {
    if (Matches(object, exception)) return false;
  }
  if (MatchesOne(object, query)) return true;
  for (const ObjectQuery& alternative : query.alternatives) {
    if (MatchesOne(object, alternative)) return true;
  }
  return false;
}

bool PlanBuilder::MatchesOne(const SceneObject& object, const ObjectQuery& query) const {
  if (!query.categories.empty() && query.categories.count(object.category) == 0) return false;
  if (!query.color.empty() && absl::AsciiStrToLower(object.color) != query.color) return false;
  // Zones are squares: "the green square" and "the green square zone" name one.
  const bool square_zone = object.category == ObjectCategory::kZone && query.label == "square";
  if (!query.label.empty() && !square_zone && NormalizeLabel(object.label) != NormalizeLabel(query.label)) {
    return false;
  }
  for (const ObjectQuery& exception : query.excluded) {
    if (Matches(object, exception)) return false;
  }
  return true;
}

absl::StatusOr<PlanBuilder::Objects> PlanBuilder::Narrow(const ObjectQuery& query, Objects candidates,
                                                         const domain::SceneDescription& scene,
                                                         const SceneObject* implicit_reference) const {
  if (query.relation == Relation::kNone || candidates.empty()) return candidates;
  const SceneObject* reference = implicit_reference;
  if (!query.reference.empty()) {
    const ObjectQuery& ref_query = query.reference.front();
    Objects references;
    for (const SceneObject& object : scene.objects) {
      if (Matches(object, ref_query)) references.push_back(&object);
    }
    if (references.empty()) {
      return absl::FailedPreconditionError(
          absl::StrCat("the scene has no ", ref_query.Description(), " (scene: ", SceneInventory(scene), ")"));
    }
    if (!ref_query.locations.empty()) {
      references = {ByLocationWord(references, ref_query.locations)};
    } else if (references.size() > 1 && ref_query.quantity != Quantity::kAny) {
      std::vector<std::string> ids;
      for (const SceneObject* object : references) ids.push_back(object->id);
      return absl::FailedPreconditionError(absl::StrCat("\"the ", ref_query.Description(), "\" is ambiguous: ",
                                                        absl::StrJoin(ids, ", ")));
    }
    reference = references.front();
  }
  if (reference == nullptr) return candidates;
  Objects kept;
  for (const SceneObject* candidate : candidates) {
    if (candidate != reference) kept.push_back(candidate);
  }
  const bool plural = query.quantity == Quantity::kAll && query.count == 0;
  auto by_distance = [&](Objects objects, bool nearest_first) {
    std::stable_sort(objects.begin(), objects.end(), [&](const SceneObject* a, const SceneObject* b) {
      return nearest_first ? Distance(*a, *reference) < Distance(*b, *reference) - 1e-9
                           : Distance(*a, *reference) > Distance(*b, *reference) + 1e-9;
    });
    return objects;
  };
  Objects narrowed;
  switch (query.relation) {
    case Relation::kNextTo:
      if (plural) {
        for (const SceneObject* object : kept) {
          if (Distance(*object, *reference) <= config_.next_to_max_distance_m) narrowed.push_back(object);
        }
      } else {
        narrowed = by_distance(kept, /*nearest_first=*/true);
      }
      break;
    case Relation::kFarthest:
      narrowed = by_distance(kept, /*nearest_first=*/false);
      break;
    case Relation::kLeftOf:
    case Relation::kRightOf: {
      const double sign = query.relation == Relation::kLeftOf ? 1.0 : -1.0;
      Objects side;
      for (const SceneObject* object : kept) {
        const double dx = object->pose.x_m - reference->pose.x_m;
        const double dy = object->pose.y_m - reference->pose.y_m;
        const double left = dx * config_.left_direction_x + dy * config_.left_direction_y;
        if (sign * left > 1e-6) side.push_back(object);
      }
      narrowed = plural ? side : by_distance(side, /*nearest_first=*/true);
      break;
    }
    case Relation::kInside:
      for (const SceneObject* object : kept) {
        const double dx = object->pose.x_m - reference->pose.x_m;
        const double dy = object->pose.y_m - reference->pose.y_m;
        const double c = std::cos(reference->pose.yaw_rad), s = std::sin(reference->pose.yaw_rad);
        if (std::abs(c * dx + s * dy) <= 0.5 * reference->size_x_m &&
            std::abs(-s * dx + c * dy) <= 0.5 * reference->size_y_m) {
          narrowed.push_back(object);
        }
      }
      break;
    case Relation::kNone:
      break;
  }
  if (narrowed.empty()) {
    return absl::FailedPreconditionError(absl::StrCat("the scene has no ", query.Description(), " (scene: ",
                                                      SceneInventory(scene), ")"));
  }
  // Singular: the best one only (the sort put it first).
  if (!plural && query.relation != Relation::kInside) narrowed.resize(1);
  return narrowed;
}

bool PlanBuilder::PassesSymmetry(const SceneObject& object, const ParsedInstruction& parsed) const {
  if (parsed.symmetry == SymmetryAxis::kNone) return true;
  const std::string label = NormalizeLabel(object.label);
  if (label.size() != 1) return false;  // Only letters have a mirror-axis property here.
  const std::string& letters = parsed.symmetry == SymmetryAxis::kHorizontal ? config_.horizontal_symmetry_letters
                               : parsed.symmetry == SymmetryAxis::kVertical ? config_.vertical_symmetry_letters
                                                                            : config_.half_turn_symmetry_letters;
  const bool symmetric = absl::AsciiStrToUpper(letters).find(label[0]) != std::string::npos;
  return symmetric != parsed.symmetry_negated;
}

double PlanBuilder::LocationScore(const SceneObject& object, const Objects& group, const std::string& word) const {
  double cx = 0.0;
  double cy = 0.0;
  for (const SceneObject* member : group) {
    cx += member->pose.x_m;
    cy += member->pose.y_m;
  }
  cx /= static_cast<double>(group.size());
  cy /= static_cast<double>(group.size());
  const double dx = object.pose.x_m - cx;
  const double dy = object.pose.y_m - cy;
  const double left = dx * config_.left_direction_x + dy * config_.left_direction_y;
  const double top = dx * config_.top_direction_x + dy * config_.top_direction_y;
  if (word == "left") return left;
  if (word == "right") return -left;
  if (word == "top") return top;
  if (word == "bottom") return -top;
  return -std::hypot(dx, dy);  // "middle"
}

const SceneObject* PlanBuilder::ByLocation(const Objects& group, const std::vector<std::string>& locations) const {
  const SceneObject* best = nullptr;
  double best_score = -std::numeric_limits<double>::infinity();
  for (const SceneObject* object : group) {
    double score = 0.0;
    for (const std::string& word : locations) score += LocationScore(*object, group, word);
    if (score > best_score + 1e-9) {
      best_score = score;
      best = object;
    }
  }
  return best;
}

std::string PlanBuilder::LocationWord(const SceneObject& object, const Objects& group) const {
  if (group.size() < 2) return "";
  // Sort along the axis on which the group spreads most; the two ends and (for three) the middle get words.
  double left_min = std::numeric_limits<double>::infinity(), left_max = -left_min;
  double top_min = left_min, top_max = -left_min;
  for (const SceneObject* member : group) {
    const double left = LocationScore(*member, group, "left");
    const double top = LocationScore(*member, group, "top");
    left_min = std::min(left_min, left);
    left_max = std::max(left_max, left);
    top_min = std::min(top_min, top);
    top_max = std::max(top_max, top);
  }
  const bool across = (left_max - left_min) >= (top_max - top_min);
  const std::string axis_word = across ? "left" : "top";
  Objects sorted = group;
  std::stable_sort(sorted.begin(), sorted.end(), [&](const SceneObject* a, const SceneObject* b) {
    return LocationScore(*a, group, axis_word) < LocationScore(*b, group, axis_word);
  });
  const std::vector<std::string> words = across ? std::vector<std::string>{"right", "middle", "left"}
                                                : std::vector<std::string>{"bottom", "middle", "top"};
  const size_t index = static_cast<size_t>(std::find(sorted.begin(), sorted.end(), &object) - sorted.begin());
  if (index >= sorted.size()) return "";
  if (index == 0) return words[0];
  if (index + 1 == sorted.size()) return words[2];
  return words[1];
}

const SceneObject* PlanBuilder::ByLocationWord(const Objects& group, const std::vector<std::string>& locations) const {
  // One word names the member that LocationWord would call so; the same rule writes and reads hole names.
  if (locations.size() == 1) {
    for (const SceneObject* object : group) {
      if (LocationWord(*object, group) == locations[0]) return object;
    }
  }
  return ByLocation(group, locations);
}

std::string PlanBuilder::SubtaskText(const SceneObject& pick, const SceneObject& target,
                                     const domain::SceneDescription& scene, bool stacking) const {
  std::string target_words = DescribeObject(target);
  if (target.category == ObjectCategory::kKitHole) {
    Objects same_shape;
    for (const SceneObject& object : scene.objects) {
      if (object.category == ObjectCategory::kKitHole && NormalizeLabel(object.label) == NormalizeLabel(target.label)) {
        same_shape.push_back(&object);
      }
    }
    const std::string location = LocationWord(target, same_shape);
    if (!location.empty()) target_words = absl::StrCat(location, " ", target_words);
  }
  return absl::StrCat("put the ", DescribeObject(pick), " ", Preposition(target, stacking), " the ", target_words);
}

absl::StatusOr<PlanBuilder::Objects> PlanBuilder::SelectPicks(const ParsedInstruction& parsed,
                                                              const domain::SceneDescription& scene,
                                                              const std::set<std::string>& already_moved) const {
  const bool plural = parsed.pick.quantity == Quantity::kAll || parsed.intent == Intent::kAssembleKit;
  Objects candidates;
  for (const SceneObject& object : scene.objects) {
    if (!Matches(object, parsed.pick) || !PassesSymmetry(object, parsed)) continue;
    if (!IsMovable(object)) continue;
    // The target of a tower or placement is not also a pick ("stack the blocks on the red block").
    if (parsed.target.quantity == Quantity::kOne && Matches(object, parsed.target) &&
        parsed.target.categories.count(object.category) > 0 && parsed.color_relation == ColorRelation::kNone) {
      continue;
    }
    // "then the rest": what an earlier clause moves is not moved again.
    if ((plural || parsed.pick.rest) && already_moved.count(object.id) > 0) continue;
    candidates.push_back(&object);
  }
  if (candidates.empty()) {
    return absl::FailedPreconditionError(absl::StrCat(
        "understood \"", parsed.Summary(), "\", but the scene has no ",
        parsed.pick.rest ? "object left for \"the rest\": " : "", parsed.pick.Description(),
        parsed.symmetry != SymmetryAxis::kNone ? " of that symmetry" : "", " (scene: ", SceneInventory(scene), ")"));
  }
  // A bare "the nearest block" is relative to where it goes.
  const SceneObject* implicit_reference = nullptr;
  for (const SceneObject& object : scene.objects) {
    if (parsed.target.HasContent() && Matches(object, parsed.target)) {
      implicit_reference = &object;
      break;
    }
  }
  absl::StatusOr<Objects> narrowed = Narrow(parsed.pick, candidates, scene, implicit_reference);
  if (!narrowed.ok()) {
    return absl::FailedPreconditionError(
        absl::StrCat("understood \"", parsed.Summary(), "\", but ", narrowed.status().message()));
  }
  candidates = *std::move(narrowed);
  if (!parsed.pick.locations.empty() && !plural) {
    return Objects{ByLocationWord(candidates, parsed.pick.locations)};
  }
  // With a colour relation or a kit, counts apply to what can be placed (BuildPlacements).
  const bool count_after_placing =
      parsed.color_relation != ColorRelation::kNone || parsed.intent == Intent::kAssembleKit;
  if (plural) {
    if (parsed.pick.leave_out > 0 && !count_after_placing) {
      if (static_cast<int>(candidates.size()) <= parsed.pick.leave_out) {
        return absl::FailedPreconditionError(absl::StrCat("understood \"", parsed.Summary(), "\", but the scene has only ",
                                                          candidates.size(), " ", parsed.pick.Description()));
      }
      candidates.resize(candidates.size() - static_cast<size_t>(parsed.pick.leave_out));
    }
    if (parsed.pick.count > 0 && !count_after_placing) {
      if (static_cast<int>(candidates.size()) < parsed.pick.count) {
        return absl::FailedPreconditionError(absl::StrCat(
            "understood \"", parsed.Summary(), "\", but the scene has only ", candidates.size(), " ",
            parsed.pick.Description(), parsed.symmetry != SymmetryAxis::kNone ? " of that symmetry" : "",
            " for the ", parsed.pick.count, " asked for"));
      }
      candidates.resize(static_cast<size_t>(parsed.pick.count));
    }
    return candidates;
  }
  if (parsed.pick.quantity == Quantity::kOne && candidates.size() > 1 &&
      parsed.color_relation == ColorRelation::kNone) {
    std::vector<std::string> ids;
    for (const SceneObject* object : candidates) ids.push_back(object->id);
    return absl::FailedPreconditionError(absl::StrCat("understood \"", parsed.Summary(), "\", but \"the ",
                                                      parsed.pick.Description(), "\" is ambiguous: ",
                                                      absl::StrJoin(ids, ", ")));
  }
  // Several picks for "the block of the same colour" would be a guess; the first is the documented choice.
  return Objects{candidates.front()};
}

absl::StatusOr<std::vector<domain::Subtask>> PlanBuilder::Build(const ParsedInstruction& parsed,
                                                               const domain::SceneDescription& scene,
                                                               const std::set<std::string>& already_moved) const {
  auto picks = SelectPicks(parsed, scene, already_moved);
  if (!picks.ok()) return picks.status();
  if (parsed.intent == Intent::kStack) return BuildStack(parsed, *std::move(picks), scene);
  return BuildPlacements(parsed, *picks, scene);
}

absl::StatusOr<std::vector<domain::Subtask>> PlanBuilder::BuildStack(const ParsedInstruction& parsed, Objects picks,
                                                                     const domain::SceneDescription& scene) const {
  const SceneObject* base = nullptr;
  if (parsed.target.HasContent()) {
    Objects bases;
    for (const SceneObject& object : scene.objects) {
      if (Matches(object, parsed.target) &&
          std::find(picks.begin(), picks.end(), &object) == picks.end()) {
        bases.push_back(&object);
      }
    }
    if (bases.empty()) {
      return absl::FailedPreconditionError(absl::StrCat("understood \"", parsed.Summary(), "\", but the scene has no ",
                                                        parsed.target.Description(), " (scene: ", SceneInventory(scene),
                                                        ")"));
    }
    absl::StatusOr<Objects> narrowed = Narrow(parsed.target, bases, scene, picks.empty() ? nullptr : picks.front());
    if (!narrowed.ok()) {
      return absl::FailedPreconditionError(
          absl::StrCat("understood \"", parsed.Summary(), "\", but ", narrowed.status().message()));
    }
    bases = *std::move(narrowed);
    base = parsed.target.locations.empty() ? bases.front() : ByLocationWord(bases, parsed.target.locations);
  }

  // Order: the policy's key, then scene order (stable sort keeps it).
  const SceneObject* reference = base;
  auto distance_to_base = [&](const SceneObject* object) {
    return reference == nullptr ? 0.0 : Distance(*object, *reference);
  };
  switch (config_.stack_order) {
    case StackOrder::kLargestFirst:
      std::stable_sort(picks.begin(), picks.end(), [&](const SceneObject* a, const SceneObject* b) {
        const double area_a = a->size_x_m * a->size_y_m;
        const double area_b = b->size_x_m * b->size_y_m;
        return area_a > area_b + 1e-6;
      });
      break;
    case StackOrder::kNearestFirst:
      std::stable_sort(picks.begin(), picks.end(), [&](const SceneObject* a, const SceneObject* b) {
        return distance_to_base(a) < distance_to_base(b) - 1e-9;
      });
      break;
    case StackOrder::kFarthestFirst:
      std::stable_sort(picks.begin(), picks.end(), [&](const SceneObject* a, const SceneObject* b) {
        return distance_to_base(a) > distance_to_base(b) + 1e-9;
      });
      break;
    case StackOrder::kSceneOrder:
      break;
  }
  // "starting with the red block": it goes at the bottom; "ending with": on top.
  for (const auto& [queries, to_front] : {std::pair{&parsed.starting_with, true}, std::pair{&parsed.ending_with, false}}) {
    if (queries->empty()) continue;
    Objects named, others;
    for (const SceneObject* pick : picks) (Matches(*pick, queries->front()) ? named : others).push_back(pick);
    if (named.empty()) {
      return absl::FailedPreconditionError(absl::StrCat("understood \"", parsed.Summary(), "\", but the tower has no ",
                                                        queries->front().Description(), " to ",
                                                        to_front ? "start" : "end", " with"));
    }
    picks = to_front ? named : others;
    picks.insert(picks.end(), (to_front ? others : named).begin(), (to_front ? others : named).end());
  }
  if (base == nullptr) {
    // No place named: the first block stays where it is and the tower grows on it.
    base = picks.front();
    picks.erase(picks.begin());
    if (picks.empty()) {
      return absl::FailedPreconditionError(
          absl::StrCat("understood \"", parsed.Summary(), "\", but a tower needs at least two blocks"));
    }
  }
  std::vector<domain::Subtask> subtasks;
  const SceneObject* below = base;
  for (const SceneObject* pick : picks) {
    domain::Subtask subtask;
    subtask.id = absl::StrCat("s", subtasks.size() + 1);
    subtask.text = SubtaskText(*pick, *below, scene, /*stacking=*/true);
    subtask.pick = MakeObjectRef(*pick);
    subtask.target = MakeObjectRef(*below);
    if (!subtasks.empty()) subtask.predecessors = {subtasks.back().id};
    subtasks.push_back(std::move(subtask));
    below = pick;
  }
  return subtasks;
}

absl::StatusOr<std::vector<domain::Subtask>> PlanBuilder::BuildPlacements(const ParsedInstruction& parsed,
                                                                          const Objects& picks,
                                                                          const domain::SceneDescription& scene) const {
  // "put all the blocks in the blue bowl": one definite target takes every pick.
  const bool one_definite_target = parsed.target.quantity == Quantity::kOne &&
                                   parsed.color_relation == ColorRelation::kNone &&
                                   parsed.target.categories.count(ObjectCategory::kKitHole) == 0;
  std::set<const SceneObject*> used;
  std::vector<domain::Subtask> subtasks;
  std::vector<std::string> unplaced;
  // Targets in the spatial relation the target phrase names ("the bowl next to the red block"); a bare
  // "the nearest bowl" is narrowed per pick below.
  const bool per_pick_relation = parsed.target.relation != Relation::kNone && parsed.target.reference.empty();
  std::set<const SceneObject*> related;
  if (parsed.target.relation != Relation::kNone && !per_pick_relation) {
    Objects all_targets;
    for (const SceneObject& object : scene.objects) {
      if (Matches(object, parsed.target)) all_targets.push_back(&object);
    }
    absl::StatusOr<Objects> narrowed = Narrow(parsed.target, all_targets, scene, nullptr);
    if (!narrowed.ok()) {
      return absl::FailedPreconditionError(
          absl::StrCat("understood \"", parsed.Summary(), "\", but ", narrowed.status().message()));
    }
    related.insert(narrowed->begin(), narrowed->end());
  }
  for (const SceneObject* pick : picks) {
    Objects candidates;
    for (const SceneObject& object : scene.objects) {
      if (&object == pick || !Matches(object, parsed.target)) continue;
      if (!related.empty() && related.count(&object) == 0) continue;
      if (std::find(picks.begin(), picks.end(), &object) != picks.end()) continue;
      if (object.category == ObjectCategory::kKitHole && parsed.target.label.empty() &&
          NormalizeLabel(object.label) != NormalizeLabel(pick->label)) {
        continue;  // A piece fits only a hole of its shape.
      }
      const bool same_color = absl::AsciiStrToLower(object.color) == absl::AsciiStrToLower(pick->color);
      if (parsed.color_relation == ColorRelation::kSame && !same_color) continue;
      if (parsed.color_relation == ColorRelation::kDifferent && same_color) continue;
      if (HoldsOne(object) && used.count(&object) > 0 && !one_definite_target) continue;
      candidates.push_back(&object);
    }
    if (per_pick_relation && !candidates.empty()) {
      absl::StatusOr<Objects> narrowed = Narrow(parsed.target, candidates, scene, pick);
      if (!narrowed.ok()) return narrowed.status();
      candidates = *std::move(narrowed);
    }
    if (candidates.empty()) {
      unplaced.push_back(pick->id);
      continue;
    }
    const SceneObject* target = candidates.front();
    if (!parsed.target.locations.empty()) {
      // Location words are relative to every qualifying target, taken or not ("the left E hole").
      Objects group;
      for (const SceneObject& object : scene.objects) {
        if (Matches(object, parsed.target) &&
            (object.category != ObjectCategory::kKitHole || !parsed.target.label.empty() ||
             NormalizeLabel(object.label) == NormalizeLabel(pick->label))) {
          group.push_back(&object);
        }
      }
      target = ByLocationWord(group, parsed.target.locations);
    } else if (config_.target_choice == TargetChoice::kNearest) {
      for (const SceneObject* candidate : candidates) {
        if (Distance(*candidate, *pick) < Distance(*target, *pick) - 1e-9) target = candidate;
      }
    }
    used.insert(target);
    domain::Subtask subtask;
    subtask.id = absl::StrCat("s", subtasks.size() + 1);
    subtask.text = SubtaskText(*pick, *target, scene, /*stacking=*/false);
    subtask.pick = MakeObjectRef(*pick);
    subtask.target = MakeObjectRef(*target);
    subtasks.push_back(std::move(subtask));
  }
  const bool skipping_allowed = parsed.color_relation != ColorRelation::kNone || parsed.intent == Intent::kAssembleKit;
  if (subtasks.empty() || (!unplaced.empty() && !skipping_allowed)) {
    return absl::FailedPreconditionError(absl::StrCat("understood \"", parsed.Summary(), "\", but the scene has no ",
                                                      subtasks.empty() ? "" : "free ", parsed.target.Description(),
                                                      " for ", absl::StrJoin(unplaced, ", "),
                                                      " (scene: ", SceneInventory(scene), ")"));
  }
  if (parsed.pick.count > 0 && (parsed.color_relation != ColorRelation::kNone || parsed.intent == Intent::kAssembleKit)) {
    if (static_cast<int>(subtasks.size()) < parsed.pick.count) {
      return absl::FailedPreconditionError(absl::StrCat("understood \"", parsed.Summary(), "\", but only ",
                                                        subtasks.size(), " ", parsed.pick.Description(),
                                                        subtasks.size() == 1 ? " has" : " have", " a ",
                                                        parsed.target.Description(), " for the ",
                                                        parsed.pick.count, " asked for"));
    }
    subtasks.resize(static_cast<size_t>(parsed.pick.count));
  }
  if (parsed.pick.leave_out > 0 && (parsed.color_relation != ColorRelation::kNone || parsed.intent == Intent::kAssembleKit)) {
    if (static_cast<int>(subtasks.size()) <= parsed.pick.leave_out) {
      return absl::FailedPreconditionError(absl::StrCat("understood \"", parsed.Summary(), "\", but only ",
                                                        subtasks.size(), " ", parsed.pick.Description(),
                                                        " can be placed, none is left after leaving out ",
                                                        parsed.pick.leave_out));
    }
    subtasks.resize(subtasks.size() - static_cast<size_t>(parsed.pick.leave_out));
  }
  subtasks = InferPlacementPrecedence(std::move(subtasks));
  RETURN_IF_ERROR(ApplyOrdering(parsed, scene, subtasks));
  if (parsed.one_at_a_time) {
    for (size_t i = 1; i < subtasks.size(); ++i) {
      auto& list = subtasks[i].predecessors;
      if (std::find(list.begin(), list.end(), subtasks[i - 1].id) == list.end()) list.push_back(subtasks[i - 1].id);
    }
  }
  return subtasks;
}

absl::Status PlanBuilder::ApplyOrdering(const ParsedInstruction& parsed, const domain::SceneDescription& scene,
                                        std::vector<domain::Subtask>& subtasks) const {
  for (const auto& [queries, first] : {std::pair{&parsed.starting_with, true}, std::pair{&parsed.ending_with, false}}) {
    if (queries->empty()) continue;
    std::set<std::string> named;
    for (const domain::Subtask& subtask : subtasks) {
      for (const SceneObject& object : scene.objects) {
        if (object.id == subtask.pick.object_id && Matches(object, queries->front())) named.insert(subtask.id);
      }
    }
    if (named.empty()) {
      return absl::FailedPreconditionError(absl::StrCat("understood \"", parsed.Summary(), "\", but no subtask moves a ",
                                                        queries->front().Description(), " to ",
                                                        first ? "start" : "end", " with"));
    }
    // Earlier = the named ones (first) or the others (last); each later subtask without a predecessor among
    // the later ones waits for every sink of the earlier ones.
    const bool named_first = first;  // A structured binding cannot be captured in C++17 (clang refuses it).
    auto earlier = [&](const domain::Subtask& subtask) { return (named.count(subtask.id) > 0) == named_first; };
    std::set<std::string> has_successor;
    for (const domain::Subtask& subtask : subtasks) {
      for (const std::string& predecessor : subtask.predecessors) has_successor.insert(predecessor);
    }
    std::vector<std::string> sinks;
    std::set<std::string> later_ids;
    for (const domain::Subtask& subtask : subtasks) {
      if (earlier(subtask) && has_successor.count(subtask.id) == 0) sinks.push_back(subtask.id);
      if (!earlier(subtask)) later_ids.insert(subtask.id);
    }
    for (domain::Subtask& subtask : subtasks) {
      if (earlier(subtask)) continue;
      const bool root = std::none_of(subtask.predecessors.begin(), subtask.predecessors.end(),
                                     [&](const std::string& id) { return later_ids.count(id) > 0; });
      if (!root) continue;
      for (const std::string& sink : sinks) {
        if (std::find(subtask.predecessors.begin(), subtask.predecessors.end(), sink) == subtask.predecessors.end()) {
          subtask.predecessors.push_back(sink);
        }
      }
    }
  }
  return absl::OkStatus();
}

std::vector<domain::Subtask> InferPlacementPrecedence(std::vector<domain::Subtask> subtasks) {
  std::map<std::string, std::string> mover_of;  // object id -> subtask that moves it
  for (const domain::Subtask& subtask : subtasks) {
    if (!subtask.pick.object_id.empty()) mover_of.emplace(subtask.pick.object_id, subtask.id);
  }
  for (domain::Subtask& subtask : subtasks) {
    subtask.predecessors.clear();
    const auto mover = mover_of.find(subtask.target.object_id);
    if (mover != mover_of.end() && mover->second != subtask.id) subtask.predecessors.push_back(mover->second);
  }
  return subtasks;
}

}  // namespace exs2d::subtask
