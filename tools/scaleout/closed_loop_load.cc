#include "tools/scaleout/closed_loop_load.h"

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <utility>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"

namespace exs2d::scaleout {
namespace {

using grounding::v1::GroundingService;
using grounding::v1::GroundSubtaskRequest;
using grounding::v1::GroundSubtaskResponse;

double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + t.tv_usec * 1e-6; };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

// What every lane shares: the budget and the tallies.
struct RunState {
  LoadOptions options;
  const GroundSubtaskRequest* request = nullptr;
  absl::Time deadline;
  std::atomic<int64_t> started{0};

  absl::Mutex mutex;
  int active_lanes ABSL_GUARDED_BY(mutex) = 0;
  LoadResult result ABSL_GUARDED_BY(mutex);
};

// One call in flight on one target, again and again until the budget is spent.
class Lane {
 public:
  Lane(RunState* run, GroundingService::Stub* stub, size_t target)
      : run_(run), stub_(stub), target_(target) {}

  void StartNext() {
    if (run_->started.fetch_add(1) >= run_->options.max_calls || absl::Now() >= run_->deadline) {
      absl::MutexLock lock(&run_->mutex);
      --run_->active_lanes;
      return;
    }
    context_ = std::make_unique<grpc::ClientContext>();
    context_->set_deadline(absl::ToChronoTime(absl::Now() + run_->options.call_timeout));
    response_.Clear();
    start_ = absl::Now();
    stub_->async()->GroundSubtask(context_.get(), run_->request, &response_,
                                  [this](const grpc::Status& status) { OnDone(status); });
  }

 private:
  void OnDone(const grpc::Status& status) {
    const double latency_ms = absl::ToDoubleMilliseconds(absl::Now() - start_);
    {
      absl::MutexLock lock(&run_->mutex);
      LoadResult& result = run_->result;
      TargetCounts& counts = result.per_target[target_];
      if (status.ok()) {
        ++result.ok;
        ++counts.ok;
        result.latency_ms.push_back(latency_ms);
      } else {
        ++result.failed;
        ++counts.failed;
        const std::string key = absl::StrCat(status.error_code(), ": ", status.error_message());
        if (result.errors.count(key) || result.errors.size() < 10) ++result.errors[key];
      }
    }
    StartNext();
  }

  RunState* run_;
  GroundingService::Stub* stub_;
  size_t target_;
  std::unique_ptr<grpc::ClientContext> context_;
  GroundSubtaskResponse response_;
  absl::Time start_;
};

}  // namespace

double Quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double position = std::clamp(q, 0.0, 1.0) * static_cast<double>(sorted.size() - 1);
  const size_t low = static_cast<size_t>(std::floor(position));
  const size_t high = std::min(low + 1, sorted.size() - 1);
  return sorted[low] + (sorted[high] - sorted[low]) * (position - static_cast<double>(low));
}

absl::StatusOr<LoadResult> ClosedLoopLoad::Run(const LoadOptions& options,
                                               const std::vector<LoadTarget>& targets,
                                               const GroundSubtaskRequest& request) {
  if (targets.empty()) return absl::InvalidArgumentError("targets: no target given");
  if (options.in_flight_per_target < 1)
    return absl::InvalidArgumentError("in_flight_per_target: must be >= 1");
  if (options.max_calls < 1) return absl::InvalidArgumentError("max_calls: must be >= 1");
  if (options.max_duration <= absl::ZeroDuration())
    return absl::InvalidArgumentError("max_duration: must be > 0");
  for (const LoadTarget& t : targets) {
    if (t.channel == nullptr)
      return absl::InvalidArgumentError(absl::StrCat("targets: ", t.name, " has no channel"));
  }

  RunState run;
  run.options = options;
  run.request = &request;
  std::vector<std::unique_ptr<GroundingService::Stub>> stubs;
  std::vector<std::unique_ptr<Lane>> lanes;
  {
    absl::MutexLock lock(&run.mutex);
    for (size_t i = 0; i < targets.size(); ++i) {
      run.result.per_target.push_back({targets[i].name, 0, 0});
      stubs.push_back(GroundingService::NewStub(targets[i].channel));
      for (int k = 0; k < options.in_flight_per_target; ++k) {
        lanes.push_back(std::make_unique<Lane>(&run, stubs.back().get(), i));
      }
    }
    run.active_lanes = static_cast<int>(lanes.size());
  }
  const double cpu_start = CpuSeconds();
  const absl::Time start = absl::Now();
  run.deadline = start + options.max_duration;
  for (const std::unique_ptr<Lane>& lane : lanes) lane->StartNext();
  absl::MutexLock lock(&run.mutex);
  run.mutex.Await(absl::Condition(
      +[](int* active) { return *active == 0; }, &run.active_lanes));
  LoadResult result = std::move(run.result);
  result.wall_s = absl::ToDoubleSeconds(absl::Now() - start);
  result.client_cpu_s = CpuSeconds() - cpu_start;
  std::sort(result.latency_ms.begin(), result.latency_ms.end());
  return result;
}

}  // namespace exs2d::scaleout
