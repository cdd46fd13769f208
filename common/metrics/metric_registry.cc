#include "common/metrics/metric_registry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/metrics/text_format.h"

namespace exs2d::metrics {
namespace {

const char* TypeName(bool histogram, bool counter) {
  if (histogram) return "histogram";
  return counter ? "counter" : "gauge";
}

// `{a="x",b="y"}` (with `extra` appended, e.g. le="0.5"); empty when there is nothing to show.
std::string LabelBlock(const std::vector<std::string>& names, const std::vector<std::string>& values,
                       const std::string& extra = "") {
  std::vector<std::string> pairs;
  pairs.reserve(names.size() + 1);
  for (std::size_t i = 0; i < names.size(); ++i) {
    pairs.push_back(absl::StrCat(names[i], "=\"", EscapeLabelValue(values[i]), "\""));
  }
  if (!extra.empty()) pairs.push_back(extra);
  if (pairs.empty()) return "";
  return absl::StrCat("{", absl::StrJoin(pairs, ","), "}");
}

void AppendHeader(const std::string& name, const std::string& help, const char* type, std::string* out) {
  absl::StrAppend(out, "# HELP ", name, " ", EscapeHelp(help), "\n# TYPE ", name, " ", type, "\n");
}

}  // namespace

void MetricsUsageError(const std::string& message) {
  std::fprintf(stderr, "metrics: %s\n", message.c_str());
  std::abort();
}

MetricRegistry& MetricRegistry::Default() {
  static MetricRegistry* registry = new MetricRegistry();  // never destroyed: used until exit
  return *registry;
}

MetricRegistry::Family& MetricRegistry::FindOrAdd(const std::string& name, const std::string& help, Type type,
                                                  const std::vector<std::string>& label_names,
                                                  const std::vector<double>& upper_bounds) {
  if (!IsValidMetricName(name)) MetricsUsageError(absl::StrCat("invalid metric name '", name, "'"));
  for (const std::string& label : label_names) {
    if (!IsValidLabelName(label) || (type == Type::kHistogram && label == "le")) {
      MetricsUsageError(absl::StrCat("metric ", name, ": invalid label name '", label, "'"));
    }
  }
  auto it = families_.find(name);
  if (it != families_.end()) {
    const Family& existing = it->second;
    if (existing.type != type || existing.label_names != label_names || existing.upper_bounds != upper_bounds) {
      MetricsUsageError(absl::StrCat("metric ", name, " registered twice with different type, labels or buckets"));
    }
    return it->second;
  }
  Family& family = families_[name];
  family.type = type;
  family.help = help;
  family.label_names = label_names;
  family.upper_bounds = upper_bounds;
  return family;
}

MetricFamily<Counter>& MetricRegistry::AddCounter(const std::string& name, const std::string& help,
                                                  const std::vector<std::string>& label_names) {
  std::lock_guard<std::mutex> lock(mutex_);
  Family& family = FindOrAdd(name, help, Type::kCounter, label_names, {});
  if (family.counters == nullptr) {
    family.counters.reset(
        new MetricFamily<Counter>(name, label_names, [] { return std::make_unique<Counter>(); }));
    if (label_names.empty()) family.counters->Get();  // shown as 0 before the first increment
  }
  return *family.counters;
}

MetricFamily<Gauge>& MetricRegistry::AddGauge(const std::string& name, const std::string& help,
                                              const std::vector<std::string>& label_names) {
  std::lock_guard<std::mutex> lock(mutex_);
  Family& family = FindOrAdd(name, help, Type::kGauge, label_names, {});
  if (family.gauges == nullptr) {
    family.gauges.reset(new MetricFamily<Gauge>(name, label_names, [] { return std::make_unique<Gauge>(); }));
    if (label_names.empty()) family.gauges->Get();
  }
  return *family.gauges;
}

MetricFamily<Histogram>& MetricRegistry::AddHistogram(const std::string& name, const std::string& help,
                                                      const std::vector<std::string>& label_names,
                                                      const std::vector<double>& upper_bounds) {
  if (upper_bounds.empty()) MetricsUsageError(absl::StrCat("histogram ", name, ": no buckets"));
  for (std::size_t i = 0; i < upper_bounds.size(); ++i) {
    if (!std::isfinite(upper_bounds[i]) || (i > 0 && !(upper_bounds[i] > upper_bounds[i - 1]))) {
      MetricsUsageError(absl::StrCat("histogram ", name, ": buckets must be finite and strictly increasing"));
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  Family& family = FindOrAdd(name, help, Type::kHistogram, label_names, upper_bounds);
  if (family.histograms == nullptr) {
    family.histograms.reset(new MetricFamily<Histogram>(
        name, label_names, [upper_bounds] { return std::make_unique<Histogram>(upper_bounds); }));
    if (label_names.empty()) family.histograms->Get();
  }
  return *family.histograms;
}

GaugeCallbackHandle MetricRegistry::AddGaugeCallback(const std::string& name, const std::string& help,
                                                     const std::vector<std::string>& label_names,
                                                     const std::vector<std::string>& label_values,
                                                     std::function<double()> read) {
  if (label_values.size() != label_names.size()) {
    MetricsUsageError(absl::StrCat("metric ", name, ": label values do not match label names"));
  }
  std::lock_guard<std::mutex> lock(mutex_);
  Family& family = FindOrAdd(name, help, Type::kCallbackGauge, label_names, {});
  const uint64_t id = next_callback_id_++;
  family.callbacks[id] = Callback{label_values, std::move(read)};
  callback_names_[id] = name;
  return GaugeCallbackHandle(this, id);
}

void MetricRegistry::RemoveCallback(uint64_t id) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto name = callback_names_.find(id);
  if (name == callback_names_.end()) return;
  auto family = families_.find(name->second);
  if (family != families_.end()) family->second.callbacks.erase(id);
  callback_names_.erase(name);
}

std::string MetricRegistry::Render() const {
  std::string out;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& [name, family] : families_) {
    const std::vector<std::string>& names = family.label_names;
    switch (family.type) {
      case Type::kCounter:
        AppendHeader(name, family.help, TypeName(false, true), &out);
        family.counters->ForEach([&](const std::vector<std::string>& values, const Counter& counter) {
          absl::StrAppend(&out, name, LabelBlock(names, values), " ", FormatSampleValue(counter.value()), "\n");
        });
        break;
      case Type::kGauge:
        AppendHeader(name, family.help, TypeName(false, false), &out);
        family.gauges->ForEach([&](const std::vector<std::string>& values, const Gauge& gauge) {
          absl::StrAppend(&out, name, LabelBlock(names, values), " ", FormatSampleValue(gauge.value()), "\n");
        });
        break;
      case Type::kCallbackGauge: {
        AppendHeader(name, family.help, TypeName(false, false), &out);
        std::vector<const Callback*> sorted;
        for (const auto& [id, callback] : family.callbacks) sorted.push_back(&callback);
        std::stable_sort(sorted.begin(), sorted.end(), [](const Callback* a, const Callback* b) {
          return a->label_values < b->label_values;
        });
        for (const Callback* callback : sorted) {
          absl::StrAppend(&out, name, LabelBlock(names, callback->label_values), " ",
                          FormatSampleValue(callback->read()), "\n");
        }
        break;
      }
      case Type::kHistogram:
        AppendHeader(name, family.help, TypeName(true, false), &out);
        family.histograms->ForEach([&](const std::vector<std::string>& values, const Histogram& histogram) {
          const Histogram::Snapshot snapshot = histogram.snapshot();
          for (std::size_t i = 0; i < snapshot.upper_bounds.size(); ++i) {
            absl::StrAppend(&out, name, "_bucket",
                            LabelBlock(names, values,
                                       absl::StrCat("le=\"", FormatSampleValue(snapshot.upper_bounds[i]), "\"")),
                            " ", snapshot.cumulative[i], "\n");
          }
          absl::StrAppend(&out, name, "_bucket", LabelBlock(names, values, "le=\"+Inf\""), " ", snapshot.count,
                          "\n");
          absl::StrAppend(&out, name, "_sum", LabelBlock(names, values), " ", FormatSampleValue(snapshot.sum),
                          "\n");
          absl::StrAppend(&out, name, "_count", LabelBlock(names, values), " ", snapshot.count, "\n");
        });
        break;
    }
  }
  return out;
}

GaugeCallbackHandle::~GaugeCallbackHandle() {
  if (registry_ != nullptr) registry_->RemoveCallback(id_);
}

GaugeCallbackHandle::GaugeCallbackHandle(GaugeCallbackHandle&& other) noexcept
    : registry_(std::exchange(other.registry_, nullptr)), id_(other.id_) {}

GaugeCallbackHandle& GaugeCallbackHandle::operator=(GaugeCallbackHandle&& other) noexcept {
  if (this != &other) {
    if (registry_ != nullptr) registry_->RemoveCallback(id_);
    registry_ = std::exchange(other.registry_, nullptr);
    id_ = other.id_;
  }
  return *this;
}

}  // namespace exs2d::metrics
