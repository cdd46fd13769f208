#include "tools/bench/markdown_report.h"

#include <algorithm>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tools/bench/test/synthetic_records.h"

namespace exs2d::bench {
namespace {

using testing::DefaultRun;
using testing::Families;
using ::testing::HasSubstr;
using testing::MainConfigs;
using testing::MakeRecord;
using ::testing::Not;

std::vector<EpisodeRecord> SmallRecords() {
  std::vector<EpisodeRecord> records;
  for (const std::string& family : Families()) {
    for (uint64_t seed = 1; seed <= 2; ++seed) {
      records.push_back(MakeRecord("sequential", family, seed, 1.0, 6, 3, 3.0));
      records.push_back(MakeRecord("dual_paper_greedy", family, seed, 1.0, 4, 3, 2.5));
      records.push_back(MakeRecord("dual_optimal", family, seed, 1.0, 3, 3, 2.0));
      EpisodeRecord ablation = MakeRecord("no_mask", family, seed, 0.5, 3, 3, 2.2);
      ablation.status_message = "grasp | failed";
      records.push_back(ablation);
    }
  }
  return records;
}

std::string Render(const std::vector<EpisodeRecord>& records, const std::vector<BenchConfig>& configs) {
  const Summary summary = Summarize(records, configs, Families());
  const RunInfo run = DefaultRun();
  return RenderMarkdownReport(summary, CheckTargets(summary, run), run);
}

// The first table row that starts with `label`, after the heading `section` when given.
std::string Row(const std::string& markdown, const std::string& label, const std::string& section = "") {
  const size_t start = section.empty() ? 0 : markdown.find(section);
  if (start == std::string::npos) return "";
  for (absl::string_view line : absl::StrSplit(absl::string_view(markdown).substr(start), '\n')) {
    if (absl::StartsWith(line, absl::StrCat("| ", label, " |"))) return std::string(line);
  }
  return "";
}

TEST(MarkdownReportTest, TableOneHasThePapersRowsPerFamilyAndOursInThePapersDefinitions) {
  const std::string md = Render(SmallRecords(), MainConfigs());
  EXPECT_THAT(md, HasSubstr("## Table I: SR and Steps per family, the paper's definitions"));
  EXPECT_THAT(md, HasSubstr("(a) stack-blocks-in-zone SR | Steps |"));
  EXPECT_THAT(md, HasSubstr("(d) assemble-kit SR | Steps |"));
  const std::string clipport = Row(md, "CLIPort, single arm (paper)");
  EXPECT_THAT(clipport, HasSubstr("| 87.82 | 7.25 | 91.25 | 7.23 | 80.01 | 7.01 | 95.21 | 7.80 | 88.57 | 6.27 |"));
  EXPECT_THAT(Row(md, "LLM+MAP (paper)"), HasSubstr("| 43.49 | 4.12 |"));
  EXPECT_THAT(Row(md, "RoCo (paper)"), HasSubstr("| 73.78 | 3.29 |"));
  EXPECT_THAT(Row(md, "ExS2D (paper)"), HasSubstr("| 85.28 | 3.11 | 92.01 | 3.12 | 78.89 | 2.87 | 93.25 | 2.35 | 87.36 | 2.86 |"));
  // No claim that the paper's figures are unavailable; the comparison caveat is there.
  EXPECT_THAT(md, Not(HasSubstr("n/a")));
  EXPECT_THAT(md, Not(HasSubstr("not retrievable")));
  EXPECT_THAT(md, HasSubstr("not of identical experiments"));
  EXPECT_THAT(Row(md, "dual optimal (ours)"), HasSubstr("| 100.00 | 3.00 |"));
  EXPECT_THAT(Row(md, "single-arm (sequential)"), HasSubstr("| 100.00 | 6.00 |"));
  // Our definitions beside them: strict success and rounds executed, with the bounds.
  const std::string ours = "### Table I, our definitions";
  EXPECT_THAT(Row(md, "dual optimal (ours)", ours), HasSubstr("| 100.0 | 3.00 |"));
  const std::string dag_row = "rounds lower bound, DAG only (two arms that reach everything)";
  EXPECT_THAT(Row(md, dag_row), HasSubstr("| | 3.00 |"));
  // Without physical bounds in the records there is no physical row, and the success table says "-".
  EXPECT_THAT(md, Not(HasSubstr("rounds lower bound, physical")));
  EXPECT_THAT(Row(md, "dual optimal (ours)", "### Steps and bound over"), HasSubstr("3.00 / 3.00 / - / - (2)"));
}

TEST(MarkdownReportTest, SrIsTheMeanPartialRewardAndFailedStepsCountTheSingleArmPlan) {
  std::vector<EpisodeRecord> records;
  for (const std::string& family : Families()) {
    records.push_back(MakeRecord("dual_optimal", family, 1, 1.0, 3, 3));
    EpisodeRecord failed = MakeRecord("dual_optimal", family, 2, 0.5, 2, 3);
    failed.single_arm_steps = 6;  // Stopped after 2 rounds; one arm would need 6 steps.
    records.push_back(failed);
  }
  const std::string md = Render(records, *ParseMainModes("dual_optimal"));
  // SR = 100 x (1.0 + 0.5) / 2; Steps = (3 + 6) / 2; strict 50 %, rounds (3 + 2) / 2.
  EXPECT_THAT(Row(md, "dual optimal (ours)"), HasSubstr("| 75.00 | 4.50 | 75.00 | 4.50 |"));
  EXPECT_THAT(Row(md, "dual optimal (ours)", "### Table I, our definitions"), HasSubstr("| 50.0 | 2.50 |"));
}

TEST(MarkdownReportTest, PhysicalAndReachBoundsGetTheirOwnRowsAndColumns) {
  std::vector<EpisodeRecord> records = SmallRecords();
  for (EpisodeRecord& r : records) {
    r.rounds_physical_bound = 4;
    r.rounds_reach_bound = 3;
  }
  const std::string md = Render(records, MainConfigs());
  const std::string row = Row(md, "rounds lower bound, physical (the planner's IK filter decides reach)");
  EXPECT_THAT(row, HasSubstr("| | 4.00 |"));
  auto columns = [](const std::string& line) { return std::count(line.begin(), line.end(), '|'); };
  EXPECT_EQ(columns(row), columns(Row(md, "Method", "### Table I, our definitions")));
  EXPECT_THAT(Row(md, "rounds lower bound, reach by closed-form IK (independent of the planner)"),
              HasSubstr("| | 3.00 |"));
  EXPECT_THAT(Row(md, "dual optimal (ours)", "### Steps and bound over"),
              HasSubstr("3.00 / 3.00 / 4.00 / 3.00 (2)"));
}

TEST(MarkdownReportTest, TheGrounderIsNamedInTheHeaderAndTheTables) {
  const Summary summary = Summarize(SmallRecords(), MainConfigs(), Families());
  RunInfo run = DefaultRun();
  run.grounder = "learned";
  run.grounder_config = "services/grounding/learned.yaml";
  const std::string md = RenderMarkdownReport(summary, CheckTargets(summary, run), run);
  EXPECT_THAT(md, HasSubstr("- Grounder: `learned` (config `services/grounding/learned.yaml`)"));
  EXPECT_THAT(md, HasSubstr("Grounder: `learned`."));
  run.grounder.clear();
  EXPECT_THAT(RenderMarkdownReport(summary, CheckTargets(summary, run), run), HasSubstr("- Grounder: not recorded"));
}

TEST(MarkdownReportTest, RowsHaveTheHeadersColumnCount) {
  const std::string md = Render(SmallRecords(), MainConfigs());
  auto columns = [](const std::string& row) { return std::count(row.begin(), row.end(), '|'); };
  const std::string header = Row(md, "Method");
  ASSERT_FALSE(header.empty());
  for (const char* label : {"CLIPort, single arm (paper)", "LLM+MAP (paper)", "RoCo (paper)", "ExS2D (paper)",
                            "dual optimal (ours)"}) {
    EXPECT_EQ(columns(Row(md, label)), columns(header)) << label;
  }
  const std::string ours = "### Table I, our definitions";
  EXPECT_EQ(columns(Row(md, "rounds lower bound, DAG only (two arms that reach everything)", ours)),
            columns(Row(md, "Method", ours)));
}

TEST(MarkdownReportTest, TableTwoComparesAblationsWithTheFullSystem) {
  std::vector<BenchConfig> configs = MainConfigs();
  std::vector<BenchConfig> ablations = *ParseAblations("no_mask", "dual_optimal");
  configs.insert(configs.end(), ablations.begin(), ablations.end());
  const std::string md = Render(SmallRecords(), configs);
  EXPECT_THAT(md, HasSubstr("## Table II"));
  EXPECT_THAT(Row(md, "full: dual optimal (ours)"),
              HasSubstr("| optimal | adaptive | false | 100.00 | 100.00 |"));
  EXPECT_THAT(Row(md, "full: dual optimal (ours)"), HasSubstr("| 87.36 | 2.02 | - |"));
  const std::string no_mask = Row(md, "no mask (mask NONE, optimal)", "## Table II");
  // SR (mean reward 0.5) and strict success (none at 0.99), the differences, the paper's figures.
  EXPECT_THAT(no_mask, HasSubstr("| optimal | none | false | 50.00 | 0.00 |"));
  EXPECT_THAT(no_mask, HasSubstr("| -50.00 | +0.20 | 70.21 | - | -17.15 |"));
  // A reason with a pipe does not break the failures table.
  EXPECT_THAT(md, HasSubstr("grasp \\| failed (2)"));
}

TEST(MarkdownReportTest, AnOracleRunAddsTheOracleRowBesideThePapers) {
  std::vector<BenchConfig> configs = MainConfigs();
  std::vector<BenchConfig> ablations = *ParseAblations("no_mask", "dual_optimal");
  configs.insert(configs.end(), ablations.begin(), ablations.end());
  const Summary summary = Summarize(SmallRecords(), configs, Families());
  std::vector<EpisodeRecord> oracle_records;
  for (const std::string& family : Families()) {
    oracle_records.push_back(MakeRecord("dual_optimal", family, 1, 1.0, 2, 2, 1.5));
    oracle_records.push_back(MakeRecord("dual_optimal", family, 2, 0.9, 3, 2, 1.5));
  }
  const Summary oracle_summary = Summarize(oracle_records, *ParseMainModes("dual_optimal"), Families());
  OracleRow oracle{*oracle_summary.Find("dual_optimal"), "out/oracle/episodes.jsonl", "oracle"};
  const RunInfo run = DefaultRun();
  const std::string md = RenderMarkdownReport(summary, CheckTargets(summary, run), run, oracle);
  const std::string row =
      Row(md, "with oracle (perfect upstream predictions): dual optimal (ours), grounder oracle", "## Table II");
  // SR 95 (rewards 1.0 and 0.9), strict 50 %, Cost 1.5 (full: 2.0); paper 92.57, +5.21 over its full model.
  EXPECT_THAT(row, HasSubstr("| 95.00 | 50.00 |"));
  EXPECT_THAT(row, HasSubstr("| -5.00 | -0.50 | 92.57 | - | +5.21 |"));
  EXPECT_THAT(md, HasSubstr("out/oracle/episodes.jsonl"));
}

TEST(MarkdownReportTest, WithoutAblationsTableTwoSaysSo) {
  const std::string md = Render(SmallRecords(), MainConfigs());
  EXPECT_THAT(md, HasSubstr("No ablation was run"));
  EXPECT_THAT(md, Not(HasSubstr("full: ")));
}

TEST(MarkdownReportTest, TargetsCarryVerdictsAndOverheadIsDefined) {
  const std::string md = Render(SmallRecords(), MainConfigs());
  EXPECT_THAT(md, HasSubstr("## Targets"));
  EXPECT_THAT(md, HasSubstr("| rounds_vs_bound |"));
  EXPECT_THAT(md, HasSubstr("**PASS**"));
  EXPECT_THAT(md, HasSubstr("**INFO**"));
  EXPECT_THAT(md, HasSubstr("(capture + describe + generate + ground + plan) / rounds"));
  EXPECT_THAT(md, HasSubstr("- Command: `tools/bench.sh build`"));
  EXPECT_THAT(md, HasSubstr("seeds 1000..1049"));
}

TEST(MarkdownReportTest, ReaggregatedRunSaysSo) {
  const Summary summary = Summarize(SmallRecords(), MainConfigs(), Families());
  RunInfo run = DefaultRun();
  EXPECT_THAT(RenderMarkdownReport(summary, CheckTargets(summary, run), run),
              Not(HasSubstr("Aggregated again")));
  run.reaggregated = true;
  EXPECT_THAT(RenderMarkdownReport(summary, CheckTargets(summary, run), run),
              HasSubstr("the episodes were not re-run"));
}

TEST(MarkdownReportTest, SmallRunCarriesTheConditionsNote) {
  const Summary summary = Summarize(SmallRecords(), MainConfigs(), Families());
  RunInfo run = DefaultRun();
  run.seeds = {1, 2};
  const std::string md = RenderMarkdownReport(summary, CheckTargets(summary, run), run);
  EXPECT_THAT(md, HasSubstr("**Note:**"));
  EXPECT_THAT(md, HasSubstr("2 episodes per family instead of 50"));
}

}  // namespace
}  // namespace exs2d::bench
