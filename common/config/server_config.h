// The `server:` section every service's config file shares, read into a plain struct. ServerRunner
// (common/server) takes it as is; the log level feeds InitLogging (common/logging).
//
//   server:
//     host: 0.0.0.0                   # listen address
//     port: 50051                     # 0 = any free port (the chosen one is logged and reported)
//     log_level: info                 # trace | debug | info | warn | error | critical | off
//     log_format: text                # text | json (one JSON object per line, context pairs as fields)
//     metrics_port: 0                 # Prometheus /metrics over HTTP(S) on this port; 0 = off, -1 = any free
//     port
//                                     # (printed as "EXS2D_METRICS <host>:<port>" on stdout; tests)
//     max_receive_message_bytes: 16777216
//     max_send_message_bytes: 16777216
//     max_connection_age_s: 0         # 0 = unlimited; k8s: e.g. 300 so clients re-resolve and see new
//     replicas max_connection_age_grace_s: 30  # in-flight calls on an aged connection get this long
//     keepalive_time_s: 60            # server pings idle connections; 0 disables
//     keepalive_timeout_s: 20
//     shutdown_grace_s: 10            # SIGTERM: in-flight calls get this long, then are cancelled
//     shutdown_force_exit_s: 4        # ... and if the process is still shutting down this long after the
//                                     # grace (a handler that ignores cancellation), it exits with code 3
//     tls:
//       cert_file: /etc/exs2d/tls/server.crt   # PEM; setting it turns TLS on
//       key_file: /etc/exs2d/tls/server.key
//       client_ca_file: /etc/exs2d/tls/ca.crt  # PEM; verifies client certificates when given
//       require_client_cert: false             # true = mutual TLS (needs client_ca_file)
//       allowed_client_names: []               # mutual TLS only: a non-health call's client certificate
//                                              # must name one of these (its CN or a DNS SAN), else
//                                              # PERMISSION_DENIED; e.g. [orchestrator-client] on the
//                                              # inner services, so only the orchestrator moves the arms
//     auth:
//       token_file: /etc/exs2d/tokens          # one bearer token per line; setting it turns auth on
//       refused_rate_per_s: 1                  # a peer (IP) refused for its token: after `refused_burst`
//       refused_burst: 20                      # refusals, 1 a second more; beyond, RESOURCE_EXHAUSTED
//     metrics_auth:
//       token_file: /etc/exs2d/metrics-tokens  # one token per line; setting it makes /metrics and the
//                                              # console answer only requests bearing one (Bearer, or
//                                              # Basic with the token as password); a read-only
//                                              # credential, separate from auth.token_file
//     metrics_tls: false               # true: /metrics and the console over HTTPS with tls.cert_file and
//                                      # tls.key_file (needs both and metrics_port)
//
// Every key has an environment override (EXS2D_<SERVICE>_SERVER_PORT, ..._SERVER_TLS_CERT_FILE, ...).
#ifndef EXS2D_COMMON_CONFIG_SERVER_CONFIG_H_
#define EXS2D_COMMON_CONFIG_SERVER_CONFIG_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/config/config_reader.h"

namespace exs2d {

struct ServerTlsConfig {
  std::string cert_file;       // PEM server certificate chain; empty = plaintext
  std::string key_file;        // PEM private key of cert_file
  std::string client_ca_file;  // PEM CA bundle that signs client certificates; empty = none requested
  bool require_client_cert = false;
  // Certificate names (CN or DNS subjectAltName, exact match) allowed to call; empty = any certificate the
  // CA signed. At most kMaxAllowedClientNames entries of 1..253 characters.
  std::vector<std::string> allowed_client_names;

  static constexpr int kMaxAllowedClientNames = 32;

  bool enabled() const { return !cert_file.empty(); }
};

struct ServerConfig {
  std::string host = "0.0.0.0";
  int port = 0;
  std::string log_level = "info";
  std::string log_format = "text";
  int metrics_port = 0;  // 0 = no /metrics server; -1 = a kernel-chosen port
  int64_t max_receive_message_bytes = 16 * 1024 * 1024;
  int64_t max_send_message_bytes = 16 * 1024 * 1024;
  double max_connection_age_s = 0.0;  // 0 = unlimited
  double max_connection_age_grace_s = 30.0;
  double keepalive_time_s = 60.0;  // 0 = no server pings
  double keepalive_timeout_s = 20.0;
  double shutdown_grace_s = 10.0;
  double shutdown_force_exit_s = 4.0;  // after the grace; then the process exits (3) whatever still runs
  ServerTlsConfig tls;
  std::string token_file;  // empty = no bearer-token auth
  std::string metrics_token_file;   // empty = /metrics and the console answer anyone who reaches the port
  bool metrics_tls = false;         // /metrics and the console over HTTPS with tls.cert_file / tls.key_file
  double refused_rate_per_s = 1.0;  // unauthenticated calls refused per peer and second, after the burst
  double refused_burst = 20.0;

  // "host:port" for the listener.
  std::string ListenAddress() const;
};

// Reads `<section>.*` (default "server"); `default_port` applies when no source sets the port.
// INVALID_ARGUMENT naming the key for a bad value or an inconsistent combination (key without cert, mutual
// TLS without a client CA, a log level spdlog does not know).
absl::StatusOr<ServerConfig> ReadServerConfig(ConfigReader& reader, int default_port,
                                              absl::string_view section = "server");

}  // namespace exs2d

#endif  // EXS2D_COMMON_CONFIG_SERVER_CONFIG_H_
