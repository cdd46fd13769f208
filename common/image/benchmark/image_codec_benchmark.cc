// Encode/decode cost of a noisy 640x480 camera frame per encoding (docs/architecture.md §3 picks the wire encodings
// from these numbers).
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>

#include "common/image/image_codec.h"

namespace exs2d {
namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;

cv::Mat NoisyColor() {
  cv::Mat rgb(kHeight, kWidth, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(rgb, cv::RNG::NORMAL, 128, 20);
  return rgb;
}

cv::Mat NoisyDepth() {
  cv::Mat depth(kHeight, kWidth, CV_32FC1);
  cv::RNG rng(5);
  rng.fill(depth, cv::RNG::NORMAL, 0.8, 0.01);
  return depth;
}

const ImageEncoding kColorEncodings[] = {ImageEncoding::kRawRgb8, ImageEncoding::kJpeg, ImageEncoding::kPng};
const ImageEncoding kDepthEncodings[] = {ImageEncoding::kRawDepthF32, ImageEncoding::kRawDepthU16Mm,
                                         ImageEncoding::kPng};

void BM_EncodeColor(benchmark::State& state) {
  const cv::Mat rgb = NoisyColor();
  const ImageEncoding encoding = kColorEncodings[state.range(0)];
  state.SetLabel(std::string(ImageEncodingName(encoding)));
  std::size_t bytes = 0;
  for (auto _ : state) {
    absl::StatusOr<EncodedImage> encoded = EncodeColorImage(rgb, encoding, 90);
    bytes = encoded->data.size();
    benchmark::DoNotOptimize(encoded);
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_EncodeColor)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_DecodeColor(benchmark::State& state) {
  const ImageEncoding encoding = kColorEncodings[state.range(0)];
  state.SetLabel(std::string(ImageEncodingName(encoding)));
  const EncodedImage encoded = *EncodeColorImage(NoisyColor(), encoding, 90);
  for (auto _ : state) benchmark::DoNotOptimize(DecodeColorImage(encoded));
}
BENCHMARK(BM_DecodeColor)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_EncodeDepth(benchmark::State& state) {
  const cv::Mat depth = NoisyDepth();
  const ImageEncoding encoding = kDepthEncodings[state.range(0)];
  state.SetLabel(std::string(ImageEncodingName(encoding)));
  std::size_t bytes = 0;
  for (auto _ : state) {
    absl::StatusOr<EncodedImage> encoded = EncodeDepthImage(depth, encoding);
    bytes = encoded->data.size();
    benchmark::DoNotOptimize(encoded);
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_EncodeDepth)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_DecodeDepth(benchmark::State& state) {
  const ImageEncoding encoding = kDepthEncodings[state.range(0)];
  state.SetLabel(std::string(ImageEncodingName(encoding)));
  const EncodedImage encoded = *EncodeDepthImage(NoisyDepth(), encoding);
  for (auto _ : state) benchmark::DoNotOptimize(DecodeDepthImage(encoded));
}
BENCHMARK(BM_DecodeDepth)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace exs2d

BENCHMARK_MAIN();
