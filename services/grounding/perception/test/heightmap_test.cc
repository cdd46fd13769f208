#include "services/grounding/perception/heightmap.h"

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "services/grounding/test/synthetic_scene.h"

namespace exs2d::grounding {
namespace {

using ::testing::HasSubstr;
using testing::DefaultCellWorkspace;
using testing::SyntheticScene;

HeightmapGeometry CellGeometry() { return *HeightmapGeometry::Create(DefaultCellWorkspace()); }

TEST(HeightmapTest, CellGridIs112By288) {
  const HeightmapGeometry g = CellGeometry();
  EXPECT_EQ(g.cols(), 112);
  EXPECT_EQ(g.rows(), 288);
}

TEST(HeightmapTest, BlockTopAppearsAtItsWorldPositionWithItsColour) {
  SyntheticScene scene;
  scene.AddBlock("red", 0.30, 0.10, 0.0);
  const auto map = ComputeHeightmap(scene.Render(), CellGeometry());
  ASSERT_TRUE(map.ok()) << map.status();
  const cv::Point center = map->geometry.WorldToBin(0.30, 0.10);
  EXPECT_NEAR(map->height.at<float>(center), 0.04f, 1e-4);
  EXPECT_EQ(map->color.at<cv::Vec3b>(center), cv::Vec3b(255, 87, 89));
  // 2 cm away from the block's edge the table shows.
  const cv::Point table = map->geometry.WorldToBin(0.30, 0.16);
  EXPECT_NEAR(map->height.at<float>(table), 0.0f, 1e-4);
  EXPECT_EQ(map->valid.at<uint8_t>(table), 255);
  // The block covers 0.04 / 0.003125 = 12.8 bins per side.
  const int block_cells = cv::countNonZero(map->height > 0.035f);
  EXPECT_GE(block_cells, 12 * 12);
  EXPECT_LE(block_cells, 14 * 14);
}

TEST(HeightmapTest, HeightIsMaxOverPointsSoStacksShowTheirTop) {
  SyntheticScene scene;
  scene.AddBlock("blue", 0.30, -0.10, 0.0).AddBlock("green", 0.30, -0.10, 0.0, 0.04);
  const auto map = ComputeHeightmap(scene.Render(), CellGeometry());
  ASSERT_TRUE(map.ok());
  const cv::Point c = map->geometry.WorldToBin(0.30, -0.10);
  EXPECT_NEAR(map->height.at<float>(c), 0.08f, 1e-4);
  EXPECT_EQ(map->color.at<cv::Vec3b>(c), cv::Vec3b(89, 169, 79));
}

TEST(HeightmapTest, DroppedDepthPixelsAreSkippedNotMisplaced) {
  SyntheticScene scene;
  scene.AddBlock("red", 0.30, 0.10, 0.0);
  testing::RenderOptions options;
  options.dropped_depth_fraction = 0.3;
  options.seed = 7;
  Observation obs = scene.Render(options);
  const auto map = ComputeHeightmap(obs, CellGeometry());
  ASSERT_TRUE(map.ok());
  // Every valid cell still reads either the table or the block top: nothing lands at a bogus height.
  cv::Mat bogus = (map->height > 0.001f) & (map->height < 0.039f);
  EXPECT_LT(cv::countNonZero(bogus), 40);  // Only block edges (side faces).
  EXPECT_GT(cv::countNonZero(map->valid), 0.85 * 112 * 288);
}

TEST(HeightmapTest, OcclusionShadowIsMarkedUnseen) {
  SyntheticScene scene;
  // A tall stack near the image edge hides the table behind it from the single camera.
  for (int level = 0; level < 5; ++level) scene.AddBlock("yellow", 0.46, 0.40, 0.0, 0.04 * level);
  const auto map = ComputeHeightmap(scene.Render(), CellGeometry());
  ASSERT_TRUE(map.ok());
  EXPECT_GT(cv::countNonZero(map->valid == 0), 10);
}

TEST(HeightmapTest, RejectsMismatchedImageSizes) {
  SyntheticScene scene;
  Observation obs = scene.Render();
  obs.depth_m = cv::Mat(240, 320, CV_32FC1, cv::Scalar(0.9f));
  const auto map = ComputeHeightmap(obs, CellGeometry());
  EXPECT_EQ(map.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(map.status().message(), HasSubstr("observation.depth"));
}

TEST(HeightmapTest, CropKeepsPixelsAndShiftsBounds) {
  SyntheticScene scene;
  scene.AddBlock("red", 0.30, 0.10, 0.0);
  const auto map = ComputeHeightmap(scene.Render(), CellGeometry());
  ASSERT_TRUE(map.ok());
  const cv::Rect box(10, 20, 30, 40);
  const auto crop = CropHeightmap(*map, box);
  ASSERT_TRUE(crop.ok()) << crop.status();
  EXPECT_EQ(crop->geometry.cols(), 30);
  EXPECT_EQ(crop->geometry.rows(), 40);
  EXPECT_NEAR(crop->geometry.bounds().x_min_m, 0.14 + 10 * 0.003125, 1e-9);
  EXPECT_EQ(cv::countNonZero(crop->height != (*map).height(box)), 0);
  EXPECT_EQ(CropHeightmap(*map, cv::Rect(100, 0, 30, 10)).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::grounding
