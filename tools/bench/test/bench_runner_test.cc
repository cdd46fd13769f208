#include "tools/bench/bench_runner.h"

#include <atomic>
#include <set>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/bench/test/synthetic_records.h"

namespace exs2d::bench {
namespace {

using testing::MainConfigs;
using testing::MakeRecord;

EpisodeRecord Fake(const EpisodeSpec& spec) {
  return MakeRecord(spec.config.name, spec.family, spec.seed, 1.0, static_cast<uint32_t>(spec.seed), 1);
}

TEST(PlanEpisodesTest, InterleavesSeedBySeed) {
  const std::vector<EpisodeSpec> plan = PlanEpisodes(MainConfigs(), {"A", "B"}, {7, 8}, "eval");
  ASSERT_EQ(plan.size(), 12u);
  EXPECT_EQ(plan[0].seed, 7u);
  EXPECT_EQ(plan[0].family, "A");
  EXPECT_EQ(plan[0].config.name, "sequential");
  EXPECT_EQ(plan[2].config.name, "dual_optimal");
  EXPECT_EQ(plan[3].family, "B");
  EXPECT_EQ(plan[5].seed, 7u);
  EXPECT_EQ(plan[6].seed, 8u);
  EXPECT_EQ(plan[11].split, "eval");
}

TEST(BenchRunnerTest, RunsEveryEpisodeOnceAndKeepsPlanOrder) {
  const std::vector<EpisodeSpec> plan = PlanEpisodes(MainConfigs(), {"A", "B"}, {1, 2, 3, 4, 5}, "eval");
  std::atomic<int> calls{0};
  std::vector<int> done_values;
  BenchRunner::Options options;
  options.concurrency = 3;
  auto runner = BenchRunner::Create(
      options,
      [&](const EpisodeSpec& spec) {
        ++calls;
        return Fake(spec);
      },
      [&](int done, int total, const EpisodeRecord&) {
        EXPECT_EQ(total, 30);
        done_values.push_back(done);
      });
  ASSERT_TRUE(runner.ok()) << runner.status();
  BenchRunner::Result result = (*runner)->Run(plan);
  EXPECT_FALSE(result.stopped_early);
  EXPECT_EQ(calls.load(), 30);
  ASSERT_EQ(result.records.size(), 30u);
  for (size_t i = 0; i < plan.size(); ++i) {
    EXPECT_EQ(result.records[i].config, plan[i].config.name);
    EXPECT_EQ(result.records[i].family, plan[i].family);
    EXPECT_EQ(result.records[i].seed, plan[i].seed);
  }
  ASSERT_EQ(done_values.size(), 30u);
  for (size_t i = 0; i < done_values.size(); ++i) EXPECT_EQ(done_values[i], static_cast<int>(i) + 1);
}

TEST(BenchRunnerTest, InterruptStopsDispatching) {
  std::atomic<bool> interrupt{false};
  BenchRunner::Options options;
  options.concurrency = 1;
  options.interrupt = &interrupt;
  int calls = 0;
  auto runner = BenchRunner::Create(
      options,
      [&](const EpisodeSpec& spec) {
        if (++calls == 2) interrupt.store(true);
        return Fake(spec);
      },
      nullptr);
  ASSERT_TRUE(runner.ok());
  BenchRunner::Result result = (*runner)->Run(PlanEpisodes(MainConfigs(), {"A"}, {1, 2, 3}, "eval"));
  EXPECT_TRUE(result.stopped_early);
  EXPECT_EQ(calls, 2);
  EXPECT_EQ(result.records.size(), 2u);
}

TEST(BenchRunnerTest, ZeroTimeBudgetRunsNothing) {
  BenchRunner::Options options;
  options.time_budget = absl::ZeroDuration();
  auto runner = BenchRunner::Create(options, Fake, nullptr);
  ASSERT_TRUE(runner.ok());
  BenchRunner::Result result = (*runner)->Run(PlanEpisodes(MainConfigs(), {"A"}, {1}, "eval"));
  EXPECT_TRUE(result.stopped_early);
  EXPECT_TRUE(result.records.empty());
}

TEST(BenchRunnerTest, BadOptionsAreInvalidArgument) {
  BenchRunner::Options options;
  options.concurrency = 0;
  EXPECT_EQ(BenchRunner::Create(options, Fake, nullptr).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(BenchRunner::Create({}, nullptr, nullptr).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::bench
