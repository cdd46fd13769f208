#include "services/subtask_generator/backends/rules/rules_backend.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/status/status_macros.h"
#include "services/subtask_generator/object_refs.h"
#include "services/subtask_generator/plan_validator.h"

namespace exs2d::subtask {
namespace {

bool IsUnit(double x, double y) { return std::abs(std::hypot(x, y) - 1.0) < 1e-3; }

}  // namespace

absl::StatusOr<std::unique_ptr<RulesBackend>> RulesBackend::Create(const RulesBackendConfig& config) {
  if (config.colors.empty()) return absl::InvalidArgumentError("rules.colors is empty");
  std::set<std::string> colors;
  for (const std::string& color : config.colors) {
    if (color.empty()) return absl::InvalidArgumentError("rules.colors has an empty entry");
    colors.insert(absl::AsciiStrToLower(color));
  }
  for (const auto& [word, color] : config.color_synonyms) {
    if (colors.count(absl::AsciiStrToLower(color)) == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("rules.color_synonyms[\"", word, "\"] names \"", color, "\", which is not in rules.colors"));
    }
  }
  std::set<std::string> shapes;
  for (const std::string& shape : config.shapes) shapes.insert(absl::AsciiStrToLower(shape));
  for (const auto& [word, shape] : config.shape_synonyms) {
    if (shapes.count(absl::AsciiStrToLower(shape)) == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("rules.shape_synonyms[\"", word, "\"] names \"", shape, "\", which is not in rules.shapes"));
    }
  }
  for (const std::string* letters : {&config.horizontal_symmetry_letters, &config.vertical_symmetry_letters,
                                     &config.half_turn_symmetry_letters}) {
    for (char c : *letters) {
      if (!absl::ascii_isalpha(static_cast<unsigned char>(c))) {
        return absl::InvalidArgumentError(absl::StrCat("rules symmetry letter list \"", *letters, "\" has a non-letter"));
      }
    }
  }
  if (!IsUnit(config.left_direction_x, config.left_direction_y)) {
    return absl::InvalidArgumentError("rules.left_direction is not a unit vector");
  }
  if (!IsUnit(config.top_direction_x, config.top_direction_y)) {
    return absl::InvalidArgumentError("rules.top_direction is not a unit vector");
  }
  if (!(config.next_to_max_distance_m > 0.0)) {
    return absl::InvalidArgumentError("rules.next_to_max_distance_m must be positive");
  }
  return std::unique_ptr<RulesBackend>(new RulesBackend(config));
}

RulesBackend::RulesBackend(const RulesBackendConfig& config)
    : parser_(config), builder_(config), two_arm_(config.colors) {}

absl::StatusOr<SubtaskPlan> RulesBackend::GenerateSubtasks(const EncodedImage& /*image*/,
                                                           const domain::SceneDescription& scene,
                                                           absl::string_view instruction,
                                                           const CallBounds& bounds) {
  RETURN_IF_ERROR(bounds.Check("the call"));
  RETURN_IF_ERROR(ValidateScene(scene));
  std::vector<domain::Subtask> subtasks;
  std::vector<ParsedInstruction> items;
  if (two_arm_.Matches(instruction)) {
    ASSIGN_OR_RETURN(subtasks, two_arm_.Build(instruction, scene));
  } else {
    ASSIGN_OR_RETURN(items, parser_.ParseAll(instruction));
  }
  if (!subtasks.empty()) {
    // Built by the two-arm phrasing; validated below.
  } else if (items.size() == 1) {
    ASSIGN_OR_RETURN(subtasks, builder_.Build(items.front(), scene));
  } else {
    // Items of a list may depend on each other ("the red block on the blue block and the blue block ..."); items
    // of a sequence wait for the group before them: every root of group g + 1 (no predecessor inside its group)
    // waits for every sink of group g (no successor inside its group).
    std::set<std::string> moved;
    std::vector<int> group_of;  // per subtask
    std::vector<std::vector<std::string>> own_predecessors;
    for (const ParsedInstruction& item : items) {
      ASSIGN_OR_RETURN(std::vector<domain::Subtask> part, builder_.Build(item, scene, moved));
      std::map<std::string, std::string> renamed;
      for (domain::Subtask& subtask : part) {
        const std::string id = absl::StrCat("s", subtasks.size() + 1);
        renamed[subtask.id] = id;
        subtask.id = id;
        moved.insert(subtask.pick.object_id);
        subtasks.push_back(std::move(subtask));
        group_of.push_back(item.sequence_group);
      }
      for (size_t i = subtasks.size() - part.size(); i < subtasks.size(); ++i) {
        std::vector<std::string> predecessors;
        for (const std::string& predecessor : subtasks[i].predecessors) predecessors.push_back(renamed[predecessor]);
        own_predecessors.push_back(std::move(predecessors));
      }
    }
    subtasks = InferPlacementPrecedence(std::move(subtasks));
    std::map<std::string, int> group_by_id;
    for (size_t i = 0; i < subtasks.size(); ++i) group_by_id[subtasks[i].id] = group_of[i];
    for (size_t i = 0; i < subtasks.size(); ++i) {
      for (const std::string& predecessor : own_predecessors[i]) {
        auto& list = subtasks[i].predecessors;
        if (std::find(list.begin(), list.end(), predecessor) == list.end()) list.push_back(predecessor);
      }
    }
    const int last_group = group_of.empty() ? 0 : group_of.back();
    for (int group = 1; group <= last_group; ++group) {
      std::vector<std::string> sinks;
      for (size_t i = 0; i < subtasks.size(); ++i) {
        if (group_of[i] != group - 1) continue;
        bool has_successor_in_group = false;
        for (size_t j = 0; j < subtasks.size(); ++j) {
          if (group_of[j] != group - 1) continue;
          const auto& list = subtasks[j].predecessors;
          if (std::find(list.begin(), list.end(), subtasks[i].id) != list.end()) has_successor_in_group = true;
        }
        if (!has_successor_in_group) sinks.push_back(subtasks[i].id);
      }
      for (size_t i = 0; i < subtasks.size(); ++i) {
        if (group_of[i] != group) continue;
        auto& list = subtasks[i].predecessors;
        const bool root = std::none_of(list.begin(), list.end(),
                                       [&](const std::string& id) { return group_by_id[id] == group; });
        if (!root) continue;
        for (const std::string& sink : sinks) {
          if (std::find(list.begin(), list.end(), sink) == list.end()) list.push_back(sink);
        }
      }
    }
    if (absl::Status valid = ValidatePlan(subtasks, scene); !valid.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("instruction \"", instruction, "\" asks for an impossible plan: ", valid.message()));
    }
  }
  // The builder's own contract; a failure here is a bug in it, reported rather than shipped.
  if (absl::Status valid = ValidatePlan(subtasks, scene); !valid.ok()) {
    return absl::InternalError(absl::StrCat("rules backend built an invalid plan: ", valid.message()));
  }
  SubtaskPlan plan;
  plan.subtasks = std::move(subtasks);
  plan.backend = std::string(kName);
  return plan;
}

absl::StatusOr<SceneCaption> RulesBackend::DescribeScene(const EncodedImage& /*image*/,
                                                         const domain::SceneDescription& scene,
                                                         const CallBounds& bounds) {
  RETURN_IF_ERROR(bounds.Check("the call"));
  RETURN_IF_ERROR(ValidateScene(scene));
  std::vector<std::string> order;
  std::map<std::string, int> counts;
  for (const domain::SceneObject& object : scene.objects) {
    const std::string words = DescribeObject(object);
    if (counts[words]++ == 0) order.push_back(words);
  }
  std::vector<std::string> parts;
  for (const std::string& words : order) {
    const int count = counts[words];
    if (count == 1) {
      const bool vowel = std::string("aeiou").find(words[0]) != std::string::npos;
      parts.push_back(absl::StrCat(vowel ? "an " : "a ", words));
    } else {
      parts.push_back(absl::StrCat(count, " ", words, "s"));
    }
  }
  std::string list = parts.back();
  if (parts.size() > 1) {
    list = absl::StrCat(absl::StrJoin(parts.begin(), parts.end() - 1, ", "), " and ", parts.back());
  }
  SceneCaption caption;
  caption.text = absl::StrCat("The table holds ", list, ".");
  caption.backend = std::string(kName);
  return caption;
}

absl::StatusOr<SubtaskPlan> RulesBackend::InferPrecedence(const std::vector<domain::Subtask>& subtasks,
                                                          const EncodedImage& /*image*/,
                                                          const domain::SceneDescription& scene,
                                                          const CallBounds& bounds) {
  RETURN_IF_ERROR(bounds.Check("the call"));
  RETURN_IF_ERROR(ValidateScene(scene));
  SubtaskPlan plan;
  plan.subtasks = InferPlacementPrecedence(subtasks);
  if (absl::Status valid = ValidatePlan(plan.subtasks, scene); !valid.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("subtasks: ", valid.message()));
  }
  plan.backend = std::string(kName);
  return plan;
}

}  // namespace exs2d::subtask
