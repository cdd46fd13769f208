#include "common/metrics/metric_registry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace exs2d::metrics {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

TEST(MetricRegistryTest, RendersCountersAndGaugesWithHelpTypeAndSortedSeries) {
  MetricRegistry registry;
  MetricFamily<Counter>& tasks = registry.AddCounter("tasks_total", "Tasks finished.", {"status"});
  tasks.WithLabels({"SUCCEEDED"}).Increment();
  tasks.WithLabels({"SUCCEEDED"}).Increment(2);
  tasks.WithLabels({"FAILED"}).Increment();
  tasks.WithLabels({"FAILED"}).Increment(-5);  // ignored: counters never go down
  MetricFamily<Gauge>& depth = registry.AddGauge("queue_depth", "Tasks waiting.");
  depth.Get().Set(4);
  depth.Get().Add(-1.5);

  EXPECT_EQ(registry.Render(),
            "# HELP queue_depth Tasks waiting.\n"
            "# TYPE queue_depth gauge\n"
            "queue_depth 2.5\n"
            "# HELP tasks_total Tasks finished.\n"
            "# TYPE tasks_total counter\n"
            "tasks_total{status=\"FAILED\"} 1\n"
            "tasks_total{status=\"SUCCEEDED\"} 3\n");
}

TEST(MetricRegistryTest, UnlabelledFamiliesShowZeroBeforeFirstUse) {
  MetricRegistry registry;
  registry.AddCounter("restarts_total", "Restarts.");
  EXPECT_THAT(registry.Render(), HasSubstr("\nrestarts_total 0\n"));
}

TEST(MetricRegistryTest, HistogramBucketsAreCumulativeWithInfSumAndCount) {
  MetricRegistry registry;
  MetricFamily<Histogram>& latency =
      registry.AddHistogram("call_seconds", "Call latency.", {"method"}, {0.1, 1.0});
  Histogram& ground = latency.WithLabels({"Ground"});
  ground.Observe(0.05);
  ground.Observe(0.1);  // le is "less than or equal"
  ground.Observe(0.5);
  ground.Observe(7);
  EXPECT_EQ(registry.Render(),
            "# HELP call_seconds Call latency.\n"
            "# TYPE call_seconds histogram\n"
            "call_seconds_bucket{method=\"Ground\",le=\"0.1\"} 2\n"
            "call_seconds_bucket{method=\"Ground\",le=\"1\"} 3\n"
            "call_seconds_bucket{method=\"Ground\",le=\"+Inf\"} 4\n"
            "call_seconds_sum{method=\"Ground\"} 7.65\n"
            "call_seconds_count{method=\"Ground\"} 4\n");
}

TEST(MetricRegistryTest, LabelValuesAndHelpAreEscaped) {
  MetricRegistry registry;
  registry.AddCounter("odd_total", "Odd \\ help\nsecond line.", {"text"})
      .WithLabels({"a \"b\"\\c\nd"})
      .Increment();
  EXPECT_EQ(registry.Render(),
            "# HELP odd_total Odd \\\\ help\\nsecond line.\n"
            "# TYPE odd_total counter\n"
            "odd_total{text=\"a \\\"b\\\"\\\\c\\nd\"} 1\n");
}

TEST(MetricRegistryTest, AddingTheSameFamilyTwiceSharesIt) {
  MetricRegistry registry;
  MetricFamily<Counter>& first = registry.AddCounter("shared_total", "Shared.", {"k"});
  MetricFamily<Counter>& second = registry.AddCounter("shared_total", "Shared.", {"k"});
  EXPECT_EQ(&first, &second);
  first.WithLabels({"v"}).Increment();
  EXPECT_EQ(second.WithLabels({"v"}).value(), 1);
}

TEST(MetricRegistryTest, CallbackGaugesAreReadAtRenderAndRemovedWithTheirHandle) {
  MetricRegistry registry;
  double worlds = 2;
  {
    GaugeCallbackHandle handle =
        registry.AddGaugeCallback("worlds_alive", "Worlds.", {"cell"}, {"sim"}, [&] { return worlds; });
    EXPECT_THAT(registry.Render(), HasSubstr("worlds_alive{cell=\"sim\"} 2\n"));
    worlds = 5;
    EXPECT_THAT(registry.Render(), HasSubstr("worlds_alive{cell=\"sim\"} 5\n"));
    GaugeCallbackHandle moved = std::move(handle);
    EXPECT_THAT(registry.Render(), HasSubstr("worlds_alive{cell=\"sim\"} 5\n"));
  }
  EXPECT_THAT(registry.Render(), Not(HasSubstr("worlds_alive{")));
}

TEST(MetricRegistryTest, ConcurrentIncrementsAreAllCounted) {
  MetricRegistry registry;
  MetricFamily<Counter>& calls = registry.AddCounter("calls_total", "Calls.", {"worker"});
  MetricFamily<Histogram>& seconds = registry.AddHistogram("calls_seconds", "Calls.", {}, {1.0});
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 1000; ++i) {
        calls.WithLabels({"w"}).Increment();
        seconds.Get().Observe(0.5);
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(calls.WithLabels({"w"}).value(), 4000);
  EXPECT_EQ(seconds.Get().snapshot().count, 4000u);
}

using MetricRegistryDeathTest = ::testing::Test;

TEST(MetricRegistryDeathTest, ProgrammingErrorsAbortWithAMessage) {
  MetricRegistry registry;
  registry.AddCounter("once_total", "Once.", {"a"});
  EXPECT_DEATH(registry.AddGauge("once_total", "Once.", {"a"}), "registered twice");
  EXPECT_DEATH(registry.AddCounter("bad-name", "Bad."), "invalid metric name");
  EXPECT_DEATH(registry.AddCounter("ok_total", "Ok.", {"__reserved"}), "invalid label name");
  EXPECT_DEATH(registry.AddCounter("once_total", "Once.", {"a"}).WithLabels({"x", "y"}),
               "2 label values for 1 label names");
  EXPECT_DEATH(registry.AddHistogram("h_seconds", "H.", {}, {1.0, 0.5}), "strictly increasing");
  EXPECT_DEATH(registry.AddHistogram("h2_seconds", "H.", {"le"}, {1.0}), "invalid label name");
}

// promtool (Debian `prometheus` package) is the reference parser and linter for the text format.
TEST(MetricRegistryTest, PromtoolAcceptsTheOutputOfEveryKind) {
  MetricRegistry registry;
  registry.AddCounter("exs2d_test_tasks_total", "Tasks \"done\".", {"status"}).WithLabels({"a\"b\\c\nd"}).Increment();
  registry.AddGauge("exs2d_test_queue_depth", "Queue depth.", {"cell"}).WithLabels({"sim"}).Set(3);
  registry.AddHistogram("exs2d_test_call_seconds", "Latency.", {"method"}, LatencyBucketsSeconds())
      .WithLabels({"Ground"})
      .Observe(0.02);
  GaugeCallbackHandle handle =
      registry.AddGaugeCallback("exs2d_test_worlds", "Worlds.", {}, {}, [] { return 1.0; });
  const std::string path = ::testing::TempDir() + "/exs2d_metrics_promtool.txt";
  {
    std::ofstream out(path);
    out << registry.Render();
  }
  const std::string command = "promtool check metrics < " + path + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[512];
  while (fgets(buffer, sizeof(buffer), pipe) != nullptr) output += buffer;
  const int status = pclose(pipe);
  EXPECT_EQ(status, 0) << "promtool said:\n" << output << "\non:\n" << registry.Render();
}

}  // namespace
}  // namespace exs2d::metrics
