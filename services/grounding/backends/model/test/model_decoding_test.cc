// Post-processing of the model backend against hand-computed answers: OWL-ViT's class head and box mapping,
// masked argmax over pixels and rotations, Ravens' rotation decoding, and model pixel → world through the
// model-input adapter. A scripted runtime returns known tensors.
#include <cmath>
#include <functional>
#include <memory>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "services/grounding/backends/model/cliport_affordance.h"
#include "services/grounding/backends/model/owlvit_detector.h"
#include "services/grounding/backends/model/query_embeddings.h"
#include "services/grounding/perception/model_input_adapter.h"

namespace exs2d::grounding {
namespace {

class ScriptedRuntime final : public InferenceRuntime {
 public:
  using Script = std::function<std::vector<Tensor>(absl::string_view role, const std::vector<Tensor>& inputs)>;
  explicit ScriptedRuntime(Script script) : script_(std::move(script)) {}
  absl::string_view runtime_name() const override { return "scripted"; }
  absl::StatusOr<std::vector<Tensor>> Infer(absl::string_view role, const std::vector<Tensor>& inputs,
                                            const std::vector<std::string>&, absl::Time) const override {
    return script_(role, inputs);
  }

 private:
  Script script_;
};

Tensor Make(const std::string& name, std::vector<int64_t> shape, std::vector<float> values) {
  Tensor t;
  t.name = name;
  t.shape = std::move(shape);
  t.values = std::move(values);
  return t;
}

TEST(OwlVitDetectorTest, ClassHeadScoresAndBoxesMapToTheGrid) {
  // Two patches, D = 2: patch 0 embeds (3, 0), patch 1 (0, 2). Query "red block" embeds (0, 1).
  // logit_1 = (1 + 0) * 10 -> sigmoid 0.99995; logit_0 = 0 -> 0.5 (< 0.6 threshold).
  auto embeddings = QueryEmbeddings::FromJson(R"({"dim": 2, "queries": {"Red  Block": [0, 5]}})", "test");
  ASSERT_TRUE(embeddings.ok()) << embeddings.status();
  ScriptedRuntime runtime([](absl::string_view, const std::vector<Tensor>& inputs) {
    EXPECT_EQ(inputs[0].shape, (std::vector<int64_t>{1, 3, 64, 64}));
    return std::vector<Tensor>{Make("image_class_embeds", {1, 2, 2}, {3, 0, 0, 2}),
                               Make("logit_shift", {1, 2, 1}, {0, 0}), Make("logit_scale", {1, 2, 1}, {10, 10}),
                               Make("pred_boxes", {1, 2, 4}, {0.1f, 0.1f, 0.1f, 0.1f, 0.25f, 0.5f, 0.2f, 0.2f})};
  });
  const OwlVitDetector detector(&runtime, embeddings->get(), 64, 0.6, 0.3);
  // Grid 50 columns x 100 rows: padded to a 100-px square. Patch 1's box: centre (25, 50), 20 px wide.
  const cv::Mat colormap(100, 50, CV_8UC3, cv::Scalar(10, 20, 30));
  auto result = detector.Detect(colormap, {"red block"}, absl::InfiniteFuture());
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(result->detections.size(), 1u);
  EXPECT_EQ(result->detections[0].box_px, cv::Rect(15, 40, 20, 20));
  EXPECT_NEAR(result->detections[0].score, 1.0 / (1.0 + std::exp(-10.0)), 1e-9);
  EXPECT_NEAR(result->best_scores[0], result->detections[0].score, 1e-12);

  auto unknown = detector.Detect(colormap, {"purple bowl"}, absl::InfiniteFuture());
  EXPECT_EQ(unknown.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(unknown.status().message(), ::testing::HasSubstr("purple bowl"));
}

TEST(OwlVitDetectorTest, AWrongOutputShapeIsInternal) {
  auto embeddings = QueryEmbeddings::FromJson(R"({"dim": 2, "queries": {"red block": [0, 1]}})", "test");
  ASSERT_TRUE(embeddings.ok());
  ScriptedRuntime runtime([](absl::string_view, const std::vector<Tensor>&) {
    return std::vector<Tensor>{Make("image_class_embeds", {1, 2, 3}, std::vector<float>(6, 1.0f)),
                               Make("logit_shift", {1, 2, 1}, {0, 0}), Make("logit_scale", {1, 2, 1}, {1, 1}),
                               Make("pred_boxes", {1, 2, 4}, std::vector<float>(8, 0.5f))};
  });
  const OwlVitDetector detector(&runtime, embeddings->get(), 64, 0.5, 0.3);
  auto result = detector.Detect(cv::Mat(10, 10, CV_8UC3, cv::Scalar(0)), {"red block"}, absl::InfiniteFuture());
  EXPECT_EQ(result.status().code(), absl::StatusCode::kInternal);
  EXPECT_THAT(result.status().message(), ::testing::HasSubstr("image_class_embeds"));
}

TEST(CliportDecodingTest, RotationBinsFollowRavens) {
  EXPECT_NEAR(CliportAffordance::RotationDelta(0, 36), 0.0, 1e-12);
  EXPECT_NEAR(CliportAffordance::RotationDelta(3, 36), -M_PI / 6, 1e-12);
  EXPECT_NEAR(CliportAffordance::RotationDelta(18, 36), M_PI, 1e-12);  // Wrapped into (-pi, pi].
  EXPECT_NEAR(CliportAffordance::RotationDelta(27, 36), M_PI / 2, 1e-12);
}

TEST(CliportDecodingTest, MaskedArgMaxIgnoresPixelsOutsideTheMask) {
  cv::Mat map(4, 5, CV_32F, cv::Scalar(0));
  map.at<float>(0, 0) = 9.0f;
  map.at<float>(2, 3) = 4.0f;
  map.at<float>(3, 1) = 4.0f;
  cv::Mat mask(4, 5, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(1, 1, 4, 3)).setTo(255);
  float value = 0.0f;
  // Tied with (1, 3); the mask centroid is (2.5, 2).
  EXPECT_EQ(CliportAffordance::MaskedArgMax(map, mask, &value), cv::Point(3, 2));
  EXPECT_FLOAT_EQ(value, 4.0f);
  EXPECT_EQ(CliportAffordance::MaskedArgMax(map, cv::Mat(4, 5, CV_8UC1, cv::Scalar(0)), nullptr), cv::Point(-1, -1));
}

TEST(CliportDecodingTest, PlaceTakesTheArgmaxOverPixelsAndRotations) {
  // R = 4. Bin 1 peaks outside the mask (9 at row 10, col 10); bin 2 peaks inside (5 at row 100, col 50).
  ScriptedRuntime runtime([](absl::string_view role, const std::vector<Tensor>& inputs) {
    EXPECT_EQ(role, "place");
    EXPECT_EQ(inputs[1].name, "pick_px");
    EXPECT_EQ(inputs[1].values, (std::vector<float>{7.0f, 3.0f}));  // (row, col).
    Tensor t = Make("place_logits", {1, 4, 320, 160}, std::vector<float>(4 * 320 * 160, 0.0f));
    t.values[1 * 320 * 160 + 10 * 160 + 10] = 9.0f;
    t.values[2 * 320 * 160 + 100 * 160 + 50] = 5.0f;
    return std::vector<Tensor>{t};
  });
  const CliportAffordance affordance(&runtime, 4);
  cv::Mat mask(320, 160, CV_8UC1, cv::Scalar(0));
  mask(cv::Rect(40, 90, 20, 20)).setTo(255);
  Tensor rgbd = Make("rgbd", {1, 6, 320, 160}, std::vector<float>(6 * 320 * 160, 0.0f));
  auto place = affordance.Place(rgbd, cv::Point(3, 7), mask, absl::InfiniteFuture());
  ASSERT_TRUE(place.ok()) << place.status();
  EXPECT_EQ(place->rotation, 2);
  EXPECT_EQ(place->model_px, cv::Point(50, 100));
  EXPECT_NEAR(place->delta_yaw_rad, M_PI, 1e-12);

  // The chosen pixel in the world: the cell workspace's 320 x 160 model window is centred on the workspace
  // centre (0.315, 0), so pixel (row 100, col 50) is at x = 0.315 - 0.25 + 50 * 0.003125,
  // y = 0 - 0.5 + 100 * 0.003125 (Ravens pix_to_xyz: the pixel's lower corner).
  auto cell = HeightmapGeometry::Create({0.14, 0.49, -0.45, 0.45, 0.0, 0.28});
  ASSERT_TRUE(cell.ok());
  auto adapter = ModelInputAdapter::Create(*cell);
  ASSERT_TRUE(adapter.ok());
  const Eigen::Vector3d world = adapter->ModelPixelToWorld(place->model_px.y, place->model_px.x, 0.01);
  EXPECT_NEAR(world.x(), 0.315 - 0.25 + 50 * 0.003125, 1e-9);
  EXPECT_NEAR(world.y(), -0.5 + 100 * 0.003125, 1e-9);
  EXPECT_NEAR(world.z(), 0.01, 1e-12);
}

TEST(CliportDecodingTest, RgbdTensorNormalisesLikeRavens) {
  cv::Mat input(2, 3, CV_32FC(6), cv::Scalar::all(0));
  input.ptr<float>(1)[2 * 6 + 0] = 255.0f;  // R at (row 1, col 2).
  input.ptr<float>(1)[2 * 6 + 4] = 0.05f;   // A height copy there.
  const Tensor t = CliportAffordance::RgbdTensor(input);
  EXPECT_EQ(t.shape, (std::vector<int64_t>{1, 6, 2, 3}));
  EXPECT_NEAR(t.values[0 * 6 + 1 * 3 + 2], (1.0 - 0.18877631) / 0.07276466, 1e-4);
  EXPECT_NEAR(t.values[4 * 6 + 1 * 3 + 2], (0.05 - 0.00509261) / 0.00903967, 1e-4);
  EXPECT_NEAR(t.values[3 * 6], (0.0 - 0.00509261) / 0.00903967, 1e-5);
}

}  // namespace
}  // namespace exs2d::grounding
