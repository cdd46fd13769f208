#include "common/domain/scene.h"

#include <array>
#include <utility>

#include "absl/strings/str_cat.h"

namespace exs2d::domain {
namespace {

constexpr std::array<std::pair<ObjectCategory, absl::string_view>, 8> kCategoryNames = {{
    {ObjectCategory::kUnknown, "unknown"},
    {ObjectCategory::kBlock, "block"},
    {ObjectCategory::kBowl, "bowl"},
    {ObjectCategory::kZone, "zone"},
    {ObjectCategory::kLetter, "letter"},
    {ObjectCategory::kKit, "kit"},
    {ObjectCategory::kKitHole, "kit_hole"},
    {ObjectCategory::kKitPiece, "kit_piece"},
}};

}  // namespace

absl::string_view CategoryName(ObjectCategory category) {
  for (const auto& [value, name] : kCategoryNames) {
    if (value == category) return name;
  }
  return "unknown";
}

absl::StatusOr<ObjectCategory> ParseCategory(absl::string_view name) {
  for (const auto& [value, known] : kCategoryNames) {
    if (known == name) return value;
  }
  return absl::InvalidArgumentError(absl::StrCat("unknown object category \"", name,
                                                 "\"; expected block, bowl, zone, letter, kit, kit_hole, "
                                                 "kit_piece or unknown"));
}

}  // namespace exs2d::domain
