// Synthetic episode records for the bench's aggregation tests: no server involved.
#ifndef EXS2D_TOOLS_BENCH_TEST_SYNTHETIC_RECORDS_H_
#define EXS2D_TOOLS_BENCH_TEST_SYNTHETIC_RECORDS_H_

#include <string>
#include <vector>

#include "tools/bench/bench_config.h"
#include "tools/bench/episode_record.h"
#include "tools/bench/run_info.h"

namespace exs2d::bench::testing {

inline EpisodeRecord MakeRecord(const std::string& config, const std::string& family, uint64_t seed,
                                double reward, uint32_t rounds, uint32_t bound, double cost_m = 1.0,
                                double overhead_stage_s = 0.01) {
  EpisodeRecord r;
  r.config = config;
  r.family = family;
  r.seed = seed;
  r.split = "eval";
  r.finished = true;
  r.task_id = "t" + std::to_string(seed);
  r.status = reward >= kSuccessReward ? "SUCCEEDED" : "FAILED";
  r.reward = reward;
  r.reward_available = true;
  r.rounds = rounds;
  r.rounds_lower_bound = bound;
  r.cost_m = cost_m;
  r.subtasks_total = 4;
  r.subtasks_done = reward >= kSuccessReward ? 4 : 3;
  // Each overhead stage takes overhead_stage_s per round; motion 1 s per round.
  for (const std::string& stage : OverheadStageNames()) r.stage_seconds[stage] = overhead_stage_s * rounds;
  r.stage_seconds["execute"] = 1.0 * rounds;
  r.stage_seconds["evaluate"] = 0.05;
  r.wall_time_s = 0.2 + (1.0 + 5 * overhead_stage_s) * rounds + 0.05;
  r.motion_time_s = 1.0 * rounds;
  return r;
}

inline const std::vector<std::string>& Families() {
  static const auto* families = new std::vector<std::string>{"stack-blocks-in-zone", "blocks-in-bowls",
                                                             "symmetric-letters", "assemble-kit"};
  return *families;
}

inline std::vector<BenchConfig> MainConfigs() {
  return *ParseMainModes("sequential,dual_paper_greedy,dual_optimal");
}

// A default-size run description.
inline RunInfo DefaultRun(double wall_time_s = 600.0) {
  RunInfo run;
  run.command = "tools/bench.sh build";
  run.split = "eval";
  run.families = Families();
  for (uint64_t s = 1000; s < 1050; ++s) run.seeds.push_back(s);
  run.configs = {"sequential", "dual_paper_greedy", "dual_optimal"};
  run.main_modes = 3;
  run.concurrency = 4;
  run.episodes_planned = 600;
  run.episodes_run = 600;
  run.wall_time_s = wall_time_s;
  return run;
}

}  // namespace exs2d::bench::testing

#endif  // EXS2D_TOOLS_BENCH_TEST_SYNTHETIC_RECORDS_H_
