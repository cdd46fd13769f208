// Observes the seconds between its construction and its destruction into a Histogram: the one-line way to
// time a backend call.
//
//   {
//     ScopedTimer timer(latency.WithLabels({"classical", "GroundSubtask"}));
//     result = grounder->GroundSubtask(request);
//   }  // observed here
//
// Thread-safety: one owner; the histogram itself is thread-safe.
#ifndef EXS2D_COMMON_METRICS_SCOPED_TIMER_H_
#define EXS2D_COMMON_METRICS_SCOPED_TIMER_H_

#include <chrono>

#include "common/metrics/metric.h"

namespace exs2d::metrics {

class ScopedTimer final {
 public:
  explicit ScopedTimer(Histogram& histogram) : histogram_(histogram), start_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() {
    histogram_.Observe(std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  Histogram& histogram_;
  const std::chrono::steady_clock::time_point start_;
};

}  // namespace exs2d::metrics

#endif  // EXS2D_COMMON_METRICS_SCOPED_TIMER_H_
