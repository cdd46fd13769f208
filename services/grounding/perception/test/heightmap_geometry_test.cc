#include "services/grounding/perception/heightmap_geometry.h"

#include <gtest/gtest.h>

namespace exs2d::grounding {
namespace {

const WorkspaceBounds kRavens{0.25, 0.75, -0.5, 0.5, 0.0, 0.28};

TEST(HeightmapGeometryTest, RavensBoundsGive320By160) {
  const auto g = HeightmapGeometry::Create(kRavens);
  ASSERT_TRUE(g.ok());
  EXPECT_EQ(g->rows(), 320);
  EXPECT_EQ(g->cols(), 160);
}

TEST(HeightmapGeometryTest, PixToXyzMatchesRavensFormula) {
  const auto g = *HeightmapGeometry::Create(kRavens);
  // Ravens: x = 0.25 + v * pix, y = -0.5 + u * pix, z = hmap[u, v].
  const Eigen::Vector3d p = g.RavensPixelToWorld(/*row=*/100, /*col=*/40, 0.02);
  EXPECT_DOUBLE_EQ(p.x(), 0.25 + 40 * 0.003125);
  EXPECT_DOUBLE_EQ(p.y(), -0.5 + 100 * 0.003125);
  EXPECT_DOUBLE_EQ(p.z(), 0.02);
}

TEST(HeightmapGeometryTest, XyzToPixRoundsAndInvertsPixToXyz) {
  const auto g = *HeightmapGeometry::Create(kRavens);
  const cv::Point px = g.WorldToPixel(0.25 + 40.4 * 0.003125, -0.5 + 99.6 * 0.003125);
  EXPECT_EQ(px, cv::Point(40, 100));
  const Eigen::Vector3d back = g.RavensPixelToWorld(px.y, px.x, 0.0);
  EXPECT_EQ(g.WorldToPixel(back.x(), back.y()), px);
}

TEST(HeightmapGeometryTest, BinsFloorWhilePixelCentresSitHalfAPixelIn) {
  const auto g = *HeightmapGeometry::Create(kRavens);
  EXPECT_EQ(g.WorldToBin(0.25 + 40.9 * 0.003125, -0.5 + 99.1 * 0.003125), cv::Point(40, 99));
  const Eigen::Vector3d c = g.PixelCenterToWorld(99, 40, 0.0);
  EXPECT_EQ(g.WorldToBin(c.x(), c.y()), cv::Point(40, 99));
  const cv::Point2d back = g.WorldToPixelCenter(c.x(), c.y());
  EXPECT_NEAR(back.x, 40.0, 1e-9);
  EXPECT_NEAR(back.y, 99.0, 1e-9);
}

TEST(HeightmapGeometryTest, RejectsBadBoundsAndPixelSize) {
  WorkspaceBounds flipped = kRavens;
  std::swap(flipped.x_min_m, flipped.x_max_m);
  EXPECT_EQ(HeightmapGeometry::Create(flipped).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(HeightmapGeometry::Create(kRavens, 0.0).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(HeightmapGeometry::Create(kRavens, 1e-6).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::grounding
