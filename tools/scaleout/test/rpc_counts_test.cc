#include "tools/scaleout/rpc_counts.h"

#include <memory>

#include "common/metrics/metric_registry.h"
#include "common/metrics/metrics_http_server.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::scaleout {
namespace {

using ::testing::HasSubstr;

// The family the RPC metrics interceptor registers (common/metrics/rpc_metrics_interceptor.h).
metrics::MetricFamily<metrics::Counter>& Handled(metrics::MetricRegistry& registry) {
  return registry.AddCounter("exs2d_rpc_server_handled_total", "RPCs handled.",
                             {"grpc_service", "grpc_method", "grpc_type", "grpc_code"});
}

constexpr char kService[] = "exs2d.grounding.v1.GroundingService";

TEST(RpcCountsTest, ScrapesARealMetricsEndpointAndSubtractsBeforeFromAfter) {
  metrics::MetricRegistry registry;
  auto& handled = Handled(registry);
  registry.AddGauge("exs2d_observation_store_size", "Other metrics are skipped.").WithLabels({}).Set(3);
  handled.WithLabels({kService, "GroundSubtask", "unary", "OK"}).Increment(5);
  handled.WithLabels({kService, "DescribeScene", "unary", "OK"}).Increment(1);
  auto server = metrics::MetricsHttpServer::Start(&registry, {});
  ASSERT_TRUE(server.ok()) << server.status();
  const std::string address = "127.0.0.1:" + std::to_string((*server)->port());

  absl::StatusOr<RpcCounts> before = ScrapeRpcCounts(address, absl::Seconds(5));
  ASSERT_TRUE(before.ok()) << before.status();
  EXPECT_EQ((before->at({"GroundSubtask", "OK"})), 5);
  handled.WithLabels({kService, "GroundSubtask", "unary", "OK"}).Increment(120);
  handled.WithLabels({kService, "GroundSubtask", "unary", "FAILED_PRECONDITION"}).Increment(2);
  absl::StatusOr<RpcCounts> after = ScrapeRpcCounts(address, absl::Seconds(5));
  ASSERT_TRUE(after.ok()) << after.status();

  EXPECT_EQ(CountDelta(*before, *after, "GroundSubtask", "OK"), 120);
  EXPECT_EQ(CountDelta(*before, *after, "GroundSubtask"), 122);
  EXPECT_EQ(CountDelta(*before, *after, "DescribeScene"), 0);
  EXPECT_EQ(CountDelta(*before, *after, "ComputeHeightmap"), 0);
}

TEST(RpcCountsTest, RefusesAMalformedSampleNamingTheLine) {
  absl::StatusOr<RpcCounts> counts = ParseRpcCounts(
      "# HELP x\nexs2d_rpc_server_handled_total{grpc_service=\"s\",grpc_method=\"M\",grpc_code=\"OK\"} 3\n"
      "exs2d_rpc_server_handled_total{grpc_service=\"s\",grpc_code=\"OK\"} 4\n");
  ASSERT_EQ(counts.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(counts.status().message(), HasSubstr("metrics line 3"));
  EXPECT_FALSE(
      ParseRpcCounts("exs2d_rpc_server_handled_total{grpc_method=\"M\",grpc_code=\"OK\"} many").ok());
}

TEST(RpcCountsTest, AnEndpointThatDoesNotAnswerIsUnavailable) {
  EXPECT_EQ(ScrapeRpcCounts("127.0.0.1:1", absl::Seconds(1)).status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(ScrapeRpcCounts("no-port", absl::Seconds(1)).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::scaleout
