#include "services/grounding/perception/model_input_adapter.h"

#include <gtest/gtest.h>

#include "services/grounding/test/synthetic_scene.h"

namespace exs2d::grounding {
namespace {

using testing::DefaultCellWorkspace;
using testing::SyntheticScene;

TEST(ModelInputAdapterTest, CellWorkspaceIsPaddedInto320By160AtTheSameScale) {
  const auto cell = *HeightmapGeometry::Create(DefaultCellWorkspace());
  const auto adapter = ModelInputAdapter::Create(cell);
  ASSERT_TRUE(adapter.ok()) << adapter.status();
  SyntheticScene scene;
  scene.AddBlock("red", 0.30, 0.10, 0.0);
  const auto map = *ComputeHeightmap(scene.Render(), cell);
  const auto input = adapter->ToModelInput(map);
  ASSERT_TRUE(input.ok());
  EXPECT_EQ(input->rows, 320);
  EXPECT_EQ(input->cols, 160);
  EXPECT_EQ(input->channels(), 6);
  // The model pixel over the block centre carries its colour and height three times.
  const Eigen::Vector3d c = adapter->model_geometry().PixelCenterToWorld(0, 0, 0);
  (void)c;
  const cv::Point m = adapter->model_geometry().WorldToBin(0.30, 0.10);
  const float* px = input->ptr<float>(m.y) + 6 * m.x;
  EXPECT_FLOAT_EQ(px[0], 255.0f);
  EXPECT_FLOAT_EQ(px[1], 87.0f);
  EXPECT_NEAR(px[3], 0.04f, 1e-4);
  EXPECT_FLOAT_EQ(px[3], px[5]);
  // Outside the cell workspace (x < 0.14) the model input is zero padding.
  const cv::Point outside = adapter->model_geometry().WorldToBin(0.10, 0.0);
  ASSERT_TRUE(adapter->model_geometry().Contains(outside));
  EXPECT_FLOAT_EQ(input->ptr<float>(outside.y)[6 * outside.x + 3], 0.0f);
  EXPECT_FLOAT_EQ(input->ptr<float>(outside.y)[6 * outside.x + 0], 0.0f);
}

TEST(ModelInputAdapterTest, ModelPixelsMapBackToTheSameWorldPoint) {
  const auto cell = *HeightmapGeometry::Create(DefaultCellWorkspace());
  const auto adapter = *ModelInputAdapter::Create(cell);
  cv::Mat cell_mask(cell.size(), CV_8UC1, cv::Scalar(0));
  const cv::Point block = cell.WorldToBin(0.30, 0.10);
  cell_mask.at<uint8_t>(block) = 255;
  const cv::Mat model_mask = *adapter.CellToModel(cell_mask);
  ASSERT_EQ(cv::countNonZero(model_mask), 1);
  cv::Point found;
  cv::minMaxLoc(model_mask, nullptr, nullptr, nullptr, &found);
  const Eigen::Vector3d w = adapter.model_geometry().PixelCenterToWorld(found.y, found.x, 0);
  EXPECT_EQ(cell.WorldToBin(w.x(), w.y()), block);
  const cv::Mat round_trip = *adapter.ModelToCell(model_mask);
  EXPECT_EQ(round_trip.at<uint8_t>(block), 255);
  EXPECT_EQ(cv::countNonZero(round_trip), 1);
}

TEST(ModelInputAdapterTest, CoarserModelPixelsResample) {
  const auto cell = *HeightmapGeometry::Create(DefaultCellWorkspace());
  ModelInputSpec spec;
  spec.rows = 64;
  spec.cols = 32;
  spec.pixel_size_m = 0.9 / 64;
  const auto adapter = ModelInputAdapter::Create(cell, spec);
  ASSERT_TRUE(adapter.ok());
  EXPECT_NEAR(adapter->model_geometry().bounds().y_min_m, -0.45, 1e-9);
  cv::Mat ones(cell.size(), CV_8UC1, cv::Scalar(1));
  const cv::Mat model = *adapter->CellToModel(ones);
  // x spans 32 * 0.0140625 = 0.45 m centred on 0.315 while the cell spans 0.35 m: some columns are padding.
  EXPECT_GT(cv::countNonZero(model), 0);
  EXPECT_LT(cv::countNonZero(model), 64 * 32);
}

TEST(ModelInputAdapterTest, RejectsWrongSizes) {
  const auto cell = *HeightmapGeometry::Create(DefaultCellWorkspace());
  ModelInputSpec bad;
  bad.rows = 0;
  EXPECT_EQ(ModelInputAdapter::Create(cell, bad).status().code(), absl::StatusCode::kInvalidArgument);
  const auto adapter = *ModelInputAdapter::Create(cell);
  EXPECT_EQ(adapter.CellToModel(cv::Mat(10, 10, CV_8UC1)).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::grounding
