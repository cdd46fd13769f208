// What a bench run was: the request (split, families, seeds, configurations, concurrency, the command line)
// and how it went (episodes run, wall time, whether a time budget stopped it early). Written into
// summary.json and the report so a committed figure says exactly what produced it.
//
// Units: seconds. Thread-safety: plain value.
#ifndef EXS2D_TOOLS_BENCH_RUN_INFO_H_
#define EXS2D_TOOLS_BENCH_RUN_INFO_H_

#include <cstdint>
#include <string>
#include <vector>

namespace exs2d::bench {

// The run issue 8's targets are defined on: evaluation split, 50 episodes per family, the four families and
// the three main modes; its whole wall time must stay within kDefaultRunBudgetS.
inline constexpr int kDefaultEpisodesPerFamily = 50;
inline constexpr int kDefaultFamilyCount = 4;
inline constexpr int kDefaultMainModeCount = 3;
inline constexpr double kDefaultRunBudgetS = 30.0 * 60.0;

// One of the runs a merged run was made from (exs2d_bench --merge, merge.h).
struct MergedShard {
  std::string source;  // Its folder.
  std::string command;
  std::vector<uint64_t> seeds;  // Its planned seeds.
  int episodes_run = 0;
  bool stopped_early = false;
  double wall_time_s = 0.0;
  std::string started_at;
  std::string host;
};

struct RunInfo {
  std::string command;  // The command line that produced the figures.
  std::string split = "eval";
  // The grounding backend the stack ran with (tools/bench.sh --grounder: classical, learned, oracle) and the
  // grounding config file it was given (empty: services/grounding/config.yaml). Empty grounder: unknown
  // (a run from before it was recorded, or exs2d_bench against a stack it did not start).
  std::string grounder;
  std::string grounder_config;
  std::vector<std::string> families;
  std::vector<uint64_t> seeds;                 // The same seeds for every family and configuration.
  std::vector<std::string> configs;            // Configuration names, in run order.
  int main_modes = 0;                          // How many of `configs` are main modes.
  std::string ablation_base = "dual_optimal";  // The full system the ablations start from.
  int concurrency = 1;
  int episodes_planned = 0;
  int episodes_run = 0;
  bool stopped_early = false;  // A time budget or an interrupt ended the run before every episode ran.
  double wall_time_s = 0.0;    // Whole run, including every configuration.
  bool reaggregated = false;   // The figures were computed again from episodes.jsonl (exs2d_bench --from).
  std::string started_at;      // RFC 3339, UTC.
  std::string host;            // e.g. "2 cores".
  // Not empty: the figures are the union of these runs' episodes (exs2d_bench --merge); wall_time_s is the
  // sum of theirs.
  std::vector<MergedShard> merged_from;

  int episodes_per_family() const { return static_cast<int>(seeds.size()); }
};

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_RUN_INFO_H_
