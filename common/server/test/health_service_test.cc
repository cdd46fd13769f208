#include "common/server/health_service.h"

#include <gtest/gtest.h>

namespace exs2d {
namespace {

TEST(HealthServiceTest, EveryNameStartsNotServing) {
  HealthService health({"a.A", "b.B"});
  EXPECT_FALSE(*health.IsServing(""));
  EXPECT_FALSE(*health.IsServing("a.A"));
  EXPECT_FALSE(*health.IsServing("b.B"));
  EXPECT_EQ(health.IsServing("c.C").status().code(), absl::StatusCode::kNotFound);
}

TEST(HealthServiceTest, NamesChangeIndependently) {
  HealthService health({"a.A", "b.B"});
  ASSERT_TRUE(health.SetServingStatus("a.A", true).ok());
  EXPECT_TRUE(*health.IsServing("a.A"));
  EXPECT_FALSE(*health.IsServing("b.B"));
  EXPECT_FALSE(*health.IsServing(""));
  EXPECT_EQ(health.SetServingStatus("c.C", true).code(), absl::StatusCode::kNotFound);
  health.SetAllServing(true);
  EXPECT_TRUE(*health.IsServing(""));
  EXPECT_TRUE(*health.IsServing("b.B"));
}

TEST(HealthServiceTest, ShutdownIsFinal) {
  HealthService health({"a.A"});
  health.SetAllServing(true);
  health.Shutdown();
  EXPECT_FALSE(*health.IsServing(""));
  EXPECT_FALSE(*health.IsServing("a.A"));
  EXPECT_TRUE(health.SetServingStatus("a.A", true).ok());
  health.SetAllServing(true);
  EXPECT_FALSE(*health.IsServing("a.A"));
}

}  // namespace
}  // namespace exs2d
