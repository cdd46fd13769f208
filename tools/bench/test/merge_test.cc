#include "tools/bench/merge.h"

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/str_join.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/bench/bench_config.h"
#include "tools/bench/markdown_report.h"
#include "tools/bench/summary.h"
#include "tools/bench/summary_json.h"
#include "tools/bench/target_check.h"
#include "tools/bench/test/synthetic_records.h"

namespace exs2d::bench {
namespace {

using ::testing::HasSubstr;

// The committed 200-seed run (seeds 3000..3199 planned, 914 episodes run: 3000..3075 and two of 3076).
constexpr char kBench200[] = "results/bench-200";

std::string Lines(const std::vector<EpisodeRecord>& records) {
  std::string out;
  for (const EpisodeRecord& r : records) out += EpisodeRecordToJson(r).dump() + "\n";
  return out;
}

// The report from "SR is the paper's" on: everything but the header, which names the command and the shards.
std::string ReportBody(const std::vector<EpisodeRecord>& records, const RunInfo& run) {
  const std::vector<BenchConfig> configs = *ParseMainModes(absl::StrJoin(run.configs, ","));
  const Summary summary = Summarize(records, configs, run.families);
  const std::string report = RenderMarkdownReport(summary, CheckTargets(summary, run), run, std::nullopt);
  const size_t body = report.find("\nSR is the paper's");
  EXPECT_NE(body, std::string::npos);
  return report.substr(body);
}

nlohmann::json Figures(const std::vector<EpisodeRecord>& records, const RunInfo& run) {
  const std::vector<BenchConfig> configs = *ParseMainModes(absl::StrJoin(run.configs, ","));
  const Summary summary = Summarize(records, configs, run.families);
  const nlohmann::json json = SummaryToJson(summary, CheckTargets(summary, run), run);
  return {{"configs", json["configs"]}, {"targets", json["targets"]}};
}

// Splits a run into two shards at `first_seed_of_second`, as two runs over those seeds would have written.
std::vector<BenchShard> SplitAt(const BenchShard& whole, uint64_t first_seed_of_second) {
  std::vector<BenchShard> shards(2, whole);
  shards[0].source = "shard-0";
  shards[1].source = "shard-1";
  for (BenchShard& s : shards) {
    s.records.clear();
    s.run.seeds.clear();
  }
  for (uint64_t seed : whole.run.seeds) shards[seed < first_seed_of_second ? 0 : 1].run.seeds.push_back(seed);
  for (const EpisodeRecord& r : whole.records)
    shards[r.seed < first_seed_of_second ? 0 : 1].records.push_back(r);
  shards[0].run.wall_time_s = whole.run.wall_time_s * 0.25;
  shards[1].run.wall_time_s = whole.run.wall_time_s * 0.75;
  return shards;
}

TEST(MergeTest, TwoShardsOfTheCommittedRunGiveThatRunsRecordsFiguresAndReport) {
  absl::StatusOr<BenchShard> whole = ReadBenchShard(kBench200);
  ASSERT_TRUE(whole.ok()) << whole.status();
  ASSERT_EQ(whole->records.size(), 914u);
  ASSERT_EQ(whole->run.grounder, "classical");

  absl::StatusOr<MergedRun> merged = MergeShards(SplitAt(*whole, 3040));
  ASSERT_TRUE(merged.ok()) << merged.status();
  EXPECT_EQ(Lines(merged->records), Lines(whole->records));  // Same records, in the single run's order.
  EXPECT_EQ(merged->run.seeds, whole->run.seeds);
  EXPECT_EQ(merged->run.episodes_planned, 2400);
  EXPECT_EQ(merged->run.episodes_run, 914);
  EXPECT_TRUE(merged->run.stopped_early);  // 3077..3199 and most of 3076 have no record.
  EXPECT_NEAR(merged->run.wall_time_s, whole->run.wall_time_s, 1e-6);
  EXPECT_EQ(merged->run.started_at, whole->run.started_at);
  ASSERT_EQ(merged->run.merged_from.size(), 2u);
  EXPECT_EQ(merged->run.merged_from[1].source, "shard-1");
  EXPECT_EQ(merged->run.merged_from[1].episodes_run, 914 - 40 * 12);

  EXPECT_EQ(Figures(merged->records, merged->run), Figures(whole->records, whole->run));
  EXPECT_EQ(ReportBody(merged->records, merged->run), ReportBody(whole->records, whole->run));
}

TEST(MergeTest, ShardsGivenInAnyOrderComeOutInPlanOrder) {
  absl::StatusOr<BenchShard> whole = ReadBenchShard(kBench200);
  ASSERT_TRUE(whole.ok()) << whole.status();
  std::vector<BenchShard> shards = SplitAt(*whole, 3010);
  std::swap(shards[0], shards[1]);
  absl::StatusOr<MergedRun> merged = MergeShards(shards);
  ASSERT_TRUE(merged.ok()) << merged.status();
  EXPECT_EQ(Lines(merged->records), Lines(whole->records));
  ASSERT_EQ(merged->run.merged_from.size(), 2u);
  EXPECT_EQ(merged->run.merged_from[0].source, "shard-0");  // Listed by first seed.
}

TEST(MergeTest, CompleteShardsMakeARunThatDidNotStopEarly) {
  absl::StatusOr<BenchShard> whole = ReadBenchShard(kBench200);
  ASSERT_TRUE(whole.ok()) << whole.status();
  std::vector<BenchShard> shards = SplitAt(*whole, 3040);
  // Keep only the seeds with every episode: 3000..3039 and 3040..3075.
  shards[1].run.seeds.resize(36);
  shards[1].records.resize(36 * 12);
  for (BenchShard& s : shards) s.run.stopped_early = false;
  absl::StatusOr<MergedRun> merged = MergeShards(shards);
  ASSERT_TRUE(merged.ok()) << merged.status();
  EXPECT_EQ(merged->run.episodes_planned, 76 * 12);
  EXPECT_EQ(merged->run.episodes_run, 76 * 12);
  EXPECT_FALSE(merged->run.stopped_early);
}

TEST(MergeTest, RefusesShardsOfADifferentGrounderNamingTheFolder) {
  absl::StatusOr<BenchShard> whole = ReadBenchShard(kBench200);
  ASSERT_TRUE(whole.ok()) << whole.status();
  std::vector<BenchShard> shards = SplitAt(*whole, 3040);
  shards[1].run.grounder = "learned";
  absl::StatusOr<MergedRun> merged = MergeShards(shards);
  ASSERT_EQ(merged.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(merged.status().message(), HasSubstr("shard-1 was run with grounder \"learned\""));
  EXPECT_THAT(merged.status().message(), HasSubstr("shard-0 with \"classical\""));
}

TEST(MergeTest, RefusesShardsOfDifferentConfigurationsOrFamilies) {
  absl::StatusOr<BenchShard> whole = ReadBenchShard(kBench200);
  ASSERT_TRUE(whole.ok()) << whole.status();
  std::vector<BenchShard> shards = SplitAt(*whole, 3040);
  shards[1].run.configs = {"dual_optimal"};
  EXPECT_THAT(MergeShards(shards).status().message(), HasSubstr("shard-1 was run with configurations"));
  shards = SplitAt(*whole, 3040);
  shards[0].run.families.pop_back();
  EXPECT_THAT(MergeShards(shards).status().message(), HasSubstr("was run with families"));
}

TEST(MergeTest, RefusesAnEpisodeInTwoShardsNamingBoth) {
  absl::StatusOr<BenchShard> whole = ReadBenchShard(kBench200);
  ASSERT_TRUE(whole.ok()) << whole.status();
  std::vector<BenchShard> shards = SplitAt(*whole, 3040);
  shards[1].run.seeds.push_back(3000);
  shards[1].records.push_back(shards[0].records.front());
  absl::StatusOr<MergedRun> merged = MergeShards(shards);
  ASSERT_EQ(merged.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(
      merged.status().message(),
      HasSubstr("episode sequential stack-blocks-in-zone seed 3000 (eval) is in both shard-0 and shard-1"));
}

TEST(MergeTest, RefusesARecordOutsideItsRunNamingFileAndLine) {
  absl::StatusOr<BenchShard> whole = ReadBenchShard(kBench200);
  ASSERT_TRUE(whole.ok()) << whole.status();
  std::vector<BenchShard> shards = SplitAt(*whole, 3040);
  shards[0].records[2].seed = 3100;  // Shard 0 planned 3000..3039 only.
  EXPECT_THAT(
      MergeShards(shards).status().message(),
      HasSubstr("shard-0 line 3 (dual_optimal stack-blocks-in-zone seed 3100 (eval)): seed 3100 is not "
                "among its run's seeds"));
  shards = SplitAt(*whole, 3040);
  shards[1].records[0].grounder = "oracle";
  EXPECT_THAT(MergeShards(shards).status().message(), HasSubstr("grounder 'oracle' is not its run's"));
}

TEST(MergeTest, RefusesFewerThanTwoShards) {
  EXPECT_EQ(MergeShards({}).status().code(), absl::StatusCode::kInvalidArgument);
}

class ShardFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) / "merge_test_shard";
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void Write(const std::string& name, const std::string& text) { std::ofstream(dir_ / name) << text; }
  std::filesystem::path dir_;
};

TEST_F(ShardFolderTest, ReadsAFolderWrittenByTheBenchsOwnWriters) {
  RunInfo run = testing::DefaultRun();
  run.grounder = "classical";
  std::vector<EpisodeRecord> records = {
      testing::MakeRecord("dual_optimal", "blocks-in-bowls", 1000, 1.0, 3, 3)};
  const Summary summary = Summarize(records, testing::MainConfigs(), run.families);
  Write("summary.json", SummaryToJson(summary, CheckTargets(summary, run), run).dump(2));
  Write("episodes.jsonl", Lines(records));
  absl::StatusOr<BenchShard> shard = ReadBenchShard(dir_.string());
  ASSERT_TRUE(shard.ok()) << shard.status();
  EXPECT_EQ(shard->source, dir_.string());
  EXPECT_EQ(shard->run.seeds, run.seeds);
  EXPECT_EQ(shard->run.configs, run.configs);
  EXPECT_EQ(shard->run.concurrency, run.concurrency);
  EXPECT_EQ(Lines(shard->records), Lines(records));
  // The episodes.jsonl path works as well as its folder.
  EXPECT_TRUE(ReadBenchShard((dir_ / "episodes.jsonl").string()).ok());
}

TEST_F(ShardFolderTest, RefusesAFolderWithoutSummaryNamingIt) {
  Write("episodes.jsonl", "");
  absl::StatusOr<BenchShard> shard = ReadBenchShard(dir_.string());
  ASSERT_EQ(shard.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(shard.status().message(), HasSubstr((dir_ / "summary.json").string()));
}

TEST_F(ShardFolderTest, RefusesAMalformedRecordOrRunNamingTheFile) {
  Write("episodes.jsonl", "{not json\n");
  Write("summary.json", "{}");
  EXPECT_THAT(ReadBenchShard(dir_.string()).status().message(),
              HasSubstr((dir_ / "episodes.jsonl").string()));
  Write("episodes.jsonl", "");
  EXPECT_THAT(ReadBenchShard(dir_.string()).status().message(), HasSubstr("no \"run\" object"));
  Write("summary.json", R"({"run": {"split": "eval", "families": ["blocks-in-bowls"], "seeds": "1000",
                                    "configs": ["dual_optimal"]}})");
  EXPECT_THAT(ReadBenchShard(dir_.string()).status().message(), HasSubstr("run.seeds"));
}

}  // namespace
}  // namespace exs2d::bench
