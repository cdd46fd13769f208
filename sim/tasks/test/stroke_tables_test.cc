// Checks the declared symmetries of the letter and kit-shape stroke tables by rasterising the strokes, and
// the splits and sizes the families rely on.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>

#include "sim/tasks/kit_shape_table.h"
#include "sim/tasks/letter_table.h"
#include "sim/tasks/object_factory.h"
#include "sim/tasks/stroke_geometry.h"

namespace exs2d::sim::tasks {
namespace {

constexpr double kSymmetricIoU = 0.99;
constexpr double kAsymmetricIoU = 0.92;

TEST(LetterTableTest, DeclaredHorizontalAxisSymmetryMatchesTheMirroredStrokes) {
  for (const LetterSpec& letter : Letters()) {
    const double iou = RasterIoU(letter.strokes, MirrorTopBottom(letter.strokes));
    if (letter.horizontal_axis_symmetric) {
      EXPECT_GE(iou, kSymmetricIoU) << letter.label << " is declared top-bottom symmetric";
    } else {
      EXPECT_LE(iou, kAsymmetricIoU) << letter.label << " is declared without a horizontal axis";
    }
  }
}

TEST(LetterTableTest, TheSymmetricSetIsExactlyTheTextbookList) {
  std::set<std::string> symmetric;
  for (const LetterSpec& letter : Letters()) {
    if (letter.horizontal_axis_symmetric) symmetric.insert(letter.label);
  }
  EXPECT_THAT(symmetric, ::testing::ElementsAre("B", "C", "D", "E", "H", "I", "K", "O", "X"));
}

TEST(LetterTableTest, VerticalAxisLettersAreNotMistakenForHorizontalOnes) {
  // A, T, U, V, Y mirror left-right but not top-bottom: the distractors that separate the two notions.
  for (const char* label : {"A", "T", "U", "V", "Y"}) {
    const LetterSpec* letter = FindLetter(label);
    ASSERT_NE(letter, nullptr) << label;
    EXPECT_GE(RasterIoU(letter->strokes, MirrorLeftRight(letter->strokes)), kSymmetricIoU) << label;
    EXPECT_FALSE(letter->horizontal_axis_symmetric) << label;
  }
}

TEST(LetterTableTest, SplitsAreDisjointAndEachHoldsBothKinds) {
  std::set<std::string> train;
  std::set<std::string> eval;
  int kinds[2][2] = {{0, 0}, {0, 0}};
  for (const LetterSpec& letter : Letters()) {
    (letter.split == Split::kTrain ? train : eval).insert(letter.label);
    ++kinds[letter.split == Split::kTrain ? 0 : 1][letter.horizontal_axis_symmetric ? 1 : 0];
  }
  for (const std::string& label : train) EXPECT_EQ(eval.count(label), 0u) << label;
  EXPECT_EQ(train.size() + eval.size(), Letters().size()) << "duplicate labels";
  for (const auto& split : kinds) {
    EXPECT_GE(split[1], 3) << "symmetric letters per split";
    EXPECT_GE(split[0], 6) << "asymmetric letters per split";
  }
}

TEST(LetterTableTest, LettersFitTheirCellAtAnyYaw) {
  // The zone's ground-truth cells are 0.075 m: a letter must fit a 0.0375 m radius around its origin.
  for (const LetterSpec& letter : Letters()) {
    for (const Stroke& stroke : letter.strokes) {
      for (const Eigen::Vector2d& corner : StrokeCorners(stroke)) {
        EXPECT_LT(corner.norm(), 0.0375) << letter.label;
      }
    }
  }
}

TEST(KitShapeTableTest, DeclaredRotationalSymmetryMatchesTheRotatedStrokes) {
  for (const KitShapeSpec& shape : KitShapes()) {
    if (shape.yaw_symmetry_rad < 2.0 * M_PI - 1e-9) {
      EXPECT_GE(RasterIoU(shape.strokes, Rotate(shape.strokes, shape.yaw_symmetry_rad)), kSymmetricIoU)
          << shape.label;
    }
    // The period is the smallest: half of it (or a half-turn for asymmetric shapes) changes the shape.
    const double smaller = shape.yaw_symmetry_rad >= 2.0 * M_PI - 1e-9 ? M_PI : 0.5 * shape.yaw_symmetry_rad;
    EXPECT_LE(RasterIoU(shape.strokes, Rotate(shape.strokes, smaller)), kAsymmetricIoU) << shape.label;
  }
}

TEST(KitShapeTableTest, SquareAndRectangleHaveTheirTextbookSymmetry) {
  EXPECT_DOUBLE_EQ(FindKitShape("square")->yaw_symmetry_rad, M_PI / 2.0);
  EXPECT_DOUBLE_EQ(FindKitShape("rectangle")->yaw_symmetry_rad, M_PI);
  EXPECT_DOUBLE_EQ(FindKitShape("L")->yaw_symmetry_rad, 2.0 * M_PI);
  EXPECT_EQ(FindKitShape("no-such-shape"), nullptr);
}

TEST(KitShapeTableTest, SplitsAreDisjointAndShapesFitAHole) {
  std::set<std::string> train;
  std::set<std::string> eval;
  for (const KitShapeSpec& shape : KitShapes()) {
    (shape.split == Split::kTrain ? train : eval).insert(shape.label);
    const auto [low, high] = StrokesBounds(shape.strokes);
    EXPECT_LE((high - low).maxCoeff(), 0.0701) << shape.label;
    // Holes are 0.09 m apart: a hole marking at any yaw stays within 0.045 m of its centre.
    for (const Stroke& stroke : shape.strokes) {
      for (const Eigen::Vector2d& corner : StrokeCorners(stroke))
        EXPECT_LT(corner.norm() + std::sqrt(2.0) * kKitHoleInflateM, 0.045) << shape.label;
    }
  }
  for (const std::string& label : train) EXPECT_EQ(eval.count(label), 0u) << label;
  EXPECT_GE(train.size(), 5u);
  EXPECT_GE(eval.size(), 5u);
}

TEST(StrokeGeometryTest, GraspPointLiesOnMaterialEvenForHollowShapes) {
  for (const char* label : {"O", "C", "U", "V", "X"}) {
    const LetterSpec* letter = FindLetter(label);
    ASSERT_NE(letter, nullptr);
    EXPECT_TRUE(StrokesContain(letter->strokes, StrokeGraspPoint(letter->strokes))) << label;
  }
  for (const KitShapeSpec& shape : KitShapes()) {
    EXPECT_TRUE(StrokesContain(shape.strokes, StrokeGraspPoint(shape.strokes))) << shape.label;
  }
}

TEST(StrokeGeometryTest, SegmentHasSquareCaps) {
  const Stroke stroke = Segment(0, 0, 0.03, 0, 0.01);
  EXPECT_DOUBLE_EQ(stroke.length_m, 0.04);
  EXPECT_TRUE(StrokesContain({stroke}, Eigen::Vector2d(-0.0049, 0.0)));
  EXPECT_FALSE(StrokesContain({stroke}, Eigen::Vector2d(-0.0051, 0.0)));
}

}  // namespace
}  // namespace exs2d::sim::tasks
