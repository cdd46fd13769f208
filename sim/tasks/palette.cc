#include "sim/tasks/palette.h"

#include <array>
#include <utility>

#include "absl/strings/str_cat.h"

namespace exs2d::sim::tasks {
namespace {

constexpr std::array<std::pair<absl::string_view, Rgb>, 11> kPalette = {{
    {"blue", {78, 121, 167}},
    {"red", {255, 87, 89}},
    {"green", {89, 169, 79}},
    {"orange", {242, 142, 43}},
    {"yellow", {237, 201, 72}},
    {"purple", {176, 122, 161}},
    {"pink", {255, 157, 167}},
    {"cyan", {118, 183, 178}},
    {"brown", {156, 117, 95}},
    {"gray", {186, 176, 172}},
    {"white", {255, 255, 255}},
}};

}  // namespace

const std::vector<std::string>& PaletteColorNames() {
  static const std::vector<std::string>* const kNames = [] {
    auto* names = new std::vector<std::string>();
    for (const auto& [name, rgb] : kPalette) names->emplace_back(name);
    return names;
  }();
  return *kNames;
}

absl::StatusOr<Rgb> PaletteRgb(absl::string_view name) {
  for (const auto& [known, rgb] : kPalette) {
    if (known == name) return rgb;
  }
  return absl::InvalidArgumentError(absl::StrCat("color \"", name, "\" is not in the Ravens palette"));
}

const std::vector<std::string>& ColorsForSplit(Split split) {
  static const std::vector<std::string>* const kTrain =
      new std::vector<std::string>{"blue", "red", "green", "yellow", "brown", "gray", "cyan"};
  static const std::vector<std::string>* const kEval =
      new std::vector<std::string>{"blue", "red", "green", "orange", "purple", "pink", "white"};
  return split == Split::kTrain ? *kTrain : *kEval;
}

}  // namespace exs2d::sim::tasks
