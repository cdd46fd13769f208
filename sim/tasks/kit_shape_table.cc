#include "sim/tasks/kit_shape_table.h"

#include <cmath>
#include <initializer_list>

namespace exs2d::sim::tasks {
namespace {

// A segment in millimetres (readable table), converted to a stroke in meters.
struct MillimetreSegment {
  double x0, y0, x1, y1, width;
};

KitShapeSpec Make(const char* label, double symmetry_rad, Split split,
                  std::initializer_list<MillimetreSegment> segments) {
  KitShapeSpec spec;
  spec.label = label;
  spec.yaw_symmetry_rad = symmetry_rad;
  spec.split = split;
  for (const MillimetreSegment& s : segments) {
    spec.strokes.push_back(Segment(s.x0 * 1e-3, s.y0 * 1e-3, s.x1 * 1e-3, s.y1 * 1e-3, s.width * 1e-3));
  }
  return spec;
}

std::vector<KitShapeSpec>* BuildTable() {
  constexpr double kNone = 2.0 * M_PI;
  constexpr double kHalf = M_PI;
  constexpr double kQuarter = M_PI / 2.0;
  constexpr Split kTrain = Split::kTrain;
  constexpr Split kEval = Split::kEval;
  return new std::vector<KitShapeSpec>{
      Make("square", kQuarter, kTrain, {{0, 0, 0, 0, 50}}),
      Make("plus", kQuarter, kTrain, {{-22.5, 0, 22.5, 0, 15}, {0, -22.5, 0, 22.5, 15}}),
      Make("T", kNone, kTrain, {{-22.5, 22.5, 22.5, 22.5, 15}, {0, -22.5, 0, 22.5, 15}}),
      Make("L", kNone, kTrain, {{-22.5, -22.5, -22.5, 22.5, 15}, {-22.5, -22.5, 22.5, -22.5, 15}}),
      Make("rectangle", kHalf, kTrain, {{-17.5, 0, 17.5, 0, 35}}),
      Make("H", kHalf, kTrain,
           {{-22.5, -22.5, -22.5, 22.5, 15}, {22.5, -22.5, 22.5, 22.5, 15}, {-22.5, 0, 22.5, 0, 15}}),
      Make("ring", kQuarter, kTrain,
           {{-24, -24, -24, 24, 12}, {24, -24, 24, 24, 12}, {-24, 24, 24, 24, 12}, {-24, -24, 24, -24, 12}}),
      Make("Z", kHalf, kTrain,
           {{-22.5, 22.5, 22.5, 22.5, 15}, {22.5, 22.5, -22.5, -22.5, 15}, {-22.5, -22.5, 22.5, -22.5, 15}}),
      Make("E", kNone, kEval,
           {{-16.5, -24, -16.5, 24, 12},
            {-16.5, 24, 16.5, 24, 12},
            {-16.5, 0, 10.5, 0, 12},
            {-16.5, -24, 16.5, -24, 12}}),
      Make("U", kNone, kEval,
           {{-22.5, -22.5, -22.5, 22.5, 15}, {22.5, -22.5, 22.5, 22.5, 15}, {-22.5, -22.5, 22.5, -22.5, 15}}),
      Make("triangle", kNone, kEval, {{-20, -20, 20, -20, 20}, {-10, 0, 10, 0, 20}, {0, 20, 0, 20, 20}}),
      Make("X", kQuarter, kEval, {{-20, -20, 20, 20, 14}, {-20, 20, 20, -20, 14}}),
      Make("stairs", kNone, kEval, {{-20, -20, 20, -20, 20}, {-20, 0, 0, 0, 20}, {-20, 20, -20, 20, 20}}),
      Make("F", kNone, kEval,
           {{-16.5, -24, -16.5, 24, 12}, {-16.5, 24, 16.5, 24, 12}, {-16.5, 0, 10.5, 0, 12}}),
  };
}

}  // namespace

const std::vector<KitShapeSpec>& KitShapes() {
  static const std::vector<KitShapeSpec>* const kTable = BuildTable();
  return *kTable;
}

const KitShapeSpec* FindKitShape(absl::string_view label) {
  for (const KitShapeSpec& spec : KitShapes()) {
    if (spec.label == label) return &spec;
  }
  return nullptr;
}

}  // namespace exs2d::sim::tasks
