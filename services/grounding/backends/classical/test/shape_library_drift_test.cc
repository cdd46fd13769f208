// The classical backend's stroke tables are copies of the simulated families' (sim/tasks);
// this test fails when the two drift apart: same labels, and the same footprint point for point.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "sim/tasks/kit_shape_table.h"
#include "sim/tasks/letter_table.h"
#include "services/grounding/backends/classical/shape_library.h"

namespace exs2d::grounding {
namespace {

namespace tasks = ::exs2d::sim::tasks;

bool TasksContains(const std::vector<tasks::Stroke>& strokes, double x, double y) {
  for (const tasks::Stroke& s : strokes) {
    const double dx = x - s.center_m.x(), dy = y - s.center_m.y();
    const double c = std::cos(s.yaw_rad), sn = std::sin(s.yaw_rad);
    if (std::abs(c * dx + sn * dy) <= 0.5 * s.length_m && std::abs(-sn * dx + c * dy) <= 0.5 * s.width_m) return true;
  }
  return false;
}

const ShapeDefinition* Ours(const std::string& label, ShapeKind kind) {
  for (const ShapeDefinition& s : BuiltinShapes()) {
    if (s.label == label && s.kind == kind) return &s;
  }
  return nullptr;
}

// Footprints agree on a 0.7 mm grid, away from stroke edges (1e-4 m) where rounding may differ.
void ExpectSameFootprint(const std::string& label, const ShapeDefinition& ours,
                         const std::vector<tasks::Stroke>& theirs) {
  int mismatches = 0;
  for (double x = -0.04; x <= 0.04; x += 0.0007) {
    for (double y = -0.04; y <= 0.04; y += 0.0007) {
      const bool a = ShapeContains(ours, x, y);
      if (a != TasksContains(theirs, x, y) && a == ShapeContains(ours, x + 1e-4, y + 1e-4) &&
          a == ShapeContains(ours, x - 1e-4, y - 1e-4)) {
        ++mismatches;
      }
    }
  }
  EXPECT_EQ(mismatches, 0) << label;
}

TEST(ShapeLibraryDriftTest, LettersMatchTheSymmetricLettersFamily) {
  int letters = 0;
  for (const ShapeDefinition& s : BuiltinShapes()) letters += s.kind == ShapeKind::kLetter;
  EXPECT_EQ(letters, static_cast<int>(tasks::Letters().size()));
  for (const tasks::LetterSpec& spec : tasks::Letters()) {
    const ShapeDefinition* ours = Ours(spec.label, ShapeKind::kLetter);
    ASSERT_NE(ours, nullptr) << spec.label;
    ExpectSameFootprint(spec.label, *ours, spec.strokes);
  }
}

TEST(ShapeLibraryDriftTest, KitShapesMatchTheAssembleKitFamily) {
  int shapes = 0;
  for (const ShapeDefinition& s : BuiltinShapes()) shapes += s.kind == ShapeKind::kKitShape;
  EXPECT_EQ(shapes, static_cast<int>(tasks::KitShapes().size()));
  for (const tasks::KitShapeSpec& spec : tasks::KitShapes()) {
    const ShapeDefinition* ours = Ours(spec.label, ShapeKind::kKitShape);
    ASSERT_NE(ours, nullptr) << spec.label;
    ExpectSameFootprint(spec.label, *ours, spec.strokes);
  }
}

}  // namespace
}  // namespace exs2d::grounding
