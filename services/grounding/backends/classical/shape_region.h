// ShapeContains for many points of one shape: each stroke's rotation (cos, sin) is computed once instead of
// at every point. Template rendering tests 4 sub-samples of every pixel of a 44x44 patch against every
// stroke, for every rotation tried, so the per-point sin/cos was most of a letter or kit scene's parse.
//
// Contains(x, y) == ShapeContains(shape, x, y) bit for bit: the same operations on the same doubles, in the
// same order (test/shape_region_test.cc checks it on a dense grid of every built-in shape).
//
// Units: meters in the shape's own frame. Thread-safety: immutable after construction.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_SHAPE_REGION_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_SHAPE_REGION_H_

#include <cmath>
#include <vector>

#include "services/grounding/backends/classical/shape_library.h"

namespace exs2d::grounding {

class ShapeRegion final {
 public:
  explicit ShapeRegion(const ShapeDefinition& shape);

  bool Contains(double x_m, double y_m) const {
    for (const Box& b : boxes_) {
      const double dx = x_m - b.center_x_m, dy = y_m - b.center_y_m;
      const double lx = b.cos_yaw * dx + b.sin_yaw * dy;
      const double ly = -b.sin_yaw * dx + b.cos_yaw * dy;
      if (std::abs(lx) <= b.half_x_m && std::abs(ly) <= b.half_y_m) return true;
    }
    return false;
  }

 private:
  struct Box {
    double center_x_m;
    double center_y_m;
    double cos_yaw;
    double sin_yaw;
    double half_x_m;  // 0.5 * size_x_m, as ShapeContains computes it.
    double half_y_m;
  };
  std::vector<Box> boxes_;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_SHAPE_REGION_H_
