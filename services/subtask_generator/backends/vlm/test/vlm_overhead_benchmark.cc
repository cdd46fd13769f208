// The vlm backend's own cost per GenerateSubtasks call, without the model's time: against the loopback fake
// server that answers instantly, so what is measured is request building (JPEG encoding of a raw 640x480
// observation or JPEG pass-through, base64, JSON), the HTTP exchange on loopback, and reading + validating the
// answer. Report p50 with --benchmark_repetitions=N (the "median" aggregate).
#include <benchmark/benchmark.h>

#include <cstdlib>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "common/image/image_codec.h"
#include "services/subtask_generator/backends/rules/test/scenes.h"
#include "services/subtask_generator/backends/vlm/test/fake_openai_server.h"
#include "services/subtask_generator/backends/vlm/vlm_backend.h"

namespace exs2d::subtask {
namespace {

std::string PromptDir() {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return std::string(root != nullptr ? root : ".") + "/services/subtask_generator/prompts";
}

void BM_GenerateSubtasksOverhead(benchmark::State& state) {
  const ImageEncoding encoding = state.range(0) == 0 ? ImageEncoding::kRawRgb8 : ImageEncoding::kJpeg;
  cv::Mat rgb(480, 640, CV_8UC3);
  // A smooth image compresses like a camera frame; pure noise would overstate JPEG cost.
  for (int y = 0; y < rgb.rows; ++y) {
    for (int x = 0; x < rgb.cols; ++x) rgb.at<cv::Vec3b>(y, x) = cv::Vec3b(x % 256, y % 256, (x + y) % 256);
  }
  const EncodedImage image = *EncodeColorImage(rgb, encoding, 90);
  const std::string plan = nlohmann::json{
      {"subtasks",
       {{{"id", "s1"}, {"text", "put the red block in the red bowl"}, {"pick", "block_red"}, {"target", "bowl_red"}, {"predecessors", nlohmann::json::array()}},
        {{"id", "s2"}, {"text", "put the blue block in the blue bowl"}, {"pick", "block_blue"}, {"target", "bowl_blue"}, {"predecessors", nlohmann::json::array()}},
        {{"id", "s3"}, {"text", "put the gray block in the gray bowl"}, {"pick", "block_gray"}, {"target", "bowl_gray"}, {"predecessors", nlohmann::json::array()}}}}}
                               .dump();
  const std::string body = testing::FakeOpenAiServer::CompletionBody(plan);
  auto server = testing::FakeOpenAiServer::Start([&](const testing::FakeHttpRequest&) {
    return testing::FakeHttpResponse{200, {}, body, false};
  });
  if (!server.ok()) {
    state.SkipWithError("fake server failed to start");
    return;
  }
  VlmBackendConfig config;
  config.base_url = (*server)->base_url();
  config.model = "bench";
  config.prompt_dir = PromptDir();
  config.api_key_env = "";
  auto backend = VlmBackend::Create(config);
  if (!backend.ok()) {
    state.SkipWithError(std::string(backend.status().message()).c_str());
    return;
  }
  const domain::SceneDescription scene = testing::BowlScene();
  for (auto _ : state) {
    auto result = (*backend)->GenerateSubtasks(image, scene, "put the blocks in the bowls with matching colours",
                                               absl::Now() + absl::Seconds(10));
    if (!result.ok()) {
      state.SkipWithError(std::string(result.status().message()).c_str());
      return;
    }
    benchmark::DoNotOptimize(result);
  }
}
BENCHMARK(BM_GenerateSubtasksOverhead)->Arg(0)->Arg(1)->ArgName("jpeg_input")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace exs2d::subtask

BENCHMARK_MAIN();
