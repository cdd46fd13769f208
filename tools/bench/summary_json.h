// summary.json of a bench run: the run description, every configuration's per-family, pooled and macro
// figures (summary.h) and the target verdicts (target_check.h), the paper's Table I and II figures beside
// them ("paper"), and the oracle row of Table II when one is given. Field names follow the structs; units are
// in the names (_s, _ms, _m, _pct). "sr" is the paper's SR (mean partial-credit reward x 100),
// "strict_success_pct" (= the older "success_rate_pct") the share of episodes at reward >= 0.99, "steps" the
// paper's Steps; "mean_rounds" the rounds executed.
//
// Thread-safety: pure function.
#ifndef EXS2D_TOOLS_BENCH_SUMMARY_JSON_H_
#define EXS2D_TOOLS_BENCH_SUMMARY_JSON_H_

#include <optional>
#include <vector>

#include "nlohmann/json.hpp"
#include "tools/bench/markdown_report.h"
#include "tools/bench/run_info.h"
#include "tools/bench/summary.h"
#include "tools/bench/target_check.h"

namespace exs2d::bench {

nlohmann::json SummaryToJson(const Summary& summary, const std::vector<TargetResult>& targets,
                             const RunInfo& run, const std::optional<OracleRow>& oracle = std::nullopt);

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_SUMMARY_JSON_H_
