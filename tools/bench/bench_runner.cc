#include "tools/bench/bench_runner.h"

#include <optional>
#include <thread>
#include <utility>

#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"

namespace exs2d::bench {

std::vector<EpisodeSpec> PlanEpisodes(const std::vector<BenchConfig>& configs,
                                      const std::vector<std::string>& families,
                                      const std::vector<uint64_t>& seeds, const std::string& split) {
  std::vector<EpisodeSpec> plan;
  plan.reserve(configs.size() * families.size() * seeds.size());
  for (uint64_t seed : seeds) {
    for (const std::string& family : families) {
      for (const BenchConfig& config : configs) plan.push_back({config, family, seed, split});
    }
  }
  return plan;
}

absl::StatusOr<std::unique_ptr<BenchRunner>> BenchRunner::Create(Options options, EpisodeFunction run_episode,
                                                                 ProgressFunction progress) {
  if (options.concurrency < 1) return absl::InvalidArgumentError("--concurrency: must be at least 1");
  if (!run_episode) return absl::InvalidArgumentError("bench runner: no episode function");
  return std::unique_ptr<BenchRunner>(
      new BenchRunner(std::move(options), std::move(run_episode), std::move(progress)));
}

BenchRunner::BenchRunner(Options options, EpisodeFunction run_episode, ProgressFunction progress)
    : options_(std::move(options)), run_episode_(std::move(run_episode)), progress_(std::move(progress)) {}

BenchRunner::Result BenchRunner::Run(const std::vector<EpisodeSpec>& plan) {
  const absl::Time deadline = options_.time_budget == absl::InfiniteDuration()
                                  ? absl::InfiniteFuture()
                                  : absl::Now() + options_.time_budget;
  absl::Mutex mutex;
  size_t next = 0;
  int done = 0;
  bool stopped = false;
  std::vector<std::optional<EpisodeRecord>> results(plan.size());

  auto worker = [&] {
    while (true) {
      size_t index;
      {
        absl::MutexLock lock(&mutex);
        if (next >= plan.size()) return;
        const bool interrupted = options_.interrupt != nullptr && options_.interrupt->load();
        if (interrupted || absl::Now() >= deadline) {
          stopped = true;
          return;
        }
        index = next++;
      }
      EpisodeRecord record = run_episode_(plan[index]);
      absl::MutexLock lock(&mutex);
      ++done;
      if (progress_) progress_(done, static_cast<int>(plan.size()), record);
      results[index] = std::move(record);
    }
  };
  const int threads = std::min<int>(options_.concurrency, std::max<int>(1, static_cast<int>(plan.size())));
  std::vector<std::thread> workers;
  workers.reserve(threads);
  for (int i = 0; i < threads; ++i) workers.emplace_back(worker);
  for (std::thread& t : workers) t.join();

  Result result;
  result.stopped_early = stopped;
  for (std::optional<EpisodeRecord>& r : results) {
    if (r.has_value()) result.records.push_back(*std::move(r));
  }
  return result;
}

}  // namespace exs2d::bench
