// Token buckets per peer, for the calls a server refuses (a missing or wrong bearer token): each peer may be
// refused `burst` times at once and `rate_per_s` times a second after that; beyond, Take() says no and the
// server answers RESOURCE_EXHAUSTED without looking at the call again. A peer is its IP address (the port of
// each connection differs). At most kMaxPeers are tracked; the one seen longest ago is forgotten first, so a
// flood of addresses costs bounded memory. Take() also says when to log: the first refusal of a peer, then at
// most once per kLogInterval, with the count so far (one log line per burst, not per call).
//
// Thread-safety: every method may be called concurrently.
#ifndef EXS2D_COMMON_SERVER_PEER_RATE_LIMITER_H_
#define EXS2D_COMMON_SERVER_PEER_RATE_LIMITER_H_

#include <cstdint>
#include <functional>
#include <map>
#include <string>

#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"

namespace exs2d {

class PeerRateLimiter final {
 public:
  static constexpr size_t kMaxPeers = 4096;
  static constexpr absl::Duration kLogInterval = absl::Seconds(10);

  struct Decision {
    bool allowed = true;         // Within the peer's budget.
    bool log = false;            // Time to log this peer's refusals.
    uint64_t refused_total = 0;  // Refusals of this peer so far, this one included.
  };

  // rate_per_s > 0 and burst >= 1 (the server config bounds them); `clock` is for tests.
  PeerRateLimiter(double rate_per_s, double burst, std::function<absl::Time()> clock = absl::Now);

  // Counts one refusal of `peer` (a gRPC peer string, "ipv4:127.0.0.1:51234", or any other key).
  Decision Take(absl::string_view peer);

  // "ipv4:10.1.2.3:5000" -> "10.1.2.3", "ipv6:[::1]:5000" -> "[::1]"; anything else unchanged.
  static std::string PeerHost(absl::string_view grpc_peer);

 private:
  struct Bucket {
    double tokens = 0.0;
    absl::Time refilled;
    absl::Time last_logged = absl::InfinitePast();
    uint64_t refused = 0;
  };

  const double rate_per_s_;
  const double burst_;
  const std::function<absl::Time()> clock_;
  absl::Mutex mutex_;
  std::map<std::string, Bucket> buckets_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace exs2d

#endif  // EXS2D_COMMON_SERVER_PEER_RATE_LIMITER_H_
