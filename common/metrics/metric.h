// The three value kinds a MetricRegistry (metric_registry.h) holds, one object per labelled series:
//   Counter   - only goes up (requests, outcomes); Increment by a non-negative amount.
//   Gauge     - goes up and down (worlds alive, queue depth); Set / Add.
//   Histogram - counts observations into fixed upper-bound buckets (latencies in seconds) plus sum and count,
//               the shape Prometheus' histogram_quantile() reads.
// They are small enough to live in one header; each is a value holder only -- names, labels and rendering are
// the registry's job.
//
// Thread-safety: every method is thread-safe (atomics for Counter and Gauge, a mutex for Histogram).
#ifndef EXS2D_COMMON_METRICS_METRIC_H_
#define EXS2D_COMMON_METRICS_METRIC_H_

#include <atomic>
#include <cstdint>
#include <mutex>
#include <vector>

namespace exs2d::metrics {

class Counter final {
 public:
  // Negative or NaN amounts are ignored: a counter never goes down.
  void Increment(double amount = 1.0);
  double value() const { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<double> value_{0.0};
};

class Gauge final {
 public:
  void Set(double value) { value_.store(value, std::memory_order_relaxed); }
  void Add(double amount);
  double value() const { return value_.load(std::memory_order_relaxed); }

 private:
  std::atomic<double> value_{0.0};
};

class Histogram final {
 public:
  struct Snapshot {
    std::vector<double> upper_bounds;       // finite, increasing; +Inf is implied
    std::vector<uint64_t> cumulative;       // observations <= upper_bounds[i]; size = upper_bounds.size()
    uint64_t count = 0;                     // every observation (the +Inf bucket)
    double sum = 0.0;
  };

  // `upper_bounds` must be finite and strictly increasing (MetricRegistry checks before building one).
  explicit Histogram(std::vector<double> upper_bounds);

  // NaN is ignored.
  void Observe(double value);
  Snapshot snapshot() const;

 private:
  const std::vector<double> upper_bounds_;
  mutable std::mutex mutex_;
  std::vector<uint64_t> bucket_counts_;  // guarded by mutex_; non-cumulative, one per bound
  uint64_t count_ = 0;                   // guarded by mutex_
  double sum_ = 0.0;                     // guarded by mutex_
};

// Latency buckets in seconds, 1 ms .. 60 s: RPCs, stages, model calls.
std::vector<double> LatencyBucketsSeconds();
// Buckets for small counts (rounds per task): 1, 2, ..., 10, 15, 20, 30.
std::vector<double> SmallCountBuckets();

}  // namespace exs2d::metrics

#endif  // EXS2D_COMMON_METRICS_METRIC_H_
