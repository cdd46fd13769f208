// The few-shot curve from synthetic runs: parsing of the run list, SR (mean partial reward x 100) and strict
// success per family and macro for each demonstration count, and the three outputs.
#include "tools/bench/fewshot.h"

#include <opencv2/core.hpp>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/bench/test/synthetic_records.h"

namespace exs2d::bench {
namespace {

using testing::Families;
using ::testing::HasSubstr;
using testing::MakeRecord;

TEST(FewShotTest, ParsesTheRunListSortedByDemonstrations) {
  auto runs = ParseFewShotSpec("100:out/c, 1:out/a,10:out/b");
  ASSERT_TRUE(runs.ok()) << runs.status();
  ASSERT_EQ(runs->size(), 3u);
  EXPECT_EQ((*runs)[0].demonstrations, 1);
  EXPECT_EQ((*runs)[0].dir, "out/a");
  EXPECT_EQ((*runs)[2].demonstrations, 100);
  for (const char* bad : {"", "10", "x:out/a", "0:out/a", "10:", "1:a,1:b"}) {
    auto parsed = ParseFewShotSpec(bad);
    EXPECT_EQ(parsed.status().code(), absl::StatusCode::kInvalidArgument) << bad;
    EXPECT_THAT(parsed.status().message(), HasSubstr("--fewshot")) << bad;
  }
}

// Rewards rising with demonstrations: `reward` for every episode of the run, one family at half of it.
std::vector<EpisodeRecord> RunOf(double reward, const std::string& grounder) {
  std::vector<EpisodeRecord> records;
  for (const std::string& family : Families()) {
    for (uint64_t seed = 1; seed <= 2; ++seed) {
      const double r = family == "assemble-kit" ? reward / 2 : reward;
      EpisodeRecord record = MakeRecord("dual_optimal", family, seed, r, 3, 3);
      record.grounder = grounder;
      records.push_back(record);
      records.push_back(MakeRecord("sequential", family, seed, 0.0, 6, 3));  // Not read.
    }
  }
  return records;
}

TEST(FewShotTest, SrPerFamilyAndMacroRiseWithDemonstrations) {
  auto runs = ParseFewShotSpec("1:a,10:b,100:c");
  ASSERT_TRUE(runs.ok());
  auto curve = ComputeFewShot(*runs, {RunOf(0.2, "learned"), RunOf(0.6, "learned"), RunOf(1.0, "learned")},
                              "dual_optimal", Families());
  ASSERT_TRUE(curve.ok()) << curve.status();
  ASSERT_EQ(curve->points.size(), 3u);
  EXPECT_EQ(curve->families.size(), 4u);
  EXPECT_DOUBLE_EQ(curve->points[0].family.at("blocks-in-bowls").sr, 20.0);
  EXPECT_DOUBLE_EQ(curve->points[0].family.at("assemble-kit").sr, 10.0);
  EXPECT_DOUBLE_EQ(curve->points[0].macro.sr, (20.0 * 3 + 10.0) / 4);
  EXPECT_DOUBLE_EQ(curve->points[2].macro.sr, (100.0 * 3 + 50.0) / 4);
  EXPECT_DOUBLE_EQ(curve->points[2].macro.strict_success_pct, 75.0);  // Three families at 1.0, one at 0.5.
  EXPECT_EQ(curve->points[1].grounder, "learned");
  EXPECT_EQ(curve->points[1].macro.episodes, 8);

  const nlohmann::json json = FewShotToJson(*curve);
  EXPECT_EQ(json["points"][2]["demonstrations"], 100);
  EXPECT_DOUBLE_EQ(json["points"][0]["families"]["assemble-kit"]["sr"].get<double>(), 10.0);
  const std::string md = FewShotMarkdown(*curve);
  EXPECT_THAT(md, HasSubstr("| 10 | learned | `b` | 60.00 / 0.0 |"));
  EXPECT_THAT(md, HasSubstr("not of identical experiments"));
  auto chart = DrawFewShotChart(*curve);
  ASSERT_TRUE(chart.ok()) << chart.status();
  EXPECT_EQ(chart->type(), CV_8UC3);
  EXPECT_LT(cv::mean(*chart)[0], 254.0);  // Something is drawn.
}

TEST(FewShotTest, ARunWithoutTheConfigurationIsRefusedNamingIt) {
  auto runs = ParseFewShotSpec("1:out/a");
  ASSERT_TRUE(runs.ok());
  auto curve = ComputeFewShot(*runs, {RunOf(0.5, "learned")}, "dual_paper_greedy", Families());
  EXPECT_EQ(curve.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(curve.status().message(), HasSubstr("out/a"));
  EXPECT_THAT(curve.status().message(), HasSubstr("dual_paper_greedy"));
}

}  // namespace
}  // namespace exs2d::bench
