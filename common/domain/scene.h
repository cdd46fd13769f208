// Plain C++ description of a tabletop scene, shared by the services that reason about objects (grounding's
// DescribeScene output, the subtask generator's input, the simulated task families' ground truth). No
// protobuf types here: each service converts at its gRPC edge.
//
// Frame: the world (cell) frame of docs/architecture.md §4: origin on the table surface, z up, meters and radians.
#ifndef EXS2D_COMMON_DOMAIN_SCENE_H_
#define EXS2D_COMMON_DOMAIN_SCENE_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace exs2d::domain {

enum class ObjectCategory {
  kUnknown = 0,
  kBlock,
  kBowl,
  kZone,
  kLetter,
  kKit,
  kKitHole,
  kKitPiece,
};

// Lower-case wire name: "block", "bowl", "zone", "letter", "kit", "kit_hole", "kit_piece", "unknown".
absl::string_view CategoryName(ObjectCategory category);
// Inverse of CategoryName; INVALID_ARGUMENT for an unknown name.
absl::StatusOr<ObjectCategory> ParseCategory(absl::string_view name);

// A pose in the table plane: position of the footprint centre and yaw about world z.
struct Se2Pose {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

// The hollow of an open container (a bowl), as perception measured it from depth (its inside lies lower than
// its rim): the object is a floor slab and walls around its footprint, not a solid box. The outline is the
// footprint rectangle (size_x_m x size_y_m at the pose's yaw) with each corner cut off by a 45-degree chamfer
// `corner_cut_m` long along both sides: 0 for a rectangular container; about 0.29 x the width for an
// octagonal or round one (the octagon of the support lines in eight directions). Meters.
struct ContainerOpening {
  double wall_thickness_m = 0.0;  // Wall thickness, (0, min(size_x_m, size_y_m) / 2).
  double floor_height_m = 0.0;    // Top of the inside floor above the object's bottom, [0, size_z_m).
  double corner_cut_m = 0.0;  // Chamfer along each side from each corner, [0, min(size_x_m, size_y_m) / 2].
};

struct SceneObject {
  std::string id;        // Unique within one scene, e.g. "block_red_0".
  ObjectCategory category = ObjectCategory::kUnknown;
  std::string color;     // Palette colour name ("red"); empty when the object has none.
  std::string label;     // Letter ("E") or shape name ("plus"); empty when not applicable.
  Se2Pose pose;          // World frame.
  double top_height_m = 0.0;  // Height of the object's top surface above the table.
  double size_x_m = 0.0;      // Footprint extent along the object's own x axis.
  double size_y_m = 0.0;      // Footprint extent along the object's own y axis.
  double size_z_m = 0.0;      // Object height (its own, not counting what it stands on).
  // Set for an open container whose hollow was measured; absent: the object is solid over its box.
  std::optional<ContainerOpening> opening;
  // The footprint looks the same turned by this about z, [0, 2 pi]: pi / 2 a square, 2 pi no symmetry; 0 when
  // unknown or any turn fits (then the yaw says nothing). The proto's SceneObject.yaw_symmetry_rad.
  double yaw_symmetry_rad = 0.0;
};

// OK when `object.opening` is absent or fits its box (the bounds above); else INVALID_ARGUMENT naming
// `field`.opening.<key>.
absl::Status ValidateOpening(const SceneObject& object, absl::string_view field);

struct SceneDescription {
  std::vector<SceneObject> objects;
  std::string text;  // The natural-language environment description e_t.
};

}  // namespace exs2d::domain

#endif  // EXS2D_COMMON_DOMAIN_SCENE_H_
