// Stroke table of the kit pieces of family (d) assemble-kit: shapes of at most 0.06 x 0.07 m built from
// boxes, each with its rotational symmetry period about z (2*pi: none; pi: a half-turn maps it onto itself;
// pi/2: a quarter-turn), which the kit reward uses to compare yaws. Disjoint training and evaluation sets,
// as Ravens' kitting shapes 0..13 / 14..19.
//
// Thread-safety: immutable table, safe from any thread.
#ifndef EXS2D_SIM_TASKS_KIT_SHAPE_TABLE_H_
#define EXS2D_SIM_TASKS_KIT_SHAPE_TABLE_H_

#include <string>
#include <vector>

#include "absl/strings/string_view.h"
#include "sim/tasks/episode.h"
#include "sim/tasks/stroke_geometry.h"

namespace exs2d::sim::tasks {

inline constexpr double kKitPieceHeightM = 0.02;

struct KitShapeSpec {
  std::string label;  // "square", "plus", "E", ...
  std::vector<Stroke> strokes;
  double yaw_symmetry_rad = 2.0 * M_PI;  // Declared; the unit test checks it by rotating the strokes.
  Split split = Split::kTrain;
};

// Every kit shape, training shapes first.
const std::vector<KitShapeSpec>& KitShapes();

// The shape with this label, nullptr when the table has none.
const KitShapeSpec* FindKitShape(absl::string_view label);

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_KIT_SHAPE_TABLE_H_
