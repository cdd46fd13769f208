// PeerRateLimiter: per-address token buckets for refused calls, bounded memory, throttled log decisions.
#include "common/server/peer_rate_limiter.h"

#include <gtest/gtest.h>

#include <string>

#include "absl/strings/str_cat.h"

namespace exs2d {
namespace {

TEST(PeerRateLimiterTest, PeerHostDropsThePort) {
  EXPECT_EQ(PeerRateLimiter::PeerHost("ipv4:10.1.2.3:5000"), "10.1.2.3");
  EXPECT_EQ(PeerRateLimiter::PeerHost("ipv6:[::1]:41234"), "[::1]");
  EXPECT_EQ(PeerRateLimiter::PeerHost("unix:/tmp/socket"), "unix:/tmp/socket");
}

TEST(PeerRateLimiterTest, ABurstThenTheRateAndEachAddressHasItsOwnBudget) {
  absl::Time now = absl::FromUnixSeconds(1000);
  PeerRateLimiter limiter(/*rate_per_s=*/2.0, /*burst=*/3.0, [&] { return now; });
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(limiter.Take("ipv4:10.0.0.1:1000").allowed) << i;
  // Another connection of the same host shares the bucket; another host does not.
  EXPECT_FALSE(limiter.Take("ipv4:10.0.0.1:2000").allowed);
  EXPECT_TRUE(limiter.Take("ipv4:10.0.0.2:1000").allowed);
  now += absl::Milliseconds(500);  // One token back at 2 per second.
  EXPECT_TRUE(limiter.Take("ipv4:10.0.0.1:1000").allowed);
  EXPECT_FALSE(limiter.Take("ipv4:10.0.0.1:1000").allowed);
  now += absl::Seconds(60);  // Never more than the burst.
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(limiter.Take("ipv4:10.0.0.1:1000").allowed) << i;
  EXPECT_FALSE(limiter.Take("ipv4:10.0.0.1:1000").allowed);
}

TEST(PeerRateLimiterTest, LogsTheFirstRefusalThenAtMostEveryIntervalWithTheCount) {
  absl::Time now = absl::FromUnixSeconds(1000);
  PeerRateLimiter limiter(1.0, 100.0, [&] { return now; });
  PeerRateLimiter::Decision first = limiter.Take("ipv4:10.0.0.1:1");
  EXPECT_TRUE(first.log);
  EXPECT_EQ(first.refused_total, 1u);
  EXPECT_FALSE(limiter.Take("ipv4:10.0.0.1:1").log);
  now += PeerRateLimiter::kLogInterval;
  PeerRateLimiter::Decision later = limiter.Take("ipv4:10.0.0.1:1");
  EXPECT_TRUE(later.log);
  EXPECT_EQ(later.refused_total, 3u);
}

TEST(PeerRateLimiterTest, AFloodOfAddressesIsBounded) {
  absl::Time now = absl::FromUnixSeconds(1000);
  PeerRateLimiter limiter(1.0, 1.0, [&] { return now; });
  EXPECT_TRUE(limiter.Take("ipv4:10.9.9.9:1").allowed);
  EXPECT_FALSE(limiter.Take("ipv4:10.9.9.9:1").allowed);
  for (size_t i = 0; i < PeerRateLimiter::kMaxPeers; ++i) {
    now += absl::Microseconds(1);
    limiter.Take(absl::StrCat("ipv4:10.1.", i / 256, ".", i % 256, ":1"));
  }
  // The stalest address was forgotten: it starts again with a full burst.
  EXPECT_TRUE(limiter.Take("ipv4:10.9.9.9:1").allowed);
}

}  // namespace
}  // namespace exs2d
