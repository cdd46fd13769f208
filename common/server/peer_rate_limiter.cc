#include "common/server/peer_rate_limiter.h"

#include <algorithm>
#include <utility>

#include "absl/strings/strip.h"

namespace exs2d {

PeerRateLimiter::PeerRateLimiter(double rate_per_s, double burst, std::function<absl::Time()> clock)
    : rate_per_s_(rate_per_s), burst_(burst), clock_(std::move(clock)) {}

std::string PeerRateLimiter::PeerHost(absl::string_view grpc_peer) {
  absl::string_view rest = grpc_peer;
  if (absl::ConsumePrefix(&rest, "ipv4:") || absl::ConsumePrefix(&rest, "ipv6:")) {
    const size_t colon = rest.rfind(':');
    if (colon != absl::string_view::npos) return std::string(rest.substr(0, colon));
  }
  return std::string(grpc_peer);
}

PeerRateLimiter::Decision PeerRateLimiter::Take(absl::string_view peer) {
  const std::string host = PeerHost(peer);
  const absl::Time now = clock_();
  absl::MutexLock lock(&mutex_);
  auto it = buckets_.find(host);
  if (it == buckets_.end()) {
    if (buckets_.size() >= kMaxPeers) {
      auto stalest = std::min_element(buckets_.begin(), buckets_.end(), [](const auto& a, const auto& b) {
        return a.second.refilled < b.second.refilled;
      });
      buckets_.erase(stalest);
    }
    Bucket fresh;
    fresh.tokens = burst_;
    fresh.refilled = now;
    it = buckets_.emplace(host, fresh).first;
  }
  Bucket& bucket = it->second;
  bucket.tokens =
      std::min(burst_, bucket.tokens + rate_per_s_ * absl::ToDoubleSeconds(now - bucket.refilled));
  bucket.refilled = now;
  Decision decision;
  decision.allowed = bucket.tokens >= 1.0;
  if (decision.allowed) bucket.tokens -= 1.0;
  decision.refused_total = ++bucket.refused;
  if (now - bucket.last_logged >= kLogInterval) {
    decision.log = true;
    bucket.last_logged = now;
  }
  return decision;
}

}  // namespace exs2d
