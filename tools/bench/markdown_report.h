// The bench's markdown report: Table I in the paper's definitions (SR = mean partial-credit reward x 100,
// Steps with failed episodes counted by their single-arm plan) with the paper's four rows per family beside
// ours, the same with our definitions (strict success share, rounds executed) and the rounds bounds, a
// reward/Cost table, Table II (SR and Cost per ablation, the paper's figures beside them, and the oracle row
// when an oracle run is given), the targets with PASS/FAIL and the reason for each shortfall, the per-round
// overhead per stage, and the failures. The grounder of the run is named in the header.
//
// Thread-safety: pure function.
#ifndef EXS2D_TOOLS_BENCH_MARKDOWN_REPORT_H_
#define EXS2D_TOOLS_BENCH_MARKDOWN_REPORT_H_

#include <optional>
#include <string>
#include <vector>

#include "tools/bench/run_info.h"
#include "tools/bench/summary.h"
#include "tools/bench/target_check.h"

namespace exs2d::bench {

// The paper's published macro figures (paper_tables.h has every row): Steps and SR.
inline constexpr double kPaperSingleArmSteps = 6.27;
inline constexpr double kPaperSingleArmSuccessRate = 88.57;
inline constexpr double kPaperExs2dSteps = 2.86;
inline constexpr double kPaperExs2dSuccessRate = 87.36;

// Table II's "with oracle (perfect upstream predictions)" row: the ablation base's episodes of another run
// made with the oracle grounder (exs2d_bench --oracle_from=DIR).
struct OracleRow {
  ConfigSummary summary;  // The base configuration's figures in that run.
  std::string source;     // Where its episodes came from (DIR/episodes.jsonl).
  std::string grounder;   // The grounder its records name ("oracle" expected; empty when unrecorded).
};

// "(a) stack-blocks-in-zone" for the four docs/architecture.md §5 families; the name itself otherwise.
std::string FamilyLabel(const std::string& family);

std::string RenderMarkdownReport(const Summary& summary, const std::vector<TargetResult>& targets,
                                 const RunInfo& run, const std::optional<OracleRow>& oracle = std::nullopt);

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_MARKDOWN_REPORT_H_
