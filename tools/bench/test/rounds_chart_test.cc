#include "tools/bench/rounds_chart.h"

#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/bench/test/synthetic_records.h"

namespace exs2d::bench {
namespace {

using testing::Families;
using testing::MainConfigs;
using testing::MakeRecord;

Summary ThreeModes() {
  std::vector<EpisodeRecord> records;
  for (const std::string& family : Families()) {
    records.push_back(MakeRecord("sequential", family, 1, 1.0, 6, 3));
    records.push_back(MakeRecord("dual_paper_greedy", family, 1, 1.0, 4, 3));
    records.push_back(MakeRecord("dual_optimal", family, 1, 1.0, 3, 3));
  }
  return Summarize(records, MainConfigs(), Families());
}

int PixelsOfColor(const cv::Mat& image, const cv::Scalar& bgr) {
  cv::Mat mask;
  cv::inRange(image, bgr, bgr, mask);
  return cv::countNonZero(mask);
}

TEST(RoundsChartTest, DrawsOneBarColorPerModeProportionalToRounds) {
  absl::StatusOr<cv::Mat> image = DrawRoundsChart(ThreeModes(), "rounds");
  ASSERT_TRUE(image.ok()) << image.status();
  EXPECT_EQ(image->cols, kChartWidthPx);
  EXPECT_EQ(image->rows, kChartHeightPx);
  EXPECT_EQ(image->type(), CV_8UC3);
  const int sequential = PixelsOfColor(*image, ConfigColor("sequential"));
  const int greedy = PixelsOfColor(*image, ConfigColor("dual_paper_greedy"));
  const int optimal = PixelsOfColor(*image, ConfigColor("dual_optimal"));
  EXPECT_GT(optimal, 0);
  // Same bar widths, heights 6 : 4 : 3 (legend swatches and labels add a little to each).
  EXPECT_NEAR(static_cast<double>(sequential) / optimal, 2.0, 0.15);
  EXPECT_NEAR(static_cast<double>(greedy) / optimal, 4.0 / 3.0, 0.1);
}

TEST(RoundsChartTest, ChartsOnlyMainModesWhenAnyRan) {
  std::vector<EpisodeRecord> records = {MakeRecord("dual_optimal", "A", 1, 1.0, 3, 3),
                                        MakeRecord("no_mask", "A", 1, 1.0, 3, 3)};
  std::vector<BenchConfig> configs = MainConfigs();
  std::vector<BenchConfig> ablations = *ParseAblations("no_mask", "dual_optimal");
  configs.insert(configs.end(), ablations.begin(), ablations.end());
  absl::StatusOr<cv::Mat> image = DrawRoundsChart(Summarize(records, configs, {"A"}), "rounds");
  ASSERT_TRUE(image.ok());
  EXPECT_GT(PixelsOfColor(*image, ConfigColor("dual_optimal")), 0);
  EXPECT_EQ(PixelsOfColor(*image, ConfigColor("no_mask")), 0);
}

// The physical bound gets its own (red) dashed line, only when the records carry it.
TEST(RoundsChartTest, DrawsThePhysicalBoundWhenTheRecordsHaveIt) {
  const cv::Scalar red(40, 39, 214);
  absl::StatusOr<cv::Mat> without = DrawRoundsChart(ThreeModes(), "rounds");
  ASSERT_TRUE(without.ok());
  EXPECT_EQ(PixelsOfColor(*without, red), 0);
  std::vector<EpisodeRecord> records;
  for (const std::string& family : Families()) {
    for (const char* config : {"sequential", "dual_paper_greedy", "dual_optimal"}) {
      EpisodeRecord r = MakeRecord(config, family, 1, 1.0, 4, 2);
      r.rounds_physical_bound = 3;
      records.push_back(r);
    }
  }
  absl::StatusOr<cv::Mat> with = DrawRoundsChart(Summarize(records, MainConfigs(), Families()), "rounds");
  ASSERT_TRUE(with.ok());
  EXPECT_GT(PixelsOfColor(*with, red), 0);
}

TEST(RoundsChartTest, EmptySummaryIsInvalidArgument) {
  EXPECT_EQ(DrawRoundsChart(Summary{}, "rounds").status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(RoundsChartTest, WritesAReadablePng) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "exs2d_bench_chart_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "rounds_chart.png").string();
  ASSERT_TRUE(WriteRoundsChart(ThreeModes(), "rounds", path).ok());
  cv::Mat back = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.cols, kChartWidthPx);
  EXPECT_GT(PixelsOfColor(back, ConfigColor("dual_optimal")), 0);
  EXPECT_EQ(WriteRoundsChart(ThreeModes(), "rounds", (dir / "missing" / "x.png").string()).code(),
            absl::StatusCode::kInternal);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace exs2d::bench
