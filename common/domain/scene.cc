#include "common/domain/scene.h"

#include <algorithm>
#include <array>
#include <cmath>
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

absl::Status ValidateOpening(const SceneObject& object, absl::string_view field) {
  if (!object.opening.has_value()) return absl::OkStatus();
  const ContainerOpening& opening = *object.opening;
  const double half_side = 0.5 * std::min(object.size_x_m, object.size_y_m);
  if (!(opening.wall_thickness_m > 0.0 && opening.wall_thickness_m < half_side)) {
    return absl::InvalidArgumentError(
        absl::StrCat(field, ".opening.wall_thickness_m: ", opening.wall_thickness_m, " m must be in (0, ",
                     half_side, ") m (half the footprint's shorter side)"));
  }
  if (!(opening.floor_height_m >= 0.0 && opening.floor_height_m < object.size_z_m)) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".opening.floor_height_m: ", opening.floor_height_m,
                                                   " m must be in [0, ", object.size_z_m,
                                                   ") m (the object's height)"));
  }
  if (!(opening.corner_cut_m >= 0.0 && opening.corner_cut_m <= half_side)) {
    return absl::InvalidArgumentError(absl::StrCat(field, ".opening.corner_cut_m: ", opening.corner_cut_m,
                                                   " m must be in [0, ", half_side, "] m"));
  }
  return absl::OkStatus();
}

}  // namespace exs2d::domain
