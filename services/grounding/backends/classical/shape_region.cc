#include "services/grounding/backends/classical/shape_region.h"

#include <cmath>

namespace exs2d::grounding {

ShapeRegion::ShapeRegion(const ShapeDefinition& shape) {
  boxes_.reserve(shape.strokes.size());
  for (const Stroke& s : shape.strokes) {
    boxes_.push_back({s.center_x_m, s.center_y_m, std::cos(s.yaw_rad), std::sin(s.yaw_rad), 0.5 * s.size_x_m,
                      0.5 * s.size_y_m});
  }
}

}  // namespace exs2d::grounding
