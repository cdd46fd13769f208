// The bench's markdown report: Table I (SR and Steps per family and macro-average, the paper's published
// averages beside ours), a reward/Cost table, Table II (SR and Cost per ablation), the targets with PASS/FAIL
// and the reason for each shortfall, the per-round overhead per stage, and the failures.
//
// Thread-safety: pure function.
#ifndef EXS2D_TOOLS_BENCH_MARKDOWN_REPORT_H_
#define EXS2D_TOOLS_BENCH_MARKDOWN_REPORT_H_

#include <string>
#include <vector>

#include "tools/bench/run_info.h"
#include "tools/bench/summary.h"
#include "tools/bench/target_check.h"

namespace exs2d::bench {

// The paper's published averages (DESIGN §1; arXiv 2606.19897 abstract): Steps and SR (%).
inline constexpr double kPaperSingleArmSteps = 6.27;
inline constexpr double kPaperSingleArmSuccessRate = 88.57;
inline constexpr double kPaperExs2dSteps = 2.86;
inline constexpr double kPaperExs2dSuccessRate = 87.36;

// "(a) stack-blocks-in-zone" for the four DESIGN §5 families; the name itself otherwise.
std::string FamilyLabel(const std::string& family);

std::string RenderMarkdownReport(const Summary& summary, const std::vector<TargetResult>& targets,
                                 const RunInfo& run);

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_MARKDOWN_REPORT_H_
