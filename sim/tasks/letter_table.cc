#include "sim/tasks/letter_table.h"

#include <initializer_list>

namespace exs2d::sim::tasks {
namespace {

// Strokes are written in cell units: u, v in [-1, 1] map to the centre lines of the outermost strokes, so
// (-1, -1) is the centre of the bottom-left stroke end.
struct UnitSegment {
  double u0, v0, u1, v1;
};

LetterSpec Make(const char* label, bool symmetric, Split split, std::initializer_list<UnitSegment> segments) {
  constexpr double kHalfU = 0.5 * (kLetterCellWidthM - kLetterStrokeWidthM);
  constexpr double kHalfV = 0.5 * (kLetterCellHeightM - kLetterStrokeWidthM);
  LetterSpec spec;
  spec.label = label;
  spec.horizontal_axis_symmetric = symmetric;
  spec.split = split;
  for (const UnitSegment& s : segments) {
    spec.strokes.push_back(
        Segment(s.u0 * kHalfU, s.v0 * kHalfV, s.u1 * kHalfU, s.v1 * kHalfV, kLetterStrokeWidthM));
  }
  return spec;
}

std::vector<LetterSpec>* BuildTable() {
  constexpr Split kTrain = Split::kTrain;
  constexpr Split kEval = Split::kEval;
  return new std::vector<LetterSpec>{
      // Training letters with a horizontal axis of symmetry.
      Make("B", true, kTrain,
           {{-1, -1, -1, 1},
            {-1, 1, 0.6, 1},
            {-1, 0, 0.6, 0},
            {-1, -1, 0.6, -1},
            {1, 0.2, 1, 0.8},
            {1, -0.8, 1, -0.2},
            {0.6, 1, 1, 0.8},
            {1, 0.2, 0.6, 0},
            {0.6, 0, 1, -0.2},
            {1, -0.8, 0.6, -1}}),
      Make("C", true, kTrain,
           {{-1, -1, -1, 1}, {-1, 1, 1, 1}, {-1, -1, 1, -1}, {1, 1, 1, 0.6}, {1, -1, 1, -0.6}}),
      Make("E", true, kTrain, {{-1, -1, -1, 1}, {-1, 1, 1, 1}, {-1, 0, 0.6, 0}, {-1, -1, 1, -1}}),
      Make("H", true, kTrain, {{-1, -1, -1, 1}, {1, -1, 1, 1}, {-1, 0, 1, 0}}),
      Make("K", true, kTrain, {{-1, -1, -1, 1}, {-1, 0, 1, 1}, {-1, 0, 1, -1}}),
      Make("O", true, kTrain, {{-1, -1, -1, 1}, {1, -1, 1, 1}, {-1, 1, 1, 1}, {-1, -1, 1, -1}}),
      // Training letters without one.
      Make("F", false, kTrain, {{-1, -1, -1, 1}, {-1, 1, 1, 1}, {-1, 0, 0.6, 0}}),
      Make("G", false, kTrain,
           {{-1, -1, -1, 1}, {-1, 1, 1, 1}, {-1, -1, 1, -1}, {1, -1, 1, 0}, {0.1, 0, 1, 0}}),
      Make("J", false, kTrain, {{-0.2, 1, 1, 1}, {0.6, -1, 0.6, 1}, {-1, -1, 0.6, -1}, {-1, -1, -1, -0.4}}),
      Make("L", false, kTrain, {{-1, -1, -1, 1}, {-1, -1, 1, -1}}),
      Make("P", false, kTrain, {{-1, -1, -1, 1}, {-1, 1, 1, 1}, {-1, 0, 1, 0}, {1, 0, 1, 1}}),
      Make("R", false, kTrain, {{-1, -1, -1, 1}, {-1, 1, 1, 1}, {-1, 0, 1, 0}, {1, 0, 1, 1}, {0, 0, 1, -1}}),
      Make("T", false, kTrain, {{-1, 1, 1, 1}, {0, -1, 0, 1}}),
      Make("V", false, kTrain, {{-1, 1, 0, -1}, {1, 1, 0, -1}}),
      // Evaluation letters with a horizontal axis of symmetry.
      Make("D", true, kEval,
           {{-1, -1, -1, 1},
            {-1, 1, 0.3, 1},
            {-1, -1, 0.3, -1},
            {0.3, 1, 1, 0.4},
            {0.3, -1, 1, -0.4},
            {1, -0.4, 1, 0.4}}),
      Make("I", true, kEval, {{0, -1, 0, 1}, {-0.7, 1, 0.7, 1}, {-0.7, -1, 0.7, -1}}),
      Make("X", true, kEval, {{-1, -1, 1, 1}, {-1, 1, 1, -1}}),
      // Evaluation letters without one.
      Make("N", false, kEval, {{-1, -1, -1, 1}, {1, -1, 1, 1}, {-1, 1, 1, -1}}),
      Make("S", false, kEval, {{-1, 1, 1, 1}, {-1, 0, -1, 1}, {-1, 0, 1, 0}, {1, -1, 1, 0}, {-1, -1, 1, -1}}),
      Make("U", false, kEval, {{-1, -1, -1, 1}, {1, -1, 1, 1}, {-1, -1, 1, -1}}),
      Make("Z", false, kEval, {{-1, 1, 1, 1}, {1, 1, -1, -1}, {-1, -1, 1, -1}}),
      Make("A", false, kEval, {{-1, -1, 0, 1}, {1, -1, 0, 1}, {-0.4, -0.2, 0.4, -0.2}}),
      Make("Y", false, kEval, {{-1, 1, 0, 0}, {1, 1, 0, 0}, {0, 0, 0, -1}}),
  };
}

}  // namespace

const std::vector<LetterSpec>& Letters() {
  static const std::vector<LetterSpec>* const kTable = BuildTable();
  return *kTable;
}

const LetterSpec* FindLetter(absl::string_view label) {
  for (const LetterSpec& spec : Letters()) {
    if (spec.label == label) return &spec;
  }
  return nullptr;
}

}  // namespace exs2d::sim::tasks
