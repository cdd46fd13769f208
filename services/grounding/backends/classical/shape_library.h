// Letters and kit shapes built from box strokes, as the simulated task families build their pieces
// (sim/tasks/). Each shape is a list of strokes in the shape's own frame: x to the right,
// y "up" the letter, origin at the frame the task families place (the footprint centre), meters. Strokes are
// ~0.02 m tall boxes; only their footprint matters here.
//
// The classical backend renders these footprints into heightmap-pixel templates for 36-rotation template
// matching; rotational symmetry is measured from the footprints, not declared.
//
// Thread-safety: immutable data.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_SHAPE_LIBRARY_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_SHAPE_LIBRARY_H_

#include <string>
#include <vector>

#include "absl/strings/string_view.h"

namespace exs2d::grounding {

struct Stroke {
  double center_x_m = 0.0;
  double center_y_m = 0.0;
  double size_x_m = 0.0;
  double size_y_m = 0.0;
  double yaw_rad = 0.0;  // Stroke rotation in the shape frame (diagonals of A, K, V, X...).
};

// kKitHole: a kit shape's marking on the kit plate, drawn inflated (ShapeMatcher derives these).
enum class ShapeKind { kLetter, kKitShape, kKitHole };

struct ShapeDefinition {
  std::string label;  // "E", "plus"...
  ShapeKind kind = ShapeKind::kLetter;
  std::vector<Stroke> strokes;
};

// True when the point (shape frame, meters) lies on a stroke.
bool ShapeContains(const ShapeDefinition& shape, double x_m, double y_m);

// The built-in stroke tables, copied from the simulated families (sim/tasks/letter_table.cc
// and kit_shape_table.cc; keep in sync): 23 letters in a 0.045 x 0.055 m cell with 0.01 m strokes, and 14
// kit shapes. Caveat: the tables contain near-rotations (N vs Z, U vs C without its stubs), which only the
// cell's aspect ratio tells apart at an unknown yaw.
const std::vector<ShapeDefinition>& BuiltinShapes();

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_SHAPE_LIBRARY_H_
