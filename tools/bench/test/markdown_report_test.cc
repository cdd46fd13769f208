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

TEST(MarkdownReportTest, TableOneHasThePapersAveragesAndOurRows) {
  const std::string md = Render(SmallRecords(), MainConfigs());
  EXPECT_THAT(md, HasSubstr("## Table I"));
  EXPECT_THAT(md, HasSubstr("(a) stack-blocks-in-zone SR | Steps |"));
  EXPECT_THAT(md, HasSubstr("(d) assemble-kit SR | Steps |"));
  EXPECT_THAT(Row(md, "single-arm CLIPort (paper)"), HasSubstr("| n/a | n/a |"));
  EXPECT_THAT(Row(md, "single-arm CLIPort (paper)"), HasSubstr("| 88.57 | 6.27 |"));
  EXPECT_THAT(Row(md, "ExS2D (paper)"), HasSubstr("| 87.36 | 2.86 |"));
  EXPECT_THAT(md, HasSubstr("per-family numbers were not retrievable"));
  EXPECT_THAT(Row(md, "dual optimal (ours)"), HasSubstr("| 100.0 | 3.00 |"));
  EXPECT_THAT(Row(md, "dual optimal (ours)"), HasSubstr("| 100.00 | 3.00 |"));
  EXPECT_THAT(Row(md, "single-arm (sequential)"), HasSubstr("| 100.00 | 6.00 |"));
  const std::string dag_row = "rounds lower bound, DAG only (two arms that reach everything)";
  EXPECT_THAT(Row(md, dag_row), HasSubstr("| | 3.00 |"));
  // Without physical bounds in the records there is no physical row, and the success table says "-".
  EXPECT_THAT(md, Not(HasSubstr("rounds lower bound, physical")));
  EXPECT_THAT(Row(md, "dual optimal (ours)", "### Steps and bound over"), HasSubstr("3.00 / 3.00 / - (2)"));
}

TEST(MarkdownReportTest, PhysicalBoundsGetTheirOwnRowAndColumn) {
  std::vector<EpisodeRecord> records = SmallRecords();
  for (EpisodeRecord& r : records) r.rounds_physical_bound = 4;
  const std::string md = Render(records, MainConfigs());
  const std::string row = Row(md, "rounds lower bound, physical (each arm's reach, handoffs)");
  EXPECT_THAT(row, HasSubstr("| | 4.00 |"));
  auto columns = [](const std::string& line) { return std::count(line.begin(), line.end(), '|'); };
  EXPECT_EQ(columns(row), columns(Row(md, "Method")));
  EXPECT_THAT(Row(md, "dual optimal (ours)", "### Steps and bound over"),
              HasSubstr("3.00 / 3.00 / 4.00 (2)"));
}

TEST(MarkdownReportTest, RowsHaveTheHeadersColumnCount) {
  const std::string md = Render(SmallRecords(), MainConfigs());
  auto columns = [](const std::string& row) { return std::count(row.begin(), row.end(), '|'); };
  const std::string header = Row(md, "Method");
  ASSERT_FALSE(header.empty());
  for (const char* label : {"single-arm CLIPort (paper)", "ExS2D (paper)", "dual optimal (ours)",
                            "rounds lower bound, DAG only (two arms that reach everything)"}) {
    EXPECT_EQ(columns(Row(md, label)), columns(header)) << label;
  }
}

TEST(MarkdownReportTest, TableTwoComparesAblationsWithTheFullSystem) {
  std::vector<BenchConfig> configs = MainConfigs();
  std::vector<BenchConfig> ablations = *ParseAblations("no_mask", "dual_optimal");
  configs.insert(configs.end(), ablations.begin(), ablations.end());
  const std::string md = Render(SmallRecords(), configs);
  EXPECT_THAT(md, HasSubstr("## Table II"));
  EXPECT_THAT(Row(md, "full: dual optimal (ours)"), HasSubstr("| optimal | adaptive | false | 100.00 |"));
  const std::string no_mask = Row(md, "no mask (mask NONE, optimal)", "## Table II");
  EXPECT_THAT(no_mask, HasSubstr("| optimal | none | false | 0.00 |"));
  EXPECT_THAT(no_mask, HasSubstr("| -100.00 | +0.20 |"));
  // A reason with a pipe does not break the failures table.
  EXPECT_THAT(md, HasSubstr("grasp \\| failed (2)"));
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
