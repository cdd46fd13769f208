#include "services/grounding/backends/classical/shape_library.h"

#include <array>
#include <cmath>
#include <initializer_list>

namespace exs2d::grounding {
namespace {

// The simulated families' letter cell (sim/tasks/letter_table.h).
constexpr double kLetterCellWidthM = 0.045;
constexpr double kLetterCellHeightM = 0.055;
constexpr double kLetterStrokeWidthM = 0.01;

// A pen stroke from (x0, y0) to (x1, y1) with square caps (it extends width/2 past each end), as the task
// families draw them.
Stroke Segment(double x0, double y0, double x1, double y1, double width) {
  const double dx = x1 - x0, dy = y1 - y0;
  const double length = std::hypot(dx, dy);
  return {0.5 * (x0 + x1), 0.5 * (y0 + y1), length + width, width, length > 0 ? std::atan2(dy, dx) : 0.0};
}

std::vector<ShapeDefinition> MakeShapes() {
  std::vector<ShapeDefinition> s;
  // Letters: segments in cell units, u, v in [-1, 1] on the centre lines of the outermost strokes.
  constexpr double kHalfU = 0.5 * (kLetterCellWidthM - kLetterStrokeWidthM);
  constexpr double kHalfV = 0.5 * (kLetterCellHeightM - kLetterStrokeWidthM);
  auto letter = [&](std::string label, std::initializer_list<std::array<double, 4>> segments) {
    ShapeDefinition shape{std::move(label), ShapeKind::kLetter, {}};
    for (const auto& g : segments) {
      shape.strokes.push_back(Segment(g[0] * kHalfU, g[1] * kHalfV, g[2] * kHalfU, g[3] * kHalfV, kLetterStrokeWidthM));
    }
    s.push_back(std::move(shape));
  };
  // Kit shapes: segments in millimetres with their width.
  auto kit = [&](std::string label, std::initializer_list<std::array<double, 5>> segments) {
    ShapeDefinition shape{std::move(label), ShapeKind::kKitShape, {}};
    for (const auto& g : segments) {
      shape.strokes.push_back(Segment(g[0] * 1e-3, g[1] * 1e-3, g[2] * 1e-3, g[3] * 1e-3, g[4] * 1e-3));
    }
    s.push_back(std::move(shape));
  };
  letter("B", {{-1, -1, -1, 1}, {-1, 1, 0.6, 1}, {-1, 0, 0.6, 0}, {-1, -1, 0.6, -1}, {1, 0.2, 1, 0.8}, {1, -0.8, 1, -0.2}, {0.6, 1, 1, 0.8}, {1, 0.2, 0.6, 0}, {0.6, 0, 1, -0.2}, {1, -0.8, 0.6, -1}});
  letter("C", {{-1, -1, -1, 1}, {-1, 1, 1, 1}, {-1, -1, 1, -1}, {1, 1, 1, 0.6}, {1, -1, 1, -0.6}});
  letter("E", {{-1, -1, -1, 1}, {-1, 1, 1, 1}, {-1, 0, 0.6, 0}, {-1, -1, 1, -1}});
  letter("H", {{-1, -1, -1, 1}, {1, -1, 1, 1}, {-1, 0, 1, 0}});
  letter("K", {{-1, -1, -1, 1}, {-1, 0, 1, 1}, {-1, 0, 1, -1}});
  letter("O", {{-1, -1, -1, 1}, {1, -1, 1, 1}, {-1, 1, 1, 1}, {-1, -1, 1, -1}});
  letter("F", {{-1, -1, -1, 1}, {-1, 1, 1, 1}, {-1, 0, 0.6, 0}});
  letter("G", {{-1, -1, -1, 1}, {-1, 1, 1, 1}, {-1, -1, 1, -1}, {1, -1, 1, 0}, {0.1, 0, 1, 0}});
  letter("J", {{-0.2, 1, 1, 1}, {0.6, -1, 0.6, 1}, {-1, -1, 0.6, -1}, {-1, -1, -1, -0.4}});
  letter("L", {{-1, -1, -1, 1}, {-1, -1, 1, -1}});
  letter("P", {{-1, -1, -1, 1}, {-1, 1, 1, 1}, {-1, 0, 1, 0}, {1, 0, 1, 1}});
  letter("R", {{-1, -1, -1, 1}, {-1, 1, 1, 1}, {-1, 0, 1, 0}, {1, 0, 1, 1}, {0, 0, 1, -1}});
  letter("T", {{-1, 1, 1, 1}, {0, -1, 0, 1}});
  letter("V", {{-1, 1, 0, -1}, {1, 1, 0, -1}});
  letter("D", {{-1, -1, -1, 1}, {-1, 1, 0.3, 1}, {-1, -1, 0.3, -1}, {0.3, 1, 1, 0.4}, {0.3, -1, 1, -0.4}, {1, -0.4, 1, 0.4}});
  letter("I", {{0, -1, 0, 1}, {-0.7, 1, 0.7, 1}, {-0.7, -1, 0.7, -1}});
  letter("X", {{-1, -1, 1, 1}, {-1, 1, 1, -1}});
  letter("N", {{-1, -1, -1, 1}, {1, -1, 1, 1}, {-1, 1, 1, -1}});
  letter("S", {{-1, 1, 1, 1}, {-1, 0, -1, 1}, {-1, 0, 1, 0}, {1, -1, 1, 0}, {-1, -1, 1, -1}});
  letter("U", {{-1, -1, -1, 1}, {1, -1, 1, 1}, {-1, -1, 1, -1}});
  letter("Z", {{-1, 1, 1, 1}, {1, 1, -1, -1}, {-1, -1, 1, -1}});
  letter("A", {{-1, -1, 0, 1}, {1, -1, 0, 1}, {-0.4, -0.2, 0.4, -0.2}});
  letter("Y", {{-1, 1, 0, 0}, {1, 1, 0, 0}, {0, 0, 0, -1}});
  kit("square", {{0, 0, 0, 0, 50}});
  kit("plus", {{-22.5, 0, 22.5, 0, 15}, {0, -22.5, 0, 22.5, 15}});
  kit("T", {{-22.5, 22.5, 22.5, 22.5, 15}, {0, -22.5, 0, 22.5, 15}});
  kit("L", {{-22.5, -22.5, -22.5, 22.5, 15}, {-22.5, -22.5, 22.5, -22.5, 15}});
  kit("rectangle", {{-17.5, 0, 17.5, 0, 35}});
  kit("H", {{-22.5, -22.5, -22.5, 22.5, 15}, {22.5, -22.5, 22.5, 22.5, 15}, {-22.5, 0, 22.5, 0, 15}});
  kit("ring", {{-24, -24, -24, 24, 12}, {24, -24, 24, 24, 12}, {-24, 24, 24, 24, 12}, {-24, -24, 24, -24, 12}});
  kit("Z", {{-22.5, 22.5, 22.5, 22.5, 15}, {22.5, 22.5, -22.5, -22.5, 15}, {-22.5, -22.5, 22.5, -22.5, 15}});
  kit("E", {{-16.5, -24, -16.5, 24, 12}, {-16.5, 24, 16.5, 24, 12}, {-16.5, 0, 10.5, 0, 12}, {-16.5, -24, 16.5, -24, 12}});
  kit("U", {{-22.5, -22.5, -22.5, 22.5, 15}, {22.5, -22.5, 22.5, 22.5, 15}, {-22.5, -22.5, 22.5, -22.5, 15}});
  kit("triangle", {{-20, -20, 20, -20, 20}, {-10, 0, 10, 0, 20}, {0, 20, 0, 20, 20}});
  kit("X", {{-20, -20, 20, 20, 14}, {-20, 20, 20, -20, 14}});
  kit("stairs", {{-20, -20, 20, -20, 20}, {-20, 0, 0, 0, 20}, {-20, 20, -20, 20, 20}});
  kit("F", {{-16.5, -24, -16.5, 24, 12}, {-16.5, 24, 16.5, 24, 12}, {-16.5, 0, 10.5, 0, 12}});
  return s;
}

}  // namespace

bool ShapeContains(const ShapeDefinition& shape, double x_m, double y_m) {
  for (const Stroke& s : shape.strokes) {
    const double c = std::cos(s.yaw_rad), sn = std::sin(s.yaw_rad);
    const double dx = x_m - s.center_x_m, dy = y_m - s.center_y_m;
    const double lx = c * dx + sn * dy;
    const double ly = -sn * dx + c * dy;
    if (std::abs(lx) <= 0.5 * s.size_x_m && std::abs(ly) <= 0.5 * s.size_y_m) return true;
  }
  return false;
}

const std::vector<ShapeDefinition>& BuiltinShapes() {
  static const std::vector<ShapeDefinition>* const kShapes = new std::vector<ShapeDefinition>(MakeShapes());
  return *kShapes;
}

}  // namespace exs2d::grounding
