// A set of named metric families (counters, gauges, histograms, each with fixed label names) rendered as the
// Prometheus text exposition format, version 0.0.4 (what /metrics answers; see metrics_http_server.h). The
// format is written by hand (text_format.h says why).
//
//   MetricRegistry& registry = MetricRegistry::Default();
//   static MetricFamily<Counter>& outcomes =
//       registry.AddCounter("exs2d_tasks_finished_total", "Tasks finished, by final status.", {"status"});
//   outcomes.WithLabels({"SUCCEEDED"}).Increment();
//   static MetricFamily<Histogram>& latency = registry.AddHistogram(
//       "exs2d_grounding_seconds", "Grounding latency.", {"backend"}, LatencyBucketsSeconds());
//   latency.WithLabels({"classical"}).Observe(0.012);
//
// Adding a family whose name is already registered returns the existing family when its type, label names
// (and buckets) are the same -- so two service objects in one test process share it -- and aborts with a
// message otherwise, as it does for an invalid metric or label name, a wrong number of label values, or
// bad buckets: those are bugs in the program, never input. Families and series are never removed (their
// references stay valid for the registry's lifetime), except callback gauges, which live as long as the
// handle AddGaugeCallback returns.
//
// Render() lists families by name and series by label values, so the output is deterministic.
//
// Thread-safety: all methods are thread-safe. Gauge callbacks run during Render() under the registry's lock:
// they must be quick and must not use the registry.
#ifndef EXS2D_COMMON_METRICS_METRIC_REGISTRY_H_
#define EXS2D_COMMON_METRICS_METRIC_REGISTRY_H_

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common/metrics/metric.h"

namespace exs2d::metrics {

class MetricRegistry;

// One family's series, one per label-value tuple, created on first use.
template <typename Metric>
class MetricFamily final {
 public:
  // The series for `label_values` (one value per label name, in order); aborts on a wrong count.
  Metric& WithLabels(const std::vector<std::string>& label_values);
  // The series of a family without labels.
  Metric& Get() { return WithLabels({}); }

  const std::string& name() const { return name_; }
  const std::vector<std::string>& label_names() const { return label_names_; }

 private:
  friend class MetricRegistry;
  MetricFamily(std::string name, std::vector<std::string> label_names,
               std::function<std::unique_ptr<Metric>()> make)
      : name_(std::move(name)), label_names_(std::move(label_names)), make_(std::move(make)) {}

  const std::string name_;
  const std::vector<std::string> label_names_;
  const std::function<std::unique_ptr<Metric>()> make_;
  mutable std::mutex mutex_;
  std::map<std::vector<std::string>, std::unique_ptr<Metric>> series_;  // guarded by mutex_

  template <typename Visit>
  void ForEach(const Visit& visit) const {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [labels, metric] : series_) visit(labels, *metric);
  }
};

// Keeps a callback gauge registered; destroying it removes the series.
class GaugeCallbackHandle final {
 public:
  GaugeCallbackHandle() = default;
  ~GaugeCallbackHandle();
  GaugeCallbackHandle(GaugeCallbackHandle&& other) noexcept;
  GaugeCallbackHandle& operator=(GaugeCallbackHandle&& other) noexcept;
  GaugeCallbackHandle(const GaugeCallbackHandle&) = delete;
  GaugeCallbackHandle& operator=(const GaugeCallbackHandle&) = delete;

 private:
  friend class MetricRegistry;
  GaugeCallbackHandle(MetricRegistry* registry, uint64_t id) : registry_(registry), id_(id) {}
  MetricRegistry* registry_ = nullptr;
  uint64_t id_ = 0;
};

class MetricRegistry final {
 public:
  MetricRegistry() = default;
  MetricRegistry(const MetricRegistry&) = delete;
  MetricRegistry& operator=(const MetricRegistry&) = delete;

  // The process-wide registry every service's /metrics serves.
  static MetricRegistry& Default();

  MetricFamily<Counter>& AddCounter(const std::string& name, const std::string& help,
                                    const std::vector<std::string>& label_names = {});
  MetricFamily<Gauge>& AddGauge(const std::string& name, const std::string& help,
                                const std::vector<std::string>& label_names = {});
  MetricFamily<Histogram>& AddHistogram(const std::string& name, const std::string& help,
                                        const std::vector<std::string>& label_names,
                                        const std::vector<double>& upper_bounds);

  // A gauge series whose value `read` returns at every Render() (store size, worlds alive). Several
  // callbacks may share a name when their label values differ.
  [[nodiscard]] GaugeCallbackHandle AddGaugeCallback(const std::string& name, const std::string& help,
                                                     const std::vector<std::string>& label_names,
                                                     const std::vector<std::string>& label_values,
                                                     std::function<double()> read);

  std::string Render() const;

 private:
  friend class GaugeCallbackHandle;
  enum class Type { kCounter, kGauge, kHistogram, kCallbackGauge };
  struct Callback {
    std::vector<std::string> label_values;
    std::function<double()> read;
  };
  struct Family {
    Type type;
    std::string help;
    std::vector<std::string> label_names;
    std::vector<double> upper_bounds;  // histograms
    std::unique_ptr<MetricFamily<Counter>> counters;
    std::unique_ptr<MetricFamily<Gauge>> gauges;
    std::unique_ptr<MetricFamily<Histogram>> histograms;
    std::map<uint64_t, Callback> callbacks;  // callback gauges, by handle id
  };

  Family& FindOrAdd(const std::string& name, const std::string& help, Type type,
                    const std::vector<std::string>& label_names, const std::vector<double>& upper_bounds);
  void RemoveCallback(uint64_t id);

  mutable std::mutex mutex_;
  std::map<std::string, Family> families_;       // guarded by mutex_
  std::map<uint64_t, std::string> callback_names_;  // guarded by mutex_; handle id -> family name
  uint64_t next_callback_id_ = 1;                 // guarded by mutex_
};

[[noreturn]] void MetricsUsageError(const std::string& message);

template <typename Metric>
Metric& MetricFamily<Metric>::WithLabels(const std::vector<std::string>& label_values) {
  if (label_values.size() != label_names_.size()) {
    MetricsUsageError("metric " + name_ + ": " + std::to_string(label_values.size()) +
                      " label values for " + std::to_string(label_names_.size()) + " label names");
  }
  std::lock_guard<std::mutex> lock(mutex_);
  std::unique_ptr<Metric>& slot = series_[label_values];
  if (slot == nullptr) slot = make_();
  return *slot;
}

}  // namespace exs2d::metrics

#endif  // EXS2D_COMMON_METRICS_METRIC_REGISTRY_H_
