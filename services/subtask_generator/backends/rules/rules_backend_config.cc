#include "services/subtask_generator/backends/rules/rules_backend_config.h"

#include <array>
#include <utility>

#include "absl/strings/str_cat.h"

namespace exs2d::subtask {
namespace {

constexpr std::array<std::pair<StackOrder, absl::string_view>, 4> kStackOrders = {{
    {StackOrder::kLargestFirst, "largest_first"},
    {StackOrder::kNearestFirst, "nearest_first"},
    {StackOrder::kFarthestFirst, "farthest_first"},
    {StackOrder::kSceneOrder, "scene_order"},
}};

constexpr std::array<std::pair<TargetChoice, absl::string_view>, 2> kTargetChoices = {{
    {TargetChoice::kSceneOrder, "scene_order"},
    {TargetChoice::kNearest, "nearest"},
}};

}  // namespace

absl::string_view StackOrderName(StackOrder order) {
  for (const auto& [value, name] : kStackOrders) {
    if (value == order) return name;
  }
  return "largest_first";
}

absl::StatusOr<StackOrder> ParseStackOrder(absl::string_view name) {
  for (const auto& [value, known] : kStackOrders) {
    if (known == name) return value;
  }
  return absl::InvalidArgumentError(absl::StrCat("rules.stack_order \"", name,
                                                 "\" is unknown; expected largest_first, nearest_first, "
                                                 "farthest_first or scene_order"));
}

absl::string_view TargetChoiceName(TargetChoice choice) {
  for (const auto& [value, name] : kTargetChoices) {
    if (value == choice) return name;
  }
  return "scene_order";
}

absl::StatusOr<TargetChoice> ParseTargetChoice(absl::string_view name) {
  for (const auto& [value, known] : kTargetChoices) {
    if (known == name) return value;
  }
  return absl::InvalidArgumentError(
      absl::StrCat("rules.target_choice \"", name, "\" is unknown; expected scene_order or nearest"));
}

}  // namespace exs2d::subtask
