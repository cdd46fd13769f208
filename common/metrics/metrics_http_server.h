// Serves a MetricRegistry at GET /metrics over HTTP/1.1, or HTTPS with a certificate (Prometheus text format
// 0.0.4), on a port of its own beside the service's gRPC port, with cpp-httplib (Debian libcpp-httplib-dev,
// built with OpenSSL). Any other path is 404. Extra GET routes can be added before Start (the orchestrator's
// console uses this).
//
//   MetricsHttpOptions options;
//   options.host = "0.0.0.0";
//   options.port = 9464;
//   auto server = MetricsHttpServer::Start(&MetricRegistry::Default(), std::move(options));
//   ...(*server)->port()...   // the bound port; port 0 lets the kernel pick one (tests)
//
// With an authorizer (server.metrics_auth.token_file, common/service), every request, /metrics and the
// console alike, must carry an Authorization header it accepts; any other gets 401 with
// `WWW-Authenticate: Basic realm="exs2d"` (a browser then asks for the token as the password; Prometheus
// sends it as a bearer token or basic_auth password). Over plain HTTP the token crosses the network in clear,
// so the port stays on loopback or behind a network policy; with `tls` (server.metrics_tls, the gRPC server's
// own certificate and key) it is HTTPS and neither the token nor the figures travel in clear
// (docs/reliability.md).
//
// Start returns INVALID_ARGUMENT for a port outside [0, 65535], a null registry, or a TLS certificate or key
// that does not load (naming both files), UNAVAILABLE when the address cannot be bound. Two worker threads
// answer requests; a scrape renders the registry on one of them.
//
// Thread-safety: port() and address() are thread-safe; Stop (also run by the destructor) may be called from
// any thread, more than once.
#ifndef EXS2D_COMMON_METRICS_METRICS_HTTP_SERVER_H_
#define EXS2D_COMMON_METRICS_METRICS_HTTP_SERVER_H_

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "absl/status/statusor.h"
#include "common/metrics/metric_registry.h"

namespace httplib {
class Server;
}

namespace exs2d::metrics {

// An extra route: returns the body and sets `content_type`; `query` holds the URL's query parameters.
struct HttpReply {
  int status = 200;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
};
using HttpHandler = std::function<HttpReply(const std::map<std::string, std::string>& query)>;
// True when a request's Authorization header value (empty when it has none) may be answered.
using HttpAuthorizer = std::function<bool(const std::string& authorization)>;

// HTTPS for the port: PEM certificate chain and private key. Empty: plain HTTP.
struct MetricsTls {
  std::string cert_file;
  std::string key_file;
  bool enabled() const { return !cert_file.empty(); }
};

struct MetricsHttpOptions {
  std::string host = "127.0.0.1";
  int port = 0;  // [0, 65535]; 0: the kernel picks one (tests).
  // Exact paths ("/console") to handlers; "/metrics" is always the registry.
  std::map<std::string, HttpHandler> routes;
  HttpAuthorizer authorize;  // Empty: every request is answered.
  MetricsTls tls;            // Empty: plain HTTP.
};

class MetricsHttpServer final {
 public:
  // `registry` must outlive the server.
  static absl::StatusOr<std::unique_ptr<MetricsHttpServer>> Start(const MetricRegistry* registry,
                                                                  MetricsHttpOptions options);
  ~MetricsHttpServer();

  MetricsHttpServer(const MetricsHttpServer&) = delete;
  MetricsHttpServer& operator=(const MetricsHttpServer&) = delete;

  int port() const { return port_; }
  // "127.0.0.1:<port>"-style address a local client can dial.
  std::string address() const;
  // "https" with a certificate, else "http".
  const char* scheme() const { return tls_ ? "https" : "http"; }

  void Stop();

 private:
  MetricsHttpServer() = default;

  std::string host_;
  int port_ = 0;
  bool tls_ = false;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  std::mutex stop_mutex_;
};

}  // namespace exs2d::metrics

#endif  // EXS2D_COMMON_METRICS_METRICS_HTTP_SERVER_H_
