// Client channels to other ExS2D services, built the same way everywhere (docs/architecture.md §8, §9):
//   - target: "dns:///grounding:50053" (every address the name resolves to, e.g. a k8s headless Service),
//     "ipv4:10.0.0.5:50053,10.0.0.6:50053" (a fixed list; MakeStaticTarget builds one), or "host:port";
//   - load balancing: round_robin over every resolved address (or pick_first);
//   - retries ONLY for the methods the caller lists as idempotent, on UNAVAILABLE, with exponential backoff
//     (gRPC's service-config retryPolicy); every other method is tried once;
//   - TLS with a CA bundle, optional client certificate for mutual TLS, optional server-name override;
//   - bearer token sent as `authorization: Bearer <token>` on every call (a client interceptor, so it works
//     on plaintext channels too -- where it travels in the clear: use TLS across untrusted networks); a call
//     that sets its own authorization metadata keeps it;
//   - keepalive pings (the ExS2D server accepts them down to 10 s) and a receive size limit.
// The service config is ours alone: DNS TXT service configs are ignored.
//
// Create returns INVALID_ARGUMENT (naming the option) for an empty target, a malformed idempotent method
// name, retry numbers out of range, cert without key, unreadable PEM or token files. Deadlines are per call:
// see call_context.h.
//
// Thread-safety: Create is thread-safe; the returned channel is shared and thread-safe.
#ifndef EXS2D_COMMON_CLIENT_CHANNEL_FACTORY_H_
#define EXS2D_COMMON_CLIENT_CHANNEL_FACTORY_H_

#include <grpcpp/channel.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace exs2d {

struct RetryPolicy {
  int max_attempts = 4;  // total attempts including the first, in [2, 5] (gRPC caps at 5)
  absl::Duration initial_backoff = absl::Milliseconds(100);
  absl::Duration max_backoff = absl::Seconds(2);
  double backoff_multiplier = 2.0;  // >= 1
};

struct ChannelTlsOptions {
  bool enabled = false;
  std::string ca_file;    // PEM roots that sign the server certificate; empty = system roots
  std::string cert_file;  // PEM client certificate for mutual TLS (with key_file)
  std::string key_file;
  std::string server_name;  // overrides the name checked against the server certificate
};

struct ChannelOptions {
  std::string target;
  enum class LoadBalancing { kRoundRobin, kPickFirst };
  LoadBalancing load_balancing = LoadBalancing::kRoundRobin;
  // "package.Service/Method" (one method) or "package.Service" (every method of a service that is
  // idempotent as a whole). Only these are retried.
  std::vector<std::string> idempotent_methods;
  RetryPolicy retry;
  ChannelTlsOptions tls;
  std::string bearer_token;                           // sent on every call when not empty
  std::string token_file;                             // alternative: first non-comment line of this file
  absl::Duration keepalive_time = absl::Seconds(30);  // zero = no pings
  absl::Duration keepalive_timeout = absl::Seconds(10);
  int64_t max_receive_message_bytes = 16 * 1024 * 1024;
  absl::Duration default_deadline = absl::Seconds(10);  // for NewClientContext(options) in call_context.h
};

class ChannelFactory final {
 public:
  static absl::StatusOr<std::shared_ptr<grpc::Channel>> Create(const ChannelOptions& options);

  // The service config JSON Create installs (exposed for logs and tests).
  static absl::StatusOr<std::string> BuildServiceConfigJson(const ChannelOptions& options);
};

// "ipv4:a:1,b:2" from {"a:1", "b:2"} (or "ipv6:[::1]:1,..." for bracketed IPv6). INVALID_ARGUMENT for an
// empty list, an address without a port, or a mix of IPv4 and IPv6.
absl::StatusOr<std::string> MakeStaticTarget(const std::vector<std::string>& addresses);

}  // namespace exs2d

#endif  // EXS2D_COMMON_CLIENT_CHANNEL_FACTORY_H_
