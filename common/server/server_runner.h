// Runs one ExS2D gRPC server the way every service must (docs/architecture.md §8, §9):
//   - listens on config.ListenAddress(); port 0 picks a free port, reported by port();
//   - optional TLS / mutual TLS from PEM files, optional bearer-token auth (AuthenticatedService);
//   - every request checked against the project's bounds before its handler runs (ValidatingService with
//     validation::Exs2dRequestValidator(): INVALID_ARGUMENT naming the field);
//   - message size limits, max connection age + grace (k8s: clients reconnect and see new replicas),
//     keepalive pings, and client keepalive pings down to 10 s accepted;
//   - grpc.health.v1.Health (HealthService): "" and every service NOT_SERVING until SetServing(true); health
//     and reflection never need a token;
//   - reflection (grpc.reflection.v1alpha, the only version gRPC 1.51 serves);
//   - graceful shutdown: health NOT_SERVING, listeners closed and new calls refused, in-flight calls get
//     shutdown_grace_s to finish and are cancelled after that.
//
//   MyServiceImpl impl(...);
//   auto runner = ServerRunner::Create(config.server, {BindService<exs2d::x::v1::MyService>(&impl)});
//   if (!runner.ok()) ...;
//   ...when the backend is ready: (*runner)->SetServing(true);
//   (*runner)->RunUntilSignal(*signal);
//
// `interceptors` (gRPC experimental server interceptor factories) run on every call in list order, before
// token auth; ServiceMain puts the RPC metrics one (common/metrics) first.
//
// Create returns INVALID_ARGUMENT for unreadable PEM/token files or a service that cannot be wrapped for
// auth, FAILED_PRECONDITION for a service with async/callback methods when auth is on, and UNAVAILABLE when
// the address cannot be bound. Services must outlive the runner.
//
// Thread-safety: all methods are thread-safe; Shutdown may be called from any thread, more than once.
#ifndef EXS2D_COMMON_SERVER_SERVER_RUNNER_H_
#define EXS2D_COMMON_SERVER_SERVER_RUNNER_H_

#include <grpcpp/server.h>
#include <grpcpp/support/server_interceptor.h>

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "common/config/server_config.h"
#include "common/server/health_service.h"
#include "common/server/shutdown_signal.h"

namespace exs2d {

// One service to serve. `full_name` must be the proto name of `service` (BindService fills both from the
// generated class, which is the safe way).
struct ServiceBinding {
  grpc::Service* service = nullptr;
  std::string full_name;                  // "exs2d.arm.v1.ArmGatewayService"
  std::set<std::string> open_methods;     // method names exempt from token auth, e.g. {"GetStatus"}
  std::set<std::string> audited_methods;  // method names audit-logged with the caller (audit_interceptor.h)
};

// BindService<exs2d::arm::v1::ArmGatewayService>(&impl, {"GetStatus"}, {"ExecuteRound", "Stop"})
template <typename GeneratedService>
ServiceBinding BindService(typename GeneratedService::Service* service,
                           std::set<std::string> open_methods = {},
                           std::set<std::string> audited_methods = {}) {
  return ServiceBinding{service, GeneratedService::service_full_name(), std::move(open_methods),
                        std::move(audited_methods)};
}

class ServerRunner final {
 public:
  using InterceptorFactories = std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>>;

  static absl::StatusOr<std::unique_ptr<ServerRunner>> Create(const ServerConfig& config,
                                                              std::vector<ServiceBinding> services,
                                                              InterceptorFactories interceptors = {});
  // Shuts down with zero grace if Shutdown was not called.
  ~ServerRunner();

  ServerRunner(const ServerRunner&) = delete;
  ServerRunner& operator=(const ServerRunner&) = delete;

  // The bound port (the chosen one when config.port was 0).
  int port() const { return port_; }
  // "127.0.0.1:<port>"-style address a local client can dial (the listen host with the bound port).
  std::string address() const;

  // Health of "" and every bound service.
  void SetServing(bool serving);
  // Health of one bound service (full name) or "". NOT_FOUND for another name.
  absl::Status SetServing(absl::string_view service_name, bool serving);
  HealthService& health() { return *health_; }

  // Graceful shutdown with config.shutdown_grace_s, or an explicit grace. Returns when every call has
  // finished or been cancelled. Later calls return at once.
  void Shutdown();
  void Shutdown(absl::Duration grace);
  bool is_shutting_down() const;

  // Blocks until `signal` fires, then Shutdown(). Returns the signal number (0 for Trigger).
  // `before_grace`, when set, runs once the signal came and before the grace period starts (e.g. ending long
  // work so the calls waiting on it finish within the grace). From the signal on, a watchdog bounds the rest
  // of the process's life: if it has not exited `shutdown_grace_s + shutdown_force_exit_s` later (a handler
  // or a shutdown step that ignores cancellation), it logs why and exits with code 3 (std::_Exit), so an
  // orchestrator (k8s, compose) never has to SIGKILL it after its own grace.
  int RunUntilSignal(ShutdownSignal& signal, const std::function<void()>& before_grace = nullptr);

  grpc::Server* server() { return server_.get(); }

 private:
  ServerRunner() = default;

  ServerConfig config_;
  std::vector<std::unique_ptr<grpc::Service>> wrappers_;  // ValidatingService (+ AuthenticatedService) per service
  std::unique_ptr<HealthService> health_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;

  std::atomic<bool> shutting_down_{false};
  std::mutex shutdown_mu_;  // serializes Shutdown
  bool shut_down_ = false;  // guarded by shutdown_mu_
};

}  // namespace exs2d

#endif  // EXS2D_COMMON_SERVER_SERVER_RUNNER_H_
