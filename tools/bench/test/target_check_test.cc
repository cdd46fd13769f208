#include "tools/bench/target_check.h"

#include <map>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/bench/test/synthetic_records.h"

namespace exs2d::bench {
namespace {

using testing::DefaultRun;
using testing::Families;
using ::testing::HasSubstr;
using ::testing::IsEmpty;
using testing::MainConfigs;
using testing::MakeRecord;
using ::testing::Not;

struct Knobs {
  uint32_t optimal_extra_rounds_in_stack = 0;  // Rounds above the bound in family (a), dual_optimal.
  double optimal_reward_in_kits = 1.0;         // dual_optimal reward in family (d).
  double overhead_stage_s = 0.01;              // Per stage per round: 5 stages -> 50 ms per round.
};

// 50 episodes per family; N subtasks = 4 + family index; sequential takes N rounds, dual_optimal the
// two-arm bound ceil(N/2) (plus knobs), dual_paper_greedy one more.
std::vector<EpisodeRecord> Records(const Knobs& knobs) {
  std::vector<EpisodeRecord> records;
  for (size_t f = 0; f < Families().size(); ++f) {
    const std::string& family = Families()[f];
    const uint32_t n = 4 + static_cast<uint32_t>(f);
    const uint32_t bound = (n + 1) / 2;
    for (uint64_t seed = 1000; seed < 1050; ++seed) {
      records.push_back(MakeRecord("sequential", family, seed, 1.0, n, bound, 3.0, knobs.overhead_stage_s));
      records.push_back(
          MakeRecord("dual_paper_greedy", family, seed, 1.0, bound + 1, bound, 2.5, knobs.overhead_stage_s));
      const uint32_t extra = f == 0 ? knobs.optimal_extra_rounds_in_stack : 0;
      const double reward = f == 3 ? knobs.optimal_reward_in_kits : 1.0;
      EpisodeRecord r =
          MakeRecord("dual_optimal", family, seed, reward, bound + extra, bound, 2.0, knobs.overhead_stage_s);
      if (extra > 0) r.fallback_rounds = extra;
      if (reward < kSuccessReward) r.status_message = "object not at target after 2 retries";
      records.push_back(r);
    }
  }
  return records;
}

std::map<std::string, TargetResult> Check(const std::vector<EpisodeRecord>& records, const RunInfo& run) {
  std::map<std::string, TargetResult> by_id;
  for (TargetResult& t : CheckTargets(Summarize(records, MainConfigs(), Families()), run)) by_id[t.id] = t;
  return by_id;
}

TEST(TargetCheckTest, AtTheBoundEverythingPasses) {
  auto targets = Check(Records({}), DefaultRun());
  EXPECT_EQ(targets.size(), 7u);
  EXPECT_EQ(targets["rounds_vs_bound"].verdict, Verdict::kPass) << targets["rounds_vs_bound"].measured;
  EXPECT_THAT(targets["rounds_vs_bound"].measured, HasSubstr("1.000 x"));
  EXPECT_THAT(targets["rounds_vs_bound"].measured, HasSubstr("no physical bound in the records"));
  // Bounds 2,3,3,4 vs sequential 4,5,6,7: 12/22 = 0.545.
  EXPECT_EQ(targets["rounds_vs_sequential"].verdict, Verdict::kPass);
  EXPECT_THAT(targets["rounds_vs_sequential"].measured, HasSubstr("0.545 x"));
  EXPECT_EQ(targets["paper_greedy"].verdict, Verdict::kInfo);
  EXPECT_EQ(targets["sr_dual_optimal"].verdict, Verdict::kPass);
  EXPECT_EQ(targets["sr_dual_paper_greedy"].verdict, Verdict::kPass);
  EXPECT_EQ(targets["overhead_p50"].verdict, Verdict::kPass);
  EXPECT_THAT(targets["overhead_p50"].measured, HasSubstr("p50 50.0 ms"));
  EXPECT_EQ(targets["run_time"].verdict, Verdict::kPass);
  EXPECT_THAT(targets["run_time"].why, IsEmpty());
  EXPECT_THAT(TargetConditionsNote(DefaultRun()), IsEmpty());
}

// Family (a) with a zone only one arm reaches: the physical bound is one round per block (4), the DAG's 2.
std::vector<EpisodeRecord> OneSidedStacks(uint32_t optimal_rounds_in_stack) {
  std::vector<EpisodeRecord> records = Records({});
  for (EpisodeRecord& r : records) {
    const bool stack = r.family == Families()[0];
    r.rounds_physical_bound = stack ? 4 : r.rounds_lower_bound;
    if (stack && r.config == "dual_optimal") r.rounds = optimal_rounds_in_stack;
  }
  return records;
}

TEST(TargetCheckTest, RoundsAreComparedWithThePhysicalBoundWhenTheRecordsHaveIt) {
  // Stack: 4 rounds on a DAG bound of 2 but a physical bound of 4; the rest at their bounds.
  auto targets = Check(OneSidedStacks(4), DefaultRun());
  const TargetResult& t = targets["rounds_vs_bound"];
  EXPECT_EQ(t.verdict, Verdict::kPass) << t.measured;
  // Macro: (4 + 3 + 3 + 4) / 4 = 3.50 rounds, physical bound 3.50, DAG-only bound 3.00.
  EXPECT_THAT(t.measured, HasSubstr("3.50 Steps vs physical bound 3.50: 1.000 x"));
  EXPECT_THAT(t.measured, HasSubstr("DAG-only bound 3.00: 1.167 x"));
  EXPECT_THAT(t.target, HasSubstr("physical limit"));
  // The physical bound is 3.50 / 5.5 = 0.636 x sequential: above the 0.598 target, and the why says so.
  const TargetResult& seq = targets["rounds_vs_sequential"];
  EXPECT_EQ(seq.verdict, Verdict::kFail);
  EXPECT_THAT(seq.why, HasSubstr("physical rounds lower bound itself is 0.636 x"));
  EXPECT_THAT(seq.why, HasSubstr("DAG-only bound 0.545 x"));
}

TEST(TargetCheckTest, RoundsAboveThePhysicalBoundFailNamingTheFamily) {
  auto targets = Check(OneSidedStacks(6), DefaultRun());  // 6 rounds on a physical bound of 4.
  const TargetResult& t = targets["rounds_vs_bound"];
  EXPECT_EQ(t.verdict, Verdict::kFail);
  EXPECT_THAT(t.why, HasSubstr("stack-blocks-in-zone 1.50 x (0% at the bound"));
}

TEST(TargetCheckTest, RoundsAboveTheBoundFailNamingTheFamilyAndFallbacks) {
  Knobs knobs;
  knobs.optimal_extra_rounds_in_stack = 2;  // Family (a): 4 rounds on a bound of 2.
  auto targets = Check(Records(knobs), DefaultRun());
  const TargetResult& t = targets["rounds_vs_bound"];
  EXPECT_EQ(t.verdict, Verdict::kFail);
  EXPECT_THAT(t.why, HasSubstr("stack-blocks-in-zone 2.00 x"));
  EXPECT_THAT(t.why, HasSubstr("2.00 single-arm fallback rounds"));
  EXPECT_THAT(t.why, Not(HasSubstr("blocks-in-bowls")));
  // 14 / 22 = 0.636 > 0.5985, while the bound ratio 12/22 is below it: the shortfall is the distance to the
  // bound.
  EXPECT_EQ(targets["rounds_vs_sequential"].verdict, Verdict::kFail);
  EXPECT_THAT(targets["rounds_vs_sequential"].why, HasSubstr("distance to its bound"));
}

TEST(TargetCheckTest, FailedEpisodesEndingBelowTheBoundDoNotFlatterTheRounds) {
  Knobs knobs;
  knobs.optimal_extra_rounds_in_stack = 2;
  std::vector<EpisodeRecord> records = Records(knobs);
  // Extra dual_optimal episodes in every family that failed after 0 rounds: they pull the all-episode mean
  // below the bound but must not change the verdict, which is over successful episodes.
  for (const std::string& family : Families()) {
    for (uint64_t seed = 2000; seed < 2100; ++seed) {
      records.push_back(MakeRecord("dual_optimal", family, seed, 0.0, 0, 3));
    }
  }
  auto targets = Check(records, DefaultRun());
  EXPECT_EQ(targets["rounds_vs_bound"].verdict, Verdict::kFail);
  EXPECT_THAT(targets["rounds_vs_bound"].measured, HasSubstr("over 200 successful episodes"));
  EXPECT_EQ(targets["rounds_vs_sequential"].verdict, Verdict::kFail);
}

TEST(TargetCheckTest, LowerDualSuccessRateFailsNamingFamilyAndReason) {
  Knobs knobs;
  knobs.optimal_reward_in_kits = 0.8;  // SR 0% in family (d): macro SR 75% vs 100%.
  auto targets = Check(Records(knobs), DefaultRun());
  const TargetResult& t = targets["sr_dual_optimal"];
  EXPECT_EQ(t.verdict, Verdict::kFail);
  EXPECT_THAT(t.measured, HasSubstr("75.0% vs 100.0% (-25.0 points)"));
  EXPECT_THAT(t.why, HasSubstr("assemble-kit 0.0% vs 100.0%"));
  EXPECT_THAT(t.why, HasSubstr("object not at target after # retries"));
  EXPECT_EQ(targets["sr_dual_paper_greedy"].verdict, Verdict::kPass);
}

TEST(TargetCheckTest, SlowOverheadFailsNamingTheDominantStage) {
  Knobs knobs;
  knobs.overhead_stage_s = 0.03;  // 150 ms per round.
  std::vector<EpisodeRecord> records = Records(knobs);
  for (EpisodeRecord& r : records) r.stage_seconds["plan"] *= 3;  // plan 90 ms per round.
  auto targets = Check(records, DefaultRun());
  const TargetResult& t = targets["overhead_p50"];
  EXPECT_EQ(t.verdict, Verdict::kFail);
  EXPECT_THAT(t.why, HasSubstr("plan dominates (90.0 ms per round)"));
}

TEST(TargetCheckTest, MissingConfigurationsAreNotMeasured) {
  std::vector<EpisodeRecord> only_optimal;
  for (const EpisodeRecord& r : Records({})) {
    if (r.config == "dual_optimal") only_optimal.push_back(r);
  }
  auto targets = Check(only_optimal, DefaultRun());
  EXPECT_EQ(targets["rounds_vs_bound"].verdict, Verdict::kPass);
  EXPECT_EQ(targets["rounds_vs_sequential"].verdict, Verdict::kNotMeasured);
  EXPECT_THAT(targets["rounds_vs_sequential"].why, HasSubstr("not run: sequential"));
  EXPECT_EQ(targets["paper_greedy"].verdict, Verdict::kNotMeasured);
  EXPECT_EQ(targets["sr_dual_optimal"].verdict, Verdict::kNotMeasured);
}

TEST(TargetCheckTest, RunTimeOfASmallerRunIsScaledToTheDefaultRun) {
  RunInfo run = DefaultRun();
  run.seeds = {1, 2, 3};
  run.episodes_planned = run.episodes_run = 36;
  run.wall_time_s = 120.0;  // 600 episodes -> 2000 s > 1800 s.
  auto targets = Check(Records({}), run);
  EXPECT_EQ(targets["run_time"].verdict, Verdict::kFail);
  EXPECT_THAT(targets["run_time"].measured, HasSubstr("scaled to 600 episodes: 33.3 min"));
  EXPECT_THAT(targets["run_time"].why, HasSubstr("not the default run"));
  run.wall_time_s = 60.0;
  EXPECT_EQ(Check(Records({}), run)["run_time"].verdict, Verdict::kPass);
  EXPECT_THAT(TargetConditionsNote(run), HasSubstr("3 episodes per family instead of 50"));
}

TEST(TargetCheckTest, UnknownWallTimeIsNotMeasured) {
  auto targets = Check(Records({}), DefaultRun(/*wall_time_s=*/0.0));
  EXPECT_EQ(targets["run_time"].verdict, Verdict::kNotMeasured);
}

TEST(TargetCheckTest, DefaultRunOverBudgetFails) {
  auto targets = Check(Records({}), DefaultRun(/*wall_time_s=*/2000.0));
  EXPECT_EQ(targets["run_time"].verdict, Verdict::kFail);
  EXPECT_THAT(targets["run_time"].why, HasSubstr("per episode"));
}

TEST(TargetCheckTest, TrainSplitIsNotedAsDifferentConditions) {
  RunInfo run = DefaultRun();
  run.split = "train";
  EXPECT_THAT(TargetConditionsNote(run), HasSubstr("split train instead of eval"));
}

}  // namespace
}  // namespace exs2d::bench
