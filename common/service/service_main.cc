#include "common/service/service_main.h"

#include <malloc.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/config/command_line.h"
#include "common/logging/logging.h"
#include "common/metrics/metric_registry.h"
#include "common/metrics/metrics_http_server.h"
#include "common/metrics/rpc_metrics_interceptor.h"
#include "common/server/token_authenticator.h"
#include "common/tracing/request_trace.h"
#include "spdlog/spdlog.h"

namespace exs2d {
namespace {

// malloc arenas per process (see the constructor).
constexpr int kMallocArenaMax = 2;

}  // namespace

ServiceMain::ServiceMain(std::string service_name, absl::string_view usage, int default_port, int argc,
                         char** argv)
    : service_name_(std::move(service_name)) {
  // Memory (issue 17 point 9, results/soak): glibc gives every thread that allocates under contention an
  // arena of its own (up to 8 per core) and returns little of it; the arm gateway's RSS then kept rising, 338
  // -> 398 MB over 160 soak tasks after warm-up, flat at ~270 MB with two arenas. Before any thread exists;
  // the environment's MALLOC_ARENA_MAX, when set, wins (glibc reads it itself).
  if (std::getenv("MALLOC_ARENA_MAX") == nullptr) mallopt(M_ARENA_MAX, kMallocArenaMax);
  absl::StatusOr<std::unique_ptr<ShutdownSignal>> signal = ShutdownSignal::Install();
  if (!signal.ok()) {
    std::fprintf(stderr, "%s: %s\n", service_name_.c_str(), std::string(signal.status().message()).c_str());
    std::exit(1);
  }
  signal_ = std::move(*signal);
  const CommandLineOptions flags = ParseCommandLine(argc, argv, usage);
  absl::StatusOr<ConfigReader> reader = LoadServiceConfig(service_name_, flags);
  ExitIfError(reader.status());
  reader_ = std::make_unique<ConfigReader>(std::move(*reader));
  absl::StatusOr<ServerConfig> server = ReadServerConfig(*reader_, default_port);
  ExitIfError(server.status());
  server_ = std::move(*server);
  ExitIfError(InitLogging(service_name_, server_.log_level, server_.log_format));
}

void ServiceMain::ExitIfError(const absl::Status& status) const {
  if (!status.ok()) ExitWithConfigError(service_name_, status);
}

void ServiceMain::CheckAllKeysUsed() const { ExitIfError(reader_->CheckAllKeysUsed()); }

int ServiceMain::Serve(std::vector<ServiceBinding> services, const std::function<absl::Status()>& ready) {
  metrics::MetricRegistry& registry = metrics::MetricRegistry::Default();
  registry.AddGauge("exs2d_service_info", "Always 1; the service name as a label.", {"service"})
      .WithLabels({service_name_})
      .Set(1);
  std::unique_ptr<metrics::MetricsHttpServer> metrics_server;
  const bool has_console = http_routes_.count("/") != 0;
  if (server_.metrics_port != 0) {
    // A read-only credential of its own: a token here lets its holder see, never move.
    metrics::HttpAuthorizer authorize;
    if (!server_.metrics_token_file.empty()) {
      absl::StatusOr<std::unique_ptr<TokenAuthenticator>> tokens =
          TokenAuthenticator::FromFile(server_.metrics_token_file);
      if (!tokens.ok()) {
        ExitWithConfigError(service_name_,
                            absl::InvalidArgumentError(absl::StrCat(
                                "config key 'server.metrics_auth.token_file': ", tokens.status().message())));
      }
      authorize = [tokens = std::shared_ptr<const TokenAuthenticator>(*std::move(tokens))](
                      const std::string& authorization) {
        return tokens->IsAuthorizedHttpHeader(authorization);
      };
    }
    metrics::MetricsHttpOptions http;
    http.host = server_.host;
    http.port = server_.metrics_port < 0 ? 0 : server_.metrics_port;
    http.routes = std::move(http_routes_);
    http.authorize = std::move(authorize);
    if (server_.metrics_tls) http.tls = {server_.tls.cert_file, server_.tls.key_file};
    absl::StatusOr<std::unique_ptr<metrics::MetricsHttpServer>> started =
        metrics::MetricsHttpServer::Start(&registry, std::move(http));
    if (!started.ok()) {
      spdlog::critical("cannot start the metrics server: {}", started.status().ToString());
      return 1;
    }
    metrics_server = std::move(*started);
    // Before EXS2D_LISTENING, so whoever waits for that line already has this one.
    std::cout << "EXS2D_METRICS " << metrics_server->address() << std::endl;
    spdlog::info("metrics on {}://{}/metrics{}", metrics_server->scheme(), metrics_server->address(),
                 server_.metrics_token_file.empty() ? "" : " (token required)");
    if (has_console) {
      std::cout << "EXS2D_CONSOLE " << metrics_server->scheme() << "://" << metrics_server->address() << "/"
                << std::endl;
    }
  }
  // traceparent / task id of every request on its handler's log lines (before the server exists).
  tracing::InstallServerTracing();
  ServerRunner::InterceptorFactories interceptors;
  interceptors.push_back(metrics::MakeRpcMetricsInterceptorFactory(&registry));
  absl::StatusOr<std::unique_ptr<ServerRunner>> runner =
      ServerRunner::Create(server_, std::move(services), std::move(interceptors));
  if (!runner.ok()) {
    spdlog::critical("cannot start the server: {}", runner.status().ToString());
    return 1;
  }
  // One line on stdout, flushed, for whoever started us (tests, tools/demo.sh) to learn the port.
  std::cout << "EXS2D_LISTENING " << (*runner)->address() << std::endl;
  spdlog::info("listening on {}", (*runner)->address());
  if (ready) {
    if (absl::Status status = ready(); !status.ok()) {
      spdlog::critical("backend failed to become ready: {}", status.ToString());
      (*runner)->Shutdown(absl::ZeroDuration());
      return 1;
    }
  }
  (*runner)->SetServing(true);
  spdlog::info("serving");
  const int signal_number = (*runner)->RunUntilSignal(*signal_, shutdown_hook_);
  spdlog::info("shut down after signal {}", signal_number);
  return 0;
}

}  // namespace exs2d
