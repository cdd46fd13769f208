// Runs a list of episodes with bounded concurrency: `concurrency` worker threads each take the next episode
// and call the episode function (the real one is EpisodeClient::Run, one ExecuteTask call in its own sim
// world); results keep the order of the plan. Dispatching stops early when the time budget is spent or the
// interrupt flag is set; episodes already running finish.
//
// PlanEpisodes interleaves the plan seed by seed (every family and configuration of a seed before the next
// seed), so a run stopped early still compares configurations on the same episodes.
//
// Thread-safety: Run() is called from one thread at a time; the progress callback is invoked serialized (one
// call at a time, under the runner's lock) from the worker threads. Errors: Create returns INVALID_ARGUMENT
// for concurrency < 1 or a missing episode function.
#ifndef EXS2D_TOOLS_BENCH_BENCH_RUNNER_H_
#define EXS2D_TOOLS_BENCH_BENCH_RUNNER_H_

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "tools/bench/bench_config.h"
#include "tools/bench/episode_record.h"

namespace exs2d::bench {

struct EpisodeSpec {
  BenchConfig config;
  std::string family;
  uint64_t seed = 0;
  std::string split;  // "train" or "eval".
};

std::vector<EpisodeSpec> PlanEpisodes(const std::vector<BenchConfig>& configs,
                                      const std::vector<std::string>& families,
                                      const std::vector<uint64_t>& seeds, const std::string& split);

class BenchRunner final {
 public:
  using EpisodeFunction = std::function<EpisodeRecord(const EpisodeSpec&)>;
  // done = episodes finished so far (including this one), total = planned.
  using ProgressFunction = std::function<void(int done, int total, const EpisodeRecord& record)>;

  struct Options {
    int concurrency = 4;
    absl::Duration time_budget = absl::InfiniteDuration();  // No new episode starts after it.
    const std::atomic<bool>* interrupt = nullptr;           // Optional: set it to stop dispatching.
  };

  struct Result {
    std::vector<EpisodeRecord> records;  // Episodes that ran, in plan order.
    bool stopped_early = false;
  };

  static absl::StatusOr<std::unique_ptr<BenchRunner>> Create(Options options, EpisodeFunction run_episode,
                                                             ProgressFunction progress);

  Result Run(const std::vector<EpisodeSpec>& plan);

 private:
  BenchRunner(Options options, EpisodeFunction run_episode, ProgressFunction progress);

  Options options_;
  EpisodeFunction run_episode_;
  ProgressFunction progress_;
};

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_BENCH_RUNNER_H_
