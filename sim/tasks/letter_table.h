// Stroke table of the letter pieces of family (c) symmetric-letters. Each letter is drawn upright in its own
// frame (x right, y up, origin at the centre of a 0.045 x 0.055 m cell) with 0.01 m strokes, and extruded
// 0.02 m tall. "Horizontal axis of symmetry" means a top-bottom mirror (y -> -y) maps the letter onto itself
// (B C D E H I K O X); the other letters have none (some have a vertical axis: A T U V Y; some only a
// half-turn: N S Z) so that the benchmark separates the two notions. Letters are split into disjoint
// training and evaluation sets, each holding both kinds.
//
// Thread-safety: immutable table, safe from any thread.
#ifndef EXS2D_SIM_TASKS_LETTER_TABLE_H_
#define EXS2D_SIM_TASKS_LETTER_TABLE_H_

#include <string>
#include <vector>

#include "absl/strings/string_view.h"
#include "sim/tasks/episode.h"
#include "sim/tasks/stroke_geometry.h"

namespace exs2d::sim::tasks {

inline constexpr double kLetterCellWidthM = 0.045;
inline constexpr double kLetterCellHeightM = 0.055;
inline constexpr double kLetterStrokeWidthM = 0.01;
inline constexpr double kLetterHeightM = 0.02;

struct LetterSpec {
  std::string label;  // Upper-case letter.
  std::vector<Stroke> strokes;
  bool horizontal_axis_symmetric = false;  // Declared; the unit test checks it by mirroring the strokes.
  Split split = Split::kTrain;
};

// Every letter of the table, training letters first.
const std::vector<LetterSpec>& Letters();

// The letter with this label, nullptr when the table has none.
const LetterSpec* FindLetter(absl::string_view label);

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_LETTER_TABLE_H_
