#include "services/grounding/backends/classical/shape_region.h"

#include <gtest/gtest.h>

namespace exs2d::grounding {
namespace {

// The template renderer switched from ShapeContains to ShapeRegion; the parse (and so every grounding result)
// stays the same only if the two agree on every point, edges included.
TEST(ShapeRegionTest, AgreesWithShapeContainsOnEveryBuiltinShape) {
  ShapeDefinition rotated;
  rotated.label = "rotated strokes";
  rotated.strokes = {{0.003, -0.002, 0.03, 0.01, 0.7}, {-0.01, 0.01, 0.02, 0.008, -2.1}};
  std::vector<ShapeDefinition> shapes = BuiltinShapes();
  shapes.push_back(rotated);
  for (const ShapeDefinition& shape : shapes) {
    const ShapeRegion region(shape);
    int inside = 0;
    // 0.25 mm steps over the whole footprint, plus points exactly on stroke edges.
    for (double x = -0.04; x <= 0.04; x += 0.00025) {
      for (double y = -0.04; y <= 0.04; y += 0.00025) {
        ASSERT_EQ(region.Contains(x, y), ShapeContains(shape, x, y))
            << shape.label << " at " << x << ", " << y;
        inside += region.Contains(x, y) ? 1 : 0;
      }
    }
    for (const Stroke& s : shape.strokes) {
      for (double sign : {-1.0, 1.0}) {
        const double x = s.center_x_m + sign * 0.5 * s.size_x_m, y = s.center_y_m + sign * 0.5 * s.size_y_m;
        EXPECT_EQ(region.Contains(x, y), ShapeContains(shape, x, y)) << shape.label;
      }
    }
    EXPECT_GT(inside, 0) << shape.label;
  }
}

}  // namespace
}  // namespace exs2d::grounding
