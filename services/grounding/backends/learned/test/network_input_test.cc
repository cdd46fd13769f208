// The learned agent's input tensors: layout and padding, the crop rotation convention (a crop turned by θ
// shows its content turned by +θ about world z), and the SE(2) augmentation moving labels with the scene.
#include "services/grounding/backends/learned/network_input.h"

#include <cmath>

#include <gtest/gtest.h>

namespace exs2d::grounding::learned {
namespace {

Heightmap FlatHeightmap(int rows, int cols) {
  const double pixel = 0.01;
  Heightmap map{*HeightmapGeometry::Create(WorkspaceBounds{0.0, cols * pixel, 0.0, rows * pixel, 0.0, 0.3}, pixel),
                cv::Mat(), cv::Mat(), cv::Mat()};
  map.height = cv::Mat(rows, cols, CV_32F, cv::Scalar(0.0f));
  map.color = cv::Mat(rows, cols, CV_8UC3, cv::Scalar(64, 64, 64));
  map.valid = cv::Mat(rows, cols, CV_8UC1, cv::Scalar(255));
  return map;
}

TEST(NetworkInputTest, StackIsPaddedToAMultipleOfSixteenWithRawChannels) {
  Heightmap map = FlatHeightmap(37, 21);
  map.height.at<float>(5, 7) = 0.04f;
  map.color.at<cv::Vec3b>(5, 7) = cv::Vec3b(255, 0, 0);
  cv::Mat pick(37, 21, CV_8UC1, cv::Scalar(0));
  pick.at<uint8_t>(5, 7) = 255;
  absl::StatusOr<SceneStack> stack = MakeSceneStack(map, pick, cv::Mat());
  ASSERT_TRUE(stack.ok()) << stack.status();
  EXPECT_EQ(stack->full.sizes(), (std::vector<int64_t>{6, 48, 32}));
  EXPECT_EQ(stack->rows, 37);
  EXPECT_EQ(stack->cols, 21);
  EXPECT_FLOAT_EQ(stack->full[0][5][7].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(stack->full[1][5][7].item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(stack->full[3][5][7].item<float>(), 0.04f);
  EXPECT_FLOAT_EQ(stack->full[4][5][7].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(stack->full[4][5][8].item<float>(), 0.0f);
  // No target mask: the whole grid, and nothing in the padding.
  EXPECT_FLOAT_EQ(stack->full[5][36][20].item<float>(), 1.0f);
  EXPECT_FLOAT_EQ(stack->full[5][40][20].item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(stack->full[3][40][25].item<float>(), 0.0f);
}

TEST(NetworkInputTest, MasksOfAnotherSizeAreRefusedNamingTheMask) {
  Heightmap map = FlatHeightmap(32, 16);
  absl::StatusOr<SceneStack> stack = MakeSceneStack(map, cv::Mat(), cv::Mat(10, 10, CV_8UC1, cv::Scalar(255)));
  ASSERT_FALSE(stack.ok());
  EXPECT_EQ(stack.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(stack.status().message().find("target_mask"), std::string::npos);
}

TEST(NetworkInputTest, StreamInputsHaveTheDocumentedChannels) {
  torch::Tensor full = torch::rand({2, 6, 64, 32});
  EXPECT_EQ(PickInput(full).sizes(), (std::vector<int64_t>{2, 5, 32, 16}));
  torch::Tensor place = PlaceInput(full, torch::tensor({3.0f, 4.0f, 10.0f, 2.0f}).view({2, 2}));
  EXPECT_EQ(place.sizes(), (std::vector<int64_t>{2, 7, 32, 16}));
  // The Gaussian peaks at the given pick cell.
  EXPECT_FLOAT_EQ(place[0][6][3][4].item<float>(), 1.0f);
  EXPECT_LT(place[0][6][3][6].item<float>(), 0.2f);
  EXPECT_FLOAT_EQ(place[1][6][10][2].item<float>(), 1.0f);
}

// A marker 8 px along +x (columns) of the pick: turned by +90° it must appear 8 px along +y (rows).
TEST(NetworkInputTest, ObjectCropTurnedByNinetyDegreesMovesPlusXToPlusY) {
  torch::Tensor full = torch::zeros({1, 6, 64, 64});
  full[0][3][30][40] = 1.0f;  // Height marker at row 30, col 40; pick at (30, 32).
  torch::Tensor crops = ObjectCrops(full, torch::tensor({30.0f, 32.0f}).view({1, 2}), 32, 4);
  ASSERT_EQ(crops.sizes(), (std::vector<int64_t>{4, 5, 32, 32}));
  auto peak = [&](int k) {
    torch::Tensor height = crops[k][3];
    const int64_t index = height.reshape({-1}).argmax().item<int64_t>();
    return std::make_pair(index / 32, index % 32);  // (row, col)
  };
  // The pick pixel's centre lands on the crop centre (the corner of crop pixels 15 and 16), so the marker's
  // centre, 8 px further along +x, is the centre of crop pixel 23.
  EXPECT_EQ(peak(0), std::make_pair(int64_t{15}, int64_t{23}));
  EXPECT_EQ(peak(1), std::make_pair(int64_t{23}, int64_t{15}));  // +90°: +x → +y.
  EXPECT_EQ(peak(2), std::make_pair(int64_t{15}, int64_t{7}));
  EXPECT_EQ(peak(3), std::make_pair(int64_t{7}, int64_t{15}));
}

TEST(NetworkInputTest, TransformMovesLabelsWithTheScene) {
  torch::Tensor full = torch::zeros({1, 6, 64, 48});
  full[0][3][20][10] = 1.0f;
  full[0][4][20][10] = 1.0f;
  torch::Tensor point = torch::tensor({20.0f, 10.0f}).view({1, 2});
  torch::Tensor moved = TransformStack(full, 0.3, 4.0, -3.0, {&point});
  const int64_t index = moved[0][3].reshape({-1}).argmax().item<int64_t>();
  EXPECT_NEAR(static_cast<double>(index / 48), point[0][0].item<double>(), 1.0);
  EXPECT_NEAR(static_cast<double>(index % 48), point[0][1].item<double>(), 1.0);
  // Masks stay binary.
  torch::Tensor mask = moved[0][4];
  EXPECT_TRUE(((mask == 0) | (mask == 1)).all().item<bool>());
}

}  // namespace
}  // namespace exs2d::grounding::learned
