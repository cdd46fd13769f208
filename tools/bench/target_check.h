// Issue 8's targets, checked on a run's summary, each with a verdict and, when it falls short, why — written
// from the numbers (which families miss, which stage dominates, how many fallbacks and retries), so the
// generated report explains itself.
//
//   rounds_vs_bound       dual_optimal macro Steps <= 1.05 x its macro rounds lower bound
//   rounds_vs_sequential  dual_optimal macro Steps <= 1.05 x 0.57 x sequential macro Steps
//   paper_greedy          dual_paper_greedy beside them (INFO: no target of its own)
//   sr_dual_optimal       dual_optimal macro SR >= sequential macro SR - 1 point
//   sr_dual_paper_greedy  the same for dual_paper_greedy
//   overhead_p50          dual_optimal per-round overhead p50 <= 100 ms (definition in summary.h)
//   run_time              the default run (4 families x 50 episodes x 3 main modes) within 30 minutes; for
//                         any other run the wall time is scaled to the default run's episode count
//
// A target whose configurations were not run is NOT_MEASURED. Thread-safety: pure functions.
#ifndef EXS2D_TOOLS_BENCH_TARGET_CHECK_H_
#define EXS2D_TOOLS_BENCH_TARGET_CHECK_H_

#include <string>
#include <vector>

#include "tools/bench/run_info.h"
#include "tools/bench/summary.h"

namespace exs2d::bench {

inline constexpr double kBoundTolerance = 1.05;
inline constexpr double kExpectedSequentialRatio = 0.57;
inline constexpr double kSuccessRateMarginPoints = 1.0;
inline constexpr double kOverheadP50BudgetMs = 100.0;

enum class Verdict { kPass, kFail, kNotMeasured, kInfo };

std::string VerdictName(Verdict verdict);  // "PASS", "FAIL", "NOT MEASURED", "INFO".

struct TargetResult {
  std::string id;        // e.g. "rounds_vs_bound".
  std::string target;    // What is required, in words and numbers.
  std::string measured;  // What this run measured.
  Verdict verdict = Verdict::kNotMeasured;
  std::string why;  // For FAIL and NOT_MEASURED: the reason read from the numbers; otherwise detail or empty.
};

std::vector<TargetResult> CheckTargets(const Summary& summary, const RunInfo& run);

// Empty when the run matches the conditions the targets are defined on (evaluation split, 50 episodes per
// family, the four families); otherwise a sentence saying how it differs.
std::string TargetConditionsNote(const RunInfo& run);

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_TARGET_CHECK_H_
