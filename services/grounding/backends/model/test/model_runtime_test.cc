// The two inference runtimes on the tiny contract models: OpenCV DNN runs them for real (answers checked by
// hand), and the KServe client speaks the wire protocol to a fake server that runs the same models and
// records what it was sent.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "services/grounding/backends/model/cliport_affordance.h"
#include "services/grounding/backends/model/kserve_runtime.h"
#include "services/grounding/backends/model/model_contracts.h"
#include "services/grounding/backends/model/opencv_dnn_runtime.h"
#include "services/grounding/backends/model/test/fake_kserve_server.h"
#include "services/grounding/backends/model/test/test_models.h"

namespace exs2d::grounding {
namespace {

using ::testing::HasSubstr;

const std::map<std::string, std::string> kServed = {
    {"owlvit", "detector"}, {"sam", "segmenter"}, {"cliport_pick", "pick"}, {"cliport_place", "place"}};

Tensor Filled(const std::string& name, std::vector<int64_t> shape, float value) {
  Tensor t;
  t.name = name;
  t.shape = std::move(shape);
  t.values.assign(t.size(), value);
  return t;
}

class ModelRuntimeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto dir = testing::TestModelDir();
    ASSERT_TRUE(dir.ok()) << dir.status();
    auto onnx = OpenCvDnnRuntime::Create(testing::TestModelPaths(*dir), 1);
    ASSERT_TRUE(onnx.ok()) << onnx.status();
    onnx_ = std::move(*onnx);
    auto served = OpenCvDnnRuntime::Create(testing::TestModelPaths(*dir), 1);
    ASSERT_TRUE(served.ok());
    server_ = testing::FakeKServeServer::Start(kServed, std::move(*served));
    ASSERT_NE(server_, nullptr);
  }

  KServeOptions Options() const {
    KServeOptions options;
    options.target = server_->address();
    options.models = {{"detector", "owlvit"}, {"segmenter", "sam"}, {"pick", "cliport_pick"}, {"place", "cliport_place"}};
    options.required_inputs = {{"detector", {"pixel_values"}}, {"place", {"rgbd", "pick_px"}}};
    return options;
  }

  std::unique_ptr<OpenCvDnnRuntime> onnx_;
  std::unique_ptr<testing::FakeKServeServer> server_;
};

TEST_F(ModelRuntimeTest, OnnxDetectorReturnsPatchMeanColoursAndItsKnownHead) {
  // A uniform image: every patch embedding is that colour; shift -0.8, scale 20; patch 0's box is centred on
  // the first 4x4 patch, 7 patches wide.
  const float value = 0.7f;
  auto out = onnx_->Infer(contract::kDetector, {Filled("pixel_values", {1, 3, 256, 256}, value)},
                          {"image_class_embeds", "logit_shift", "logit_scale", "pred_boxes"}, absl::InfiniteFuture());
  ASSERT_TRUE(out.ok()) << out.status();
  ASSERT_EQ(out->size(), 4u);
  EXPECT_EQ((*out)[0].shape, (std::vector<int64_t>{1, 4096, 3}));
  EXPECT_NEAR((*out)[0].values[5 * 3 + 1], value, 1e-6);
  EXPECT_NEAR((*out)[1].values[17], -0.8, 1e-6);
  EXPECT_NEAR((*out)[2].values[17], 20.0, 1e-5);
  EXPECT_EQ((*out)[3].shape, (std::vector<int64_t>{1, 4096, 4}));
  EXPECT_NEAR((*out)[3].values[0], 0.5 / 64, 1e-6);
  EXPECT_NEAR((*out)[3].values[2], 7.0 / 64, 1e-6);
  // Patch 65 = row 1, column 1.
  EXPECT_NEAR((*out)[3].values[65 * 4 + 1], 1.5 / 64, 1e-6);
}

TEST_F(ModelRuntimeTest, OnnxPickLogitsAreTheLocalMeanHeight) {
  Tensor rgbd = Filled("rgbd", {1, 6, 320, 160}, 0.0f);
  const size_t plane = 320 * 160;
  for (int ch = 3; ch < 6; ++ch) {
    for (size_t i = 0; i < plane; ++i) rgbd.values[ch * plane + i] = 2.0f;
  }
  auto out = onnx_->Infer(contract::kPick, {rgbd}, {"pick_logits"}, absl::InfiniteFuture());
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_NEAR((*out)[0].values[100 * 160 + 80], 2.0, 1e-5);  // Interior: the mean of 25 twos.
  EXPECT_NEAR((*out)[0].values[0], 2.0 * 9 / 25, 1e-5);      // Corner: 9 of 25 taps inside, zero padding.
}

TEST_F(ModelRuntimeTest, KServeSendsRawFp32AndAgreesWithOnnx) {
  auto kserve = KServeRuntime::Create(Options());
  ASSERT_TRUE(kserve.ok()) << kserve.status();
  ASSERT_TRUE((*kserve)->WaitUntilReady(absl::Now() + absl::Seconds(10)).ok());
  Tensor rgbd = Filled("rgbd", {1, 6, 320, 160}, 0.5f);
  rgbd.values[3 * 320 * 160 + 1000] = 7.0f;
  auto remote = (*kserve)->Infer(contract::kPick, {rgbd}, {"pick_logits"}, absl::Now() + absl::Seconds(10));
  ASSERT_TRUE(remote.ok()) << remote.status();
  auto local = onnx_->Infer(contract::kPick, {rgbd}, {"pick_logits"}, absl::InfiniteFuture());
  ASSERT_TRUE(local.ok());
  EXPECT_EQ((*remote)[0].shape, (*local)[0].shape);
  EXPECT_EQ((*remote)[0].values, (*local)[0].values);

  const auto infers = server_->infers();
  ASSERT_EQ(infers.size(), 1u);
  EXPECT_EQ(infers[0].model_name, "cliport_pick");
  EXPECT_EQ(infers[0].raw_input_contents, 1);
  ASSERT_EQ(infers[0].inputs.size(), 1u);
  EXPECT_EQ(infers[0].inputs[0].name, "rgbd");
  EXPECT_EQ(infers[0].inputs[0].datatype, "FP32");
  EXPECT_EQ(infers[0].inputs[0].shape, (std::vector<int64_t>{1, 6, 320, 160}));
  EXPECT_EQ(infers[0].inputs[0].raw_bytes, 6u * 320 * 160 * 4);
  EXPECT_FLOAT_EQ(infers[0].inputs[0].first_value, 0.5f);
  EXPECT_THAT(infers[0].requested_outputs, ::testing::ElementsAre("pick_logits"));
}

TEST_F(ModelRuntimeTest, KServeAcceptsTypedOutputs) {
  server_->set_typed_outputs(true);
  auto kserve = KServeRuntime::Create(Options());
  ASSERT_TRUE(kserve.ok());
  auto out = (*kserve)->Infer(contract::kSegmenter, {Filled("image", {1, 3, 256, 256}, 0.0f), Filled("box", {1, 4}, 1.0f)},
                              {"masks", "iou_predictions"}, absl::Now() + absl::Seconds(10));
  ASSERT_TRUE(out.ok()) << out.status();
  EXPECT_NEAR((*out)[1].values[0], 0.9, 1e-6);
}

TEST_F(ModelRuntimeTest, KServeReadinessAndMetadataAreChecked) {
  server_->set_ready(false);
  auto kserve = KServeRuntime::Create(Options());
  ASSERT_TRUE(kserve.ok());
  const absl::Status not_ready = (*kserve)->WaitUntilReady(absl::Now() + absl::Milliseconds(200));
  EXPECT_EQ(not_ready.code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(not_ready.message(), HasSubstr("not ready"));
  server_->set_ready(true);
  server_->set_declared_inputs("cliport_place", {"rgbd"});
  const absl::Status mismatch = (*kserve)->WaitUntilReady(absl::Now() + absl::Seconds(10));
  EXPECT_EQ(mismatch.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(mismatch.message(), HasSubstr("pick_px"));
  EXPECT_THAT(mismatch.message(), HasSubstr("cliport_place"));
}

TEST_F(ModelRuntimeTest, KServeServerDownIsUnavailable) {
  KServeOptions options = Options();
  server_->Shutdown();
  auto kserve = KServeRuntime::Create(options);
  ASSERT_TRUE(kserve.ok());
  auto out = (*kserve)->Infer(contract::kPick, {Filled("rgbd", {1, 6, 320, 160}, 0.0f)}, {"pick_logits"},
                              absl::Now() + absl::Seconds(5));
  EXPECT_EQ(out.status().code(), absl::StatusCode::kUnavailable) << out.status();
  EXPECT_THAT(out.status().message(), HasSubstr(options.target));
}

TEST_F(ModelRuntimeTest, AnOutputThatBreaksTheContractIsInternal) {
  server_->set_truncate_outputs("cliport_pick");
  auto kserve = KServeRuntime::Create(Options());
  ASSERT_TRUE(kserve.ok());
  const CliportAffordance affordance(kserve->get(), 36);
  cv::Mat mask(320, 160, CV_8UC1, cv::Scalar(255));
  auto pick = affordance.Pick(Filled("rgbd", {1, 6, 320, 160}, 0.0f), mask, absl::Now() + absl::Seconds(10));
  EXPECT_EQ(pick.status().code(), absl::StatusCode::kInternal) << pick.status();
  EXPECT_THAT(pick.status().message(), HasSubstr("pick_logits"));
}

// A model server's shape is untrusted: negative dimensions and products that overflow int64 are the
// contract broken (INTERNAL naming the output), never undefined behaviour or a huge allocation.
TEST(DecodeModelInferResponseTest, NegativeAndOverflowingShapesAreInternal) {
  for (const std::vector<int64_t>& shape : std::vector<std::vector<int64_t>>{
           {-1, -1}, {-2, 2}, {4294967296, 4294967296}, {INT64_MAX, 2}, {3037000500, 3037000500, 0, -1}}) {
    inference::ModelInferResponse response;
    auto* out = response.add_outputs();
    out->set_name("logits");
    out->set_datatype("FP32");
    for (int64_t d : shape) out->add_shape(d);
    out->mutable_contents()->add_fp32_contents(1.0f);
    absl::StatusOr<std::vector<Tensor>> decoded =
        DecodeModelInferResponse(response, "detector", "owlvit", {"logits"}, "127.0.0.1:1");
    ASSERT_FALSE(decoded.ok()) << "shape " << ::testing::PrintToString(shape);
    EXPECT_EQ(decoded.status().code(), absl::StatusCode::kInternal);
    EXPECT_THAT(std::string(decoded.status().message()), HasSubstr("output logits"));
  }
  Tensor overflow;
  overflow.shape = {INT64_MAX, INT64_MAX};
  EXPECT_EQ(overflow.size(), -1);
  Tensor scalar;
  EXPECT_EQ(scalar.size(), 1);
}

// An empty raw output (the input tools/fuzz.sh found, tests/fuzz/regressions/kserve_response): an empty
// tensor for an empty shape, the contract broken for any other, and no copy from or to nothing (UBSan's
// nonnull check on memcpy, under tools/sanitize.sh and the fuzz build).
TEST(DecodeModelInferResponseTest, AnEmptyRawOutputIsAnEmptyTensorOrTheContractBroken) {
  for (const std::vector<int64_t>& shape : std::vector<std::vector<int64_t>>{{0}, {1, 2}}) {
    inference::ModelInferResponse response;
    auto* out = response.add_outputs();
    out->set_name("logits");
    out->set_datatype("FP32");
    for (int64_t d : shape) out->add_shape(d);
    response.add_raw_output_contents("");
    absl::StatusOr<std::vector<Tensor>> decoded =
        DecodeModelInferResponse(response, "detector", "owlvit", {"logits"}, "127.0.0.1:1");
    if (shape.front() == 0) {
      ASSERT_TRUE(decoded.ok()) << decoded.status();
      ASSERT_EQ(decoded->size(), 1u);
      EXPECT_TRUE((*decoded)[0].values.empty());
    } else {
      EXPECT_EQ(decoded.status().code(), absl::StatusCode::kInternal);
      EXPECT_THAT(std::string(decoded.status().message()), HasSubstr("but 0 values"));
    }
  }
}

TEST(DecodeModelInferResponseTest, RawContentsMustMatchTheOutputsAndWholeFloats) {
  inference::ModelInferResponse response;
  auto* out = response.add_outputs();
  out->set_name("logits");
  out->set_datatype("FP32");
  out->add_shape(1);
  response.add_raw_output_contents(std::string(3, '\0'));
  absl::StatusOr<std::vector<Tensor>> decoded =
      DecodeModelInferResponse(response, "detector", "owlvit", {"logits"}, "127.0.0.1:1");
  ASSERT_FALSE(decoded.ok());
  EXPECT_THAT(std::string(decoded.status().message()), HasSubstr("partial FP32 value"));
  response.add_raw_output_contents(std::string(4, '\0'));
  decoded = DecodeModelInferResponse(response, "detector", "owlvit", {"logits"}, "127.0.0.1:1");
  ASSERT_FALSE(decoded.ok());
  EXPECT_THAT(std::string(decoded.status().message()), HasSubstr("1 outputs but 2 raw contents"));
}

TEST_F(ModelRuntimeTest, AMissingModelFileIsInvalidArgumentNamingTheRole) {
  auto runtime = OpenCvDnnRuntime::Create({{"pick", "/nonexistent/pick.onnx"}}, 1);
  EXPECT_EQ(runtime.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(runtime.status().message(), HasSubstr("model.pick.onnx_path"));
}

}  // namespace
}  // namespace exs2d::grounding
