#include "sim/tasks/object_factory.h"

#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"
#include "sim/tasks/palette.h"

namespace exs2d::sim::tasks {
namespace {

GeometryBox Box(double x, double y, double z, double half_x, double half_y, double half_z, double yaw,
                bool collides) {
  GeometryBox box;
  box.center_m = Eigen::Vector3d(x, y, z);
  box.half_extents_m = Eigen::Vector3d(half_x, half_y, half_z);
  box.yaw_rad = yaw;
  box.collides = collides;
  return box;
}

}  // namespace

absl::StatusOr<TaskObject> MakeBlock(std::string id, absl::string_view color) {
  TaskObject object;
  ASSIGN_OR_RETURN(object.rgb, PaletteRgb(color));
  object.id = std::move(id);
  object.category = domain::ObjectCategory::kBlock;
  object.color = std::string(color);
  object.description = absl::StrCat(color, " block");
  object.movable = true;
  object.mass_kg = kBlockMassKg;
  object.friction = 1.0;
  const double half = 0.5 * kBlockSizeM;
  object.boxes.push_back(Box(0, 0, half, half, half, half, 0, true));
  object.height_m = kBlockSizeM;
  object.yaw_symmetry_rad = M_PI / 2.0;
  return object;
}

absl::StatusOr<TaskObject> MakeBowl(std::string id, absl::string_view color) {
  TaskObject object;
  ASSIGN_OR_RETURN(object.rgb, PaletteRgb(color));
  object.id = std::move(id);
  object.category = domain::ObjectCategory::kBowl;
  object.color = std::string(color);
  object.description = absl::StrCat(color, " bowl");
  object.movable = false;
  object.mass_kg = 0.1;
  object.friction = 1.0;
  const double apothem = 0.5 * kBowlAcrossFlatsM;
  // The floor's corners stay inside the walls' inner faces so nothing sticks out of the octagon.
  const double floor_half = (apothem - kBowlWallThicknessM) / std::sqrt(2.0);
  object.boxes.push_back(
      Box(0, 0, 0.5 * kBowlFloorThicknessM, floor_half, floor_half, 0.5 * kBowlFloorThicknessM, 0, true));
  // Outer side length of the octagon: adjacent walls meet at the outer corners.
  const double side = 2.0 * apothem * std::tan(M_PI / 8.0);
  const double wall_radius = apothem - 0.5 * kBowlWallThicknessM;
  for (int k = 0; k < 8; ++k) {
    const double angle = k * M_PI / 4.0;
    object.boxes.push_back(Box(wall_radius * std::cos(angle), wall_radius * std::sin(angle),
                               0.5 * kBowlHeightM, 0.5 * kBowlWallThicknessM, 0.5 * side, 0.5 * kBowlHeightM,
                               angle, true));
  }
  object.height_m = kBowlHeightM;
  object.yaw_symmetry_rad = 0.0;
  return object;
}

std::vector<GeometryBox> OctagonalPrismBoxes(double across_flats_m, double height_m, bool collides) {
  // Band k lies between the faces at angles k*45 and k*45+180 degrees, clipped by the faces at +-90 degrees
  // from them: every point of the octagon lies within 22.5 degrees of one band's axis, hence inside it.
  const double apothem = 0.5 * across_flats_m;
  const double half_side = apothem * std::tan(M_PI / 8.0);
  std::vector<GeometryBox> boxes;
  for (int k = 0; k < 4; ++k) {
    boxes.push_back(Box(0, 0, 0.5 * height_m, apothem, half_side, 0.5 * height_m, k * M_PI / 4.0, collides));
  }
  return boxes;
}

absl::StatusOr<TaskObject> MakeRoll(std::string id, absl::string_view color) {
  TaskObject object;
  ASSIGN_OR_RETURN(object.rgb, PaletteRgb(color));
  object.id = std::move(id);
  object.category = domain::ObjectCategory::kBlock;
  object.color = std::string(color);
  object.label = "roll";
  object.description = absl::StrCat(color, " roll");
  object.movable = true;
  object.mass_kg = kRollMassKg;
  object.friction = 1.0;
  object.boxes = OctagonalPrismBoxes(kRollAcrossFlatsM, kRollHeightM, true);
  object.height_m = kRollHeightM;
  object.yaw_symmetry_rad = M_PI / 4.0;
  return object;
}

absl::StatusOr<TaskObject> MakeLid(std::string id, absl::string_view color) {
  TaskObject object;
  ASSIGN_OR_RETURN(object.rgb, PaletteRgb(color));
  object.id = std::move(id);
  object.category = domain::ObjectCategory::kKitPiece;
  object.color = std::string(color);
  object.label = "lid";
  object.description = absl::StrCat(color, " lid");
  object.movable = true;
  object.mass_kg = kLidMassKg;
  object.friction = 1.0;
  object.boxes = OctagonalPrismBoxes(kLidAcrossFlatsM, kLidThicknessM, true);
  // Only the bands at 0 and 90 degrees collide (a plus resting on four of the bowl's eight walls): all four
  // bands against eight walls made up to ~100 contacts per lid, which overflowed the sim's contact budget.
  object.boxes[1].collides = false;
  object.boxes[3].collides = false;
  object.height_m = kLidThicknessM;
  // A quarter turn, not the octagon's eighth: the oracle turns the lid onto the bowl's yaw modulo this, and
  // at a quarter turn the lid's bounding square stays the bowl's (neighbouring lids keep their clearance).
  object.yaw_symmetry_rad = M_PI / 2.0;
  return object;
}

absl::StatusOr<TaskObject> MakeTray(std::string id, absl::string_view color) {
  TaskObject object;
  ASSIGN_OR_RETURN(object.rgb, PaletteRgb(color));
  object.id = std::move(id);
  object.category = domain::ObjectCategory::kKitPiece;
  object.color = std::string(color);
  object.label = "tray";
  object.description = absl::StrCat(color, " tray");
  object.movable = true;
  object.mass_kg = kTrayMassKg;
  object.friction = kTrayFriction;
  object.suction_pivots = true;
  const double plate_half_x = 0.5 * kTrayLengthM - kTrayHandleLengthM;
  object.boxes.push_back(Box(0, 0, 0.5 * kTrayPlateThicknessM, plate_half_x, 0.5 * kTrayWidthM,
                             0.5 * kTrayPlateThicknessM, 0, true));
  for (double side : {1.0, -1.0}) {
    object.boxes.push_back(Box(side * kTrayHandleOffsetM, 0, 0.5 * kTrayHandleHeightM,
                               0.5 * kTrayHandleLengthM, 0.5 * kTrayWidthM, 0.5 * kTrayHandleHeightM, 0,
                               true));
  }
  object.height_m = kTrayHandleHeightM;
  object.yaw_symmetry_rad = M_PI;
  return object;
}

absl::StatusOr<TaskObject> MakeCloth(std::string id, absl::string_view color) {
  TaskObject object;
  ASSIGN_OR_RETURN(object.rgb, PaletteRgb(color));
  object.id = std::move(id);
  object.category = domain::ObjectCategory::kKitPiece;
  object.color = std::string(color);
  object.label = "cloth";
  object.description = absl::StrCat(color, " cloth");
  object.movable = true;
  object.mass_kg = kClothMassKg;
  object.friction = kClothFriction;
  object.cloth_count = kClothCount;
  object.cloth_spacing_m = kClothSpacingM;
  object.cloth_node_radius_m = kClothNodeRadiusM;
  const double half = 0.5 * (kClothCount - 1) * kClothSpacingM + kClothNodeRadiusM;
  object.boxes.push_back(Box(0, 0, kClothNodeRadiusM, half, half, kClothNodeRadiusM, 0, true));
  object.height_m = 2.0 * kClothNodeRadiusM;
  object.yaw_symmetry_rad = 2.0 * M_PI;
  return object;
}

absl::StatusOr<TaskObject> MakeStand(std::string id, absl::string_view color) {
  TaskObject object;
  ASSIGN_OR_RETURN(object.rgb, PaletteRgb(color));
  object.id = std::move(id);
  object.category = domain::ObjectCategory::kZone;
  object.color = std::string(color);
  object.label = "stand";
  object.description = absl::StrCat(color, " stand");
  object.movable = false;
  object.mass_kg = 0.5;
  object.friction = 1.0;
  for (double side : {1.0, -1.0}) {
    object.boxes.push_back(Box(side * kTrayHandleOffsetM, 0, 0.5 * kStandHeightM, 0.5 * kStandPedestalLengthM,
                               0.5 * kStandPedestalWidthM, 0.5 * kStandHeightM, 0, true));
  }
  object.height_m = kStandHeightM;
  object.yaw_symmetry_rad = M_PI;
  return object;
}

absl::StatusOr<TaskObject> MakeZone(std::string id, absl::string_view color, double size_m) {
  TaskObject object;
  ASSIGN_OR_RETURN(object.rgb, PaletteRgb(color));
  object.id = std::move(id);
  object.category = domain::ObjectCategory::kZone;
  object.color = std::string(color);
  object.description = absl::StrCat(color, " zone");
  object.movable = false;
  object.mass_kg = 0.0;
  object.friction = 0.0;
  const double half = 0.5 * size_m;
  const double border = 0.5 * kZoneBorderM;
  const double z = 0.5 * kMarkingThicknessM;
  object.boxes.push_back(Box(half - border, 0, z, border, half, z, 0, false));
  object.boxes.push_back(Box(-half + border, 0, z, border, half, z, 0, false));
  object.boxes.push_back(Box(0, half - border, z, half - kZoneBorderM, border, z, 0, false));
  object.boxes.push_back(Box(0, -half + border, z, half - kZoneBorderM, border, z, 0, false));
  object.height_m = kMarkingThicknessM;
  object.yaw_symmetry_rad = 0.0;
  return object;
}

absl::StatusOr<TaskObject> MakeStrokePiece(std::string id, domain::ObjectCategory category,
                                           absl::string_view color, std::string label,
                                           const std::vector<Stroke>& strokes, double height_m,
                                           double yaw_symmetry_rad) {
  TaskObject object;
  ASSIGN_OR_RETURN(object.rgb, PaletteRgb(color));
  object.id = std::move(id);
  object.category = category;
  object.color = std::string(color);
  object.description = category == domain::ObjectCategory::kLetter ? absl::StrCat(color, " letter ", label)
                                                                   : absl::StrCat(color, " ", label);
  object.label = std::move(label);
  object.movable = true;
  object.mass_kg = kStrokePieceMassKg;
  object.friction = 1.0;
  for (const Stroke& stroke : strokes) object.boxes.push_back(StrokeToBox(stroke, 0.0, height_m, true));
  object.height_m = height_m;
  object.yaw_symmetry_rad = yaw_symmetry_rad;
  object.grasp_point_m = StrokeGraspPoint(strokes);
  return object;
}

TaskObject MakeKit(std::string id) {
  TaskObject object;
  object.id = std::move(id);
  object.category = domain::ObjectCategory::kKit;
  object.color = "brown";
  object.rgb = {156, 117, 95};
  object.description = "kit";
  object.movable = false;
  object.mass_kg = 0.5;
  object.friction = 1.0;
  object.boxes.push_back(
      Box(0, 0, 0.5 * kKitThicknessM, 0.5 * kKitSizeXM, 0.5 * kKitSizeYM, 0.5 * kKitThicknessM, 0, true));
  object.height_m = kKitThicknessM;
  object.yaw_symmetry_rad = M_PI;
  return object;
}

TaskObject MakeKitHole(std::string id, std::string label, const std::vector<Stroke>& strokes,
                       double yaw_symmetry_rad, std::string support_id) {
  TaskObject object;
  object.id = std::move(id);
  object.category = domain::ObjectCategory::kKitHole;
  object.rgb = {51, 51, 51};  // Ravens' hole colour (0.2, 0.2, 0.2).
  object.description = absl::StrCat(label, " hole");
  object.label = std::move(label);
  object.movable = false;
  object.mass_kg = 0.0;
  object.friction = 0.0;
  for (const Stroke& stroke : strokes) {
    object.boxes.push_back(StrokeToBox(stroke, 0.0, kMarkingThicknessM, false, kKitHoleInflateM));
  }
  object.height_m = kMarkingThicknessM;
  object.yaw_symmetry_rad = yaw_symmetry_rad;
  object.support_id = std::move(support_id);
  return object;
}

domain::ObjectRef ObjectRefOf(const TaskObject& object) {
  domain::ObjectRef ref;
  ref.object_id = object.id;
  ref.category = object.category;
  ref.color = object.color;
  ref.label = object.label;
  ref.description = object.description;
  return ref;
}

}  // namespace exs2d::sim::tasks
