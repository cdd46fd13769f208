// Aggregation of episode records into the figures of the report: per configuration and family, SR as the
// paper defines it (§V-A: the mean partial-credit reward x 100, over every episode), the strict success share
// (percent of episodes with reward >= 0.99), mean reward, Steps by the paper's rule (rounds of a successful
// episode, the single-arm plan's step count of a failed one; EpisodeRecord::PaperSteps) and ours (rounds
// executed), the rounds lower bounds, Cost, retries, single-arm fallbacks, failure reasons, and the per-round
// overhead; and per configuration the macro-average over families (the mean of the per-family figures, as
// the paper's tables).
//
// Per-round overhead (docs/architecture.md §6, issue 8), per episode with rounds > 0, in milliseconds:
//   overhead    = (capture + describe + generate + ground + plan) / rounds — every stage of the closed loop
//                 except arm motion (execute) and simulation scoring (evaluate); capture and describe run
//                 after every round (closed loop), generate once per task (and per replan), amortised over
//                 its rounds.
//   wall_overhead = (wall_time - execute - evaluate) / rounds — the same plus what no stage covers (sim world
//                 creation and reset, task store writes, event streaming).
// Percentiles are over episodes (linear interpolation between order statistics).
//
// Episodes whose call failed (no TaskFinished) count as failures in SR and mean reward but are left out of
// the rounds, bound, Cost and overhead figures, which only exist for finished tasks; `errors` counts them.
//
// Thread-safety: pure functions over values.
#ifndef EXS2D_TOOLS_BENCH_SUMMARY_H_
#define EXS2D_TOOLS_BENCH_SUMMARY_H_

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "tools/bench/bench_config.h"
#include "tools/bench/episode_record.h"

namespace exs2d::bench {

struct GroupStats {
  std::string config;
  std::string family;  // Empty for a configuration's pooled figures.
  int episodes = 0;
  int finished = 0;  // With TaskFinished (the figures below marked "finished" are over these).
  int errors = 0;    // episodes - finished.
  int successes = 0;
  double success_rate_pct = 0.0;  // Strict: percent of episodes with reward >= 0.99.
  double mean_reward = 0.0;
  double sr_paper = 0.0;          // The paper's SR: 100 x mean partial-credit reward, every episode.
  double mean_paper_steps = 0.0;  // The paper's Steps (EpisodeRecord::PaperSteps), every episode.
  int single_arm_planned = 0;     // Episodes whose single-arm plan is known (single_arm_steps > 0).
  double mean_rounds = 0.0;       // finished
  double mean_lower_bound = 0.0;  // finished with a bound > 0
  double rounds_over_bound =
      0.0;  // mean_rounds / mean_lower_bound over finished episodes with a bound; 0 if none
  double at_bound_fraction = 0.0;  // finished episodes with rounds <= bound
  // Over successful episodes with a bound only: a failed episode can stop early, below its bound, so these
  // are the figures the rounds targets compare.
  int success_bounded = 0;
  double success_mean_rounds = 0.0;
  double success_mean_lower_bound = 0.0;
  double success_rounds_over_bound = 0.0;
  // The same with the physical bound (EpisodeRecord::rounds_physical_bound), over the finished (successful)
  // episodes that have one; the success figures only when every successful episode above has one.
  int physical_bounded = 0;
  double mean_physical_bound = 0.0;
  double at_physical_bound_fraction = 0.0;
  bool success_physical = false;
  double success_mean_physical_bound = 0.0;
  double success_rounds_over_physical_bound = 0.0;
  // The same with the analytic-IK reach bound (EpisodeRecord::rounds_reach_bound).
  int reach_bounded = 0;
  double mean_reach_bound = 0.0;
  bool success_reach = false;
  double success_mean_reach_bound = 0.0;
  double success_rounds_over_reach_bound = 0.0;
  double mean_cost_m = 0.0;           // finished
  double mean_retries = 0.0;          // finished
  double mean_fallback_rounds = 0.0;  // finished
  double mean_wall_time_s = 0.0;      // finished
  double mean_motion_time_s = 0.0;    // finished
  int overhead_samples = 0;
  double overhead_p50_ms = 0.0;
  double overhead_p90_ms = 0.0;
  double wall_overhead_p50_ms = 0.0;
  std::map<std::string, double> stage_ms_per_round;  // Mean over episodes of stage seconds / rounds, ms.
  std::vector<std::pair<std::string, int>> failure_reasons;  // Most frequent first.
};

struct MacroStats {
  int families = 0;       // Families with at least one episode.
  bool complete = false;  // Every requested family has episodes.
  double success_rate_pct = 0.0;  // Strict.
  double mean_reward = 0.0;
  double sr_paper = 0.0;  // The paper's SR.
  double mean_paper_steps = 0.0;  // The paper's Steps, over every family with episodes.
  double mean_rounds = 0.0;       // Over families with finished episodes.
  double mean_lower_bound = 0.0;  // Over families with finished episodes with a bound.
  double mean_cost_m = 0.0;
  // Over families with a successful episode with a bound (GroupStats::success_*).
  int success_families = 0;
  double success_mean_rounds = 0.0;
  double success_mean_lower_bound = 0.0;
  // Physical bound: set when every family above has GroupStats::success_physical.
  bool success_physical = false;
  double success_mean_physical_bound = 0.0;
  double mean_physical_bound = 0.0;  // Over families whose finished episodes all have one.
  // Analytic-IK reach bound, the same way.
  bool success_reach = false;
  double success_mean_reach_bound = 0.0;
  double mean_reach_bound = 0.0;
};

struct ConfigSummary {
  BenchConfig config;
  std::vector<GroupStats> families;  // In the requested family order; families without episodes are absent.
  GroupStats pooled;                 // Every episode of the configuration together.
  MacroStats macro;
};

struct Summary {
  std::vector<std::string> families;   // Requested order.
  std::vector<ConfigSummary> configs;  // In the given order; configurations without episodes are absent.

  // nullptr when the configuration has no episodes.
  const ConfigSummary* Find(const std::string& config) const;
  const GroupStats* Find(const std::string& config, const std::string& family) const;
};

// Linear-interpolation percentile, q in [0, 1]; 0 for an empty list.
double Percentile(std::vector<double> values, double q);

// Per-round overhead of one episode, ms (definitions above); 0 when it has no rounds.
double OverheadPerRoundMs(const EpisodeRecord& record);
double WallOverheadPerRoundMs(const EpisodeRecord& record);

GroupStats ComputeGroupStats(const std::vector<const EpisodeRecord*>& records);

// Records whose configuration is not in `configs` or family not in `families` are ignored.
Summary Summarize(const std::vector<EpisodeRecord>& records, const std::vector<BenchConfig>& configs,
                  const std::vector<std::string>& families);

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_SUMMARY_H_
