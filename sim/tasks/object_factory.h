// Builders of the benchmark objects (geometry, mass, friction, symmetry, grasp point) shared by the task
// families, with their dimensions as named constants. Ravens sizes (reference/ravens-cliport-tasks.md
// §2.0b): 4 cm blocks of 10 g, ~0.12 m bowls ~0.035 m high, 0.12 m zone frames, a 0.28 x 0.20 x 0.005 m kit.
//
// Frames: object frame of episode.h (origin at the bottom centre of the footprint). Units: SI.
// Errors: INVALID_ARGUMENT for a colour outside the palette. Thread-safety: pure functions.
#ifndef EXS2D_SIM_TASKS_OBJECT_FACTORY_H_
#define EXS2D_SIM_TASKS_OBJECT_FACTORY_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/domain/subtask.h"
#include "sim/tasks/episode.h"
#include "sim/tasks/stroke_geometry.h"

namespace exs2d::sim::tasks {

inline constexpr double kBlockSizeM = 0.04;
inline constexpr double kBlockMassKg = 0.01;
inline constexpr double kBowlAcrossFlatsM = 0.12;  // Octagon, outer.
inline constexpr double kBowlHeightM = 0.035;
inline constexpr double kBowlWallThicknessM = 0.006;
inline constexpr double kBowlFloorThicknessM = 0.003;
inline constexpr double kZoneBorderM = 0.006;
inline constexpr double kMarkingThicknessM = 0.001;
inline constexpr double kKitSizeXM = 0.28;
inline constexpr double kKitSizeYM = 0.20;
inline constexpr double kKitThicknessM = 0.005;
inline constexpr double kKitHoleInflateM = 0.0015;  // The marking outlines the piece by 1.5 mm a side.
inline constexpr double kStrokePieceMassKg = 0.02;
// Family (g) roll-in-bowl-then-lid: a roll stands upright and its top stays 4 mm below the bowl's rim, so a
// lid rests on the bowl's walls and never on the roll. The lid is 2 mm wider than the bowl on each flat and
// is placed at the bowl's yaw (modulo 45 degrees), so lids on neighbouring bowls never touch.
inline constexpr double kRollAcrossFlatsM = 0.04;
inline constexpr double kRollHeightM = 0.028;
inline constexpr double kRollMassKg = 0.01;
inline constexpr double kLidAcrossFlatsM = 0.124;
inline constexpr double kLidThicknessM = 0.01;  // Above grounding's 6 mm zone_max_height_m.
inline constexpr double kLidMassKg = 0.03;

// A 4 cm cube; quarter-turn symmetric.
absl::StatusOr<TaskObject> MakeBlock(std::string id, absl::string_view color);
// A fixed octagonal bowl: a floor plate and 8 wall boxes; yaw irrelevant.
absl::StatusOr<TaskObject> MakeBowl(std::string id, absl::string_view color);
// A regular octagonal prism across_flats_m wide and height_m tall standing on its base, as four overlapping
// boxes (MuJoCo collides convex pieces; the union of the four bands between opposite faces is exactly the
// octagon).
std::vector<GeometryBox> OctagonalPrismBoxes(double across_flats_m, double height_m, bool collides);
// A movable roll (family g): an upright octagonal "cylinder" 4 cm across and 2.8 cm tall, category kBlock
// with label "roll" (the contracts have no roll category), described as "{color} roll".
absl::StatusOr<TaskObject> MakeRoll(std::string id, absl::string_view color);
// A movable flat octagonal lid (family g) 0.124 m across and 1 cm thick, category kKitPiece with label "lid",
// described as "{color} lid"; grasped at its top centre. It collides through its 0 and 90 degree bands (a
// plus spanning the bowl), the diagonal bands are visual only.
absl::StatusOr<TaskObject> MakeLid(std::string id, absl::string_view color);
// Family (h) carry-tray-to-stand: a 0.34 x 0.08 m tray (an 8 mm plate with a 5 cm tall handle block at each
// end, handle centres 0.30 m apart) and a stand of two 4 cm pedestals under the handles. The handles rise
// above the payload's centre of mass, so a tray hanging from both handle cups (ball joints, see
// TaskObject::suction_pivots) stays upright and level; hanging from one, it swings down at that end and its
// payload slides out of the tray's middle (tray and payload friction 0.15: sliding from 8.5 degrees).
inline constexpr double kTrayLengthM = 0.34;
inline constexpr double kTrayWidthM = 0.08;
inline constexpr double kTrayPlateThicknessM = 0.008;
inline constexpr double kTrayHandleLengthM = 0.04;
inline constexpr double kTrayHandleHeightM = 0.05;
inline constexpr double kTrayHandleOffsetM = 0.15;  // Handle centres at +-this along the tray's x.
inline constexpr double kTrayMassKg = 0.06;
inline constexpr double kTrayFriction = 0.15;
inline constexpr double kTrayMiddleHalfM = 0.04;  // The payload must stay within this of the centre.
inline constexpr double kStandHeightM = 0.04;
inline constexpr double kStandPedestalLengthM = 0.05;
inline constexpr double kStandPedestalWidthM = 0.09;

// The movable tray (family h): category kKitPiece with label "tray" (the contracts have no tray category);
// suction pivots on it; grasp points at its handles' top centres (+-kTrayHandleOffsetM, 0).
absl::StatusOr<TaskObject> MakeTray(std::string id, absl::string_view color);
// The fixed stand (family h): two pedestals at +-kTrayHandleOffsetM along its x, category kZone with label
// "stand", described as "{color} stand".
absl::StatusOr<TaskObject> MakeStand(std::string id, absl::string_view color);
// The cloth (family h, fold-cloth): 9 x 9 nodes of 4 mm radius, 2.75 cm apart (0.22 m between the corner
// nodes' centres, 0.228 m across), 40 g, friction 0.8; category kKitPiece with label "cloth", described as
// "{color} cloth"; one flat box of its footprint, 8 mm high; grasp point at its centre (the fold subtasks
// name their own corners).
inline constexpr int kClothCount = 9;
inline constexpr double kClothSpacingM = 0.0275;
inline constexpr double kClothNodeRadiusM = 0.004;
inline constexpr double kClothMassKg = 0.04;
inline constexpr double kClothFriction = 0.8;
absl::StatusOr<TaskObject> MakeCloth(std::string id, absl::string_view color);
// A fixed, visual-only square frame of outer side size_m, 1 mm high.
absl::StatusOr<TaskObject> MakeZone(std::string id, absl::string_view color, double size_m);
// A movable piece extruded from strokes (letter or kit piece).
absl::StatusOr<TaskObject> MakeStrokePiece(std::string id, domain::ObjectCategory category,
                                           absl::string_view color, std::string label,
                                           const std::vector<Stroke>& strokes, double height_m,
                                           double yaw_symmetry_rad);
// The fixed brown kit plate.
TaskObject MakeKit(std::string id);
// A visual-only 1 mm dark marking of a shape on the kit, resting on the kit's top face.
TaskObject MakeKitHole(std::string id, std::string label, const std::vector<Stroke>& strokes,
                       double yaw_symmetry_rad, std::string support_id);

// What a subtask says about an object: id, category, colour, label and description.
domain::ObjectRef ObjectRefOf(const TaskObject& object);

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_OBJECT_FACTORY_H_
