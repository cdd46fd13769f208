#include "tools/bench/summary.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/bench/test/synthetic_records.h"

namespace exs2d::bench {
namespace {

using testing::MainConfigs;
using testing::MakeRecord;

TEST(PercentileTest, InterpolatesBetweenOrderStatistics) {
  EXPECT_DOUBLE_EQ(Percentile({}, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(Percentile({7.0}, 0.9), 7.0);
  EXPECT_DOUBLE_EQ(Percentile({4.0, 1.0, 3.0, 2.0}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Percentile({1.0, 2.0, 3.0, 4.0, 5.0}, 0.9), 4.6);
  EXPECT_DOUBLE_EQ(Percentile({1.0, 2.0}, 1.0), 2.0);
}

TEST(OverheadTest, PerRoundOverheadExcludesMotionAndScoring) {
  EpisodeRecord r = MakeRecord("dual_optimal", "blocks-in-bowls", 1, 1.0, 4, 3, 1.0, 0.01);
  // Five overhead stages x 10 ms per round.
  EXPECT_NEAR(OverheadPerRoundMs(r), 50.0, 1e-9);
  // (wall - execute - evaluate) / rounds = (0.2 + 0.05 * 4) / 4 s.
  EXPECT_NEAR(WallOverheadPerRoundMs(r), 100.0, 1e-9);
  r.rounds = 0;
  EXPECT_EQ(OverheadPerRoundMs(r), 0.0);
}

TEST(SummaryTest, SuccessRateRewardRoundsAndBoundPerFamily) {
  std::vector<EpisodeRecord> records = {
      MakeRecord("dual_optimal", "blocks-in-bowls", 1, 1.0, 3, 3, 2.0),
      MakeRecord("dual_optimal", "blocks-in-bowls", 2, 0.5, 5, 3, 4.0),
      MakeRecord("dual_optimal", "blocks-in-bowls", 3, 1.0, 4, 4, 3.0),
      MakeRecord("dual_optimal", "blocks-in-bowls", 4, 0.995, 4, 4, 3.0),
  };
  const Summary summary = Summarize(records, MainConfigs(), {"blocks-in-bowls"});
  const GroupStats* g = summary.Find("dual_optimal", "blocks-in-bowls");
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->episodes, 4);
  EXPECT_EQ(g->successes, 3);
  EXPECT_DOUBLE_EQ(g->success_rate_pct, 75.0);
  EXPECT_NEAR(g->mean_reward, (1.0 + 0.5 + 1.0 + 0.995) / 4, 1e-12);
  EXPECT_DOUBLE_EQ(g->mean_rounds, 4.0);
  EXPECT_DOUBLE_EQ(g->mean_lower_bound, 3.5);
  EXPECT_NEAR(g->rounds_over_bound, 16.0 / 14.0, 1e-12);
  EXPECT_DOUBLE_EQ(g->at_bound_fraction, 0.75);
  EXPECT_DOUBLE_EQ(g->mean_cost_m, 3.0);
  // Successful episodes only: rounds 3, 4, 4 on bounds 3, 4, 4.
  EXPECT_EQ(g->success_bounded, 3);
  EXPECT_NEAR(g->success_mean_rounds, 11.0 / 3, 1e-12);
  EXPECT_NEAR(g->success_mean_lower_bound, 11.0 / 3, 1e-12);
  EXPECT_DOUBLE_EQ(g->success_rounds_over_bound, 1.0);
  ASSERT_EQ(g->failure_reasons.size(), 1u);
  EXPECT_EQ(g->failure_reasons[0].second, 1);
  // Configurations without episodes are absent.
  EXPECT_EQ(summary.Find("sequential"), nullptr);
  EXPECT_EQ(summary.configs.size(), 1u);
  // No physical bound in these records: none is claimed.
  EXPECT_FALSE(g->success_physical);
  EXPECT_FALSE(summary.Find("dual_optimal")->macro.success_physical);
}

TEST(SummaryTest, ThePapersSrAndStepsBesideStrictSuccessAndRounds) {
  std::vector<EpisodeRecord> records = {
      MakeRecord("dual_optimal", "blocks-in-bowls", 1, 1.0, 3, 3),
      MakeRecord("dual_optimal", "blocks-in-bowls", 2, 0.5, 2, 3),
      MakeRecord("dual_optimal", "assemble-kit", 1, 0.8, 4, 3),
  };
  records[1].single_arm_steps = 7;  // A failure: counted with its single-arm plan.
  records[2].single_arm_steps = 5;
  EpisodeRecord error = MakeRecord("dual_optimal", "assemble-kit", 2, 0.0, 0, 0);
  error.finished = false;
  error.single_arm_steps = 5;
  records.push_back(error);
  const Summary summary = Summarize(records, MainConfigs(), {"blocks-in-bowls", "assemble-kit"});
  const GroupStats* bowls = summary.Find("dual_optimal", "blocks-in-bowls");
  const GroupStats* kits = summary.Find("dual_optimal", "assemble-kit");
  ASSERT_NE(bowls, nullptr);
  ASSERT_NE(kits, nullptr);
  EXPECT_DOUBLE_EQ(bowls->sr_paper, 75.0);
  EXPECT_DOUBLE_EQ(bowls->success_rate_pct, 50.0);
  EXPECT_DOUBLE_EQ(bowls->mean_paper_steps, (3.0 + 7.0) / 2);
  EXPECT_DOUBLE_EQ(bowls->mean_rounds, 2.5);
  // The call error counts 0 reward and its single-arm plan in the paper's figures.
  EXPECT_DOUBLE_EQ(kits->sr_paper, 40.0);
  EXPECT_DOUBLE_EQ(kits->mean_paper_steps, 5.0);
  EXPECT_EQ(kits->single_arm_planned, 2);
  const MacroStats& macro = summary.Find("dual_optimal")->macro;
  EXPECT_DOUBLE_EQ(macro.sr_paper, (75.0 + 40.0) / 2);
  EXPECT_DOUBLE_EQ(macro.mean_paper_steps, (5.0 + 5.0) / 2);
  EXPECT_DOUBLE_EQ(macro.success_rate_pct, 25.0);
}

TEST(SummaryTest, ReachBoundPerFamilyAndMacro) {
  std::vector<EpisodeRecord> records = {
      MakeRecord("dual_optimal", "blocks-in-bowls", 1, 1.0, 4, 3),
      MakeRecord("dual_optimal", "blocks-in-bowls", 2, 1.0, 4, 3),
  };
  records[0].rounds_reach_bound = 3;
  records[1].rounds_reach_bound = 4;
  const Summary summary = Summarize(records, MainConfigs(), {"blocks-in-bowls"});
  const GroupStats* g = summary.Find("dual_optimal", "blocks-in-bowls");
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->reach_bounded, 2);
  EXPECT_DOUBLE_EQ(g->mean_reach_bound, 3.5);
  EXPECT_TRUE(g->success_reach);
  EXPECT_DOUBLE_EQ(g->success_mean_reach_bound, 3.5);
  EXPECT_NEAR(g->success_rounds_over_reach_bound, 8.0 / 7.0, 1e-12);
  EXPECT_TRUE(summary.Find("dual_optimal")->macro.success_reach);
  EXPECT_DOUBLE_EQ(summary.Find("dual_optimal")->macro.mean_reach_bound, 3.5);
}

TEST(SummaryTest, PhysicalBoundPerFamilyAndMacro) {
  std::vector<EpisodeRecord> records = {
      MakeRecord("dual_optimal", "blocks-in-bowls", 1, 1.0, 3, 3, 2.0),
      MakeRecord("dual_optimal", "blocks-in-bowls", 2, 0.5, 5, 3, 4.0),
      MakeRecord("dual_optimal", "blocks-in-bowls", 3, 1.0, 4, 3, 3.0),
      MakeRecord("dual_optimal", "stack-blocks-in-zone", 1, 1.0, 5, 3, 3.0),
  };
  records[0].rounds_physical_bound = 3;
  records[1].rounds_physical_bound = 4;
  records[2].rounds_physical_bound = 5;
  records[3].rounds_physical_bound = 5;
  const Summary summary = Summarize(records, MainConfigs(), {"stack-blocks-in-zone", "blocks-in-bowls"});
  const GroupStats* bowls = summary.Find("dual_optimal", "blocks-in-bowls");
  ASSERT_NE(bowls, nullptr);
  EXPECT_DOUBLE_EQ(bowls->mean_physical_bound, 4.0);               // All finished: 3, 4, 5.
  EXPECT_NEAR(bowls->at_physical_bound_fraction, 2.0 / 3, 1e-12);  // 3 <= 3, 4 <= 5; not 5 > 4.
  ASSERT_TRUE(bowls->success_physical);
  EXPECT_DOUBLE_EQ(bowls->success_mean_physical_bound, 4.0);  // Successful: 3 and 5.
  EXPECT_NEAR(bowls->success_rounds_over_physical_bound, 7.0 / 8.0, 1e-12);
  const MacroStats& macro = summary.Find("dual_optimal")->macro;
  ASSERT_TRUE(macro.success_physical);
  EXPECT_DOUBLE_EQ(macro.success_mean_physical_bound, (5.0 + 4.0) / 2);
  EXPECT_DOUBLE_EQ(macro.mean_physical_bound, (5.0 + 4.0) / 2);
  // One successful episode without a physical bound: the family no longer claims one.
  records[3].rounds_physical_bound = 0;
  EXPECT_FALSE(Summarize(records, MainConfigs(), {"stack-blocks-in-zone", "blocks-in-bowls"})
                   .Find("dual_optimal")
                   ->macro.success_physical);
}

TEST(SummaryTest, MacroAverageIsTheMeanOfFamiliesNotOfEpisodes) {
  // Family A: 3 episodes, all successes, 2 rounds. Family B: 1 episode, failure, 6 rounds.
  std::vector<EpisodeRecord> records = {
      MakeRecord("sequential", "A", 1, 1.0, 2, 1), MakeRecord("sequential", "A", 2, 1.0, 2, 1),
      MakeRecord("sequential", "A", 3, 1.0, 2, 1), MakeRecord("sequential", "B", 1, 0.0, 6, 3)};
  const Summary summary = Summarize(records, MainConfigs(), {"A", "B", "C"});
  const ConfigSummary* c = summary.Find("sequential");
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->macro.families, 2);
  EXPECT_FALSE(c->macro.complete);                    // No episode of family C.
  EXPECT_DOUBLE_EQ(c->macro.success_rate_pct, 50.0);  // Pooled would be 75.
  EXPECT_DOUBLE_EQ(c->pooled.success_rate_pct, 75.0);
  EXPECT_DOUBLE_EQ(c->macro.mean_rounds, 4.0);  // Pooled would be 3.
  EXPECT_DOUBLE_EQ(c->pooled.mean_rounds, 3.0);
  EXPECT_DOUBLE_EQ(c->macro.mean_lower_bound, 2.0);
}

TEST(SummaryTest, CallErrorsCountAsFailuresButNotInRounds) {
  EpisodeRecord error;
  error.config = "dual_optimal";
  error.family = "A";
  error.seed = 2;
  error.status = "ERROR";
  error.error = "UNAVAILABLE: orchestrator down";
  std::vector<EpisodeRecord> records = {MakeRecord("dual_optimal", "A", 1, 1.0, 3, 3), error};
  const Summary summary = Summarize(records, MainConfigs(), {"A"});
  const GroupStats* g = summary.Find("dual_optimal", "A");
  ASSERT_NE(g, nullptr);
  EXPECT_EQ(g->errors, 1);
  EXPECT_DOUBLE_EQ(g->success_rate_pct, 50.0);
  EXPECT_DOUBLE_EQ(g->mean_reward, 0.5);
  EXPECT_DOUBLE_EQ(g->mean_rounds, 3.0);
  EXPECT_EQ(g->overhead_samples, 1);
  ASSERT_EQ(g->failure_reasons.size(), 1u);
  EXPECT_EQ(g->failure_reasons[0].first, "call failed: UNAVAILABLE: orchestrator down");
}

TEST(SummaryTest, OverheadPercentilesAndStageBreakdown) {
  std::vector<EpisodeRecord> records;
  for (int i = 1; i <= 5; ++i) {
    records.push_back(MakeRecord("dual_optimal", "A", i, 1.0, 2, 2, 1.0, 0.002 * i));  // 10*i ms per round.
  }
  const Summary summary = Summarize(records, MainConfigs(), {"A"});
  const GroupStats& pooled = summary.Find("dual_optimal")->pooled;
  EXPECT_NEAR(pooled.overhead_p50_ms, 30.0, 1e-9);
  EXPECT_NEAR(pooled.overhead_p90_ms, 46.0, 1e-9);
  EXPECT_NEAR(pooled.stage_ms_per_round.at("ground"), 6.0, 1e-9);
  EXPECT_NEAR(pooled.stage_ms_per_round.at("execute"), 1000.0, 1e-9);
}

TEST(SummaryTest, FailureReasonsMostFrequentFirst) {
  std::vector<EpisodeRecord> records;
  for (int i = 0; i < 3; ++i) {
    EpisodeRecord r = MakeRecord("dual_optimal", "A", i, 0.5, 3, 3);
    r.status_message = i == 0 ? "round limit reached" : "grasp failed twice";
    records.push_back(r);
  }
  const Summary summary = Summarize(records, MainConfigs(), {"A"});
  const GroupStats* g = summary.Find("dual_optimal", "A");
  ASSERT_NE(g, nullptr);
  ASSERT_EQ(g->failure_reasons.size(), 2u);
  EXPECT_EQ(g->failure_reasons[0].first, "task FAILED: grasp failed twice");
  EXPECT_EQ(g->failure_reasons[0].second, 2);
}

}  // namespace
}  // namespace exs2d::bench
