// summary.json of a bench run: the run description, every configuration's per-family, pooled and macro
// figures (summary.h) and the target verdicts (target_check.h). Field names follow the structs; units are in
// the names (_s, _ms, _m, _pct).
//
// Thread-safety: pure function.
#ifndef EXS2D_TOOLS_BENCH_SUMMARY_JSON_H_
#define EXS2D_TOOLS_BENCH_SUMMARY_JSON_H_

#include <vector>

#include "nlohmann/json.hpp"
#include "tools/bench/run_info.h"
#include "tools/bench/summary.h"
#include "tools/bench/target_check.h"

namespace exs2d::bench {

nlohmann::json SummaryToJson(const Summary& summary, const std::vector<TargetResult>& targets,
                             const RunInfo& run);

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_SUMMARY_JSON_H_
