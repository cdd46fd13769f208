// The start-up and serving sequence every ExS2D service binary shares, so each main.cc only builds its own
// backend and service:
//
//   int main(int argc, char** argv) {
//     exs2d::ServiceMain service("grounding", "ExS2D grounding service (SA-Map)", /*default_port=*/50052,
//                                argc, argv);               // flags, config file, server section, logging
//     absl::StatusOr<GroundingConfig> config = ReadGroundingConfig(service.config());
//     service.ExitIfError(config.status());                  // a bad config exits 2 naming the key
//     service.CheckAllKeysUsed();                            // typos in the file are errors too
//     ...build the backend and the service implementation...
//     return service.Serve({exs2d::BindService<exs2d::grounding::v1::GroundingService>(&impl)},
//                          [&] { return backend->WaitUntilReady(); });
//   }
//
// Serve binds, prints "EXS2D_LISTENING <host>:<port>" on stdout (tests and tools learn the port from it),
// keeps health NOT_SERVING until `ready` returns OK, then waits for SIGTERM/SIGINT and shuts down gracefully.
// Every call is counted and timed by the RPC metrics interceptor (common/metrics); with server.metrics_port set,
// Serve first starts the /metrics HTTP server and prints "EXS2D_METRICS <host>:<port>" (the metrics server
// also answers the routes given to AddHttpRoute, e.g. the orchestrator's console).
//
// Thread-safety: start-up only, on the main thread.
#ifndef EXS2D_COMMON_SERVICE_SERVICE_MAIN_H_
#define EXS2D_COMMON_SERVICE_SERVICE_MAIN_H_

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "common/config/config_reader.h"
#include "common/config/server_config.h"
#include "common/metrics/metrics_http_server.h"
#include "common/server/server_runner.h"
#include "common/server/shutdown_signal.h"

namespace exs2d {

class ServiceMain final {
 public:
  // Installs the shutdown signal handling (before any thread exists), parses the command line, loads the
  // config and its server section and starts logging. Exits with code 2 and the key on a bad config.
  ServiceMain(std::string service_name, absl::string_view usage, int default_port, int argc, char** argv);

  ConfigReader& config() { return *reader_; }
  const ServerConfig& server_config() const { return server_; }
  const std::string& service_name() const { return service_name_; }

  // Prints "<service>: invalid configuration: <message>" and exits 2 when `status` is not OK.
  void ExitIfError(const absl::Status& status) const;
  // Exits 2 when the config file has a key no getter read.
  void CheckAllKeysUsed() const;

  // An extra GET route on the metrics HTTP server (only served when server.metrics_port is set). Before Serve.
  void AddHttpRoute(const std::string& path, metrics::HttpHandler handler) {
    http_routes_[path] = std::move(handler);
  }

  // Runs `hook` when SIGTERM/SIGINT arrives, before the server's grace period (server.shutdown_grace_s)
  // starts: the orchestrator interrupts its tasks there. Before Serve.
  void OnShutdown(std::function<void()> hook) { shutdown_hook_ = std::move(hook); }

  // Serves until SIGTERM/SIGINT; returns the process exit code (0 after a graceful shutdown, 1 when the
  // server could not start or `ready` failed).
  int Serve(std::vector<ServiceBinding> services, const std::function<absl::Status()>& ready = nullptr);

 private:
  std::string service_name_;
  std::unique_ptr<ShutdownSignal> signal_;
  std::unique_ptr<ConfigReader> reader_;
  ServerConfig server_;
  std::map<std::string, metrics::HttpHandler> http_routes_;
  std::function<void()> shutdown_hook_;
};

}  // namespace exs2d

#endif  // EXS2D_COMMON_SERVICE_SERVICE_MAIN_H_
