// The five ExS2D services as real processes on loopback, wired together the way tools/stack.sh and the
// compose file wire them, for the integration tests (GitHub issue 7, items 8-9).
//
// Start() launches the arm gateway (sim backend unless told otherwise), the coordinator, N grounding replicas
// and the subtask generator, each with `--config services/<name>/config.yaml --port 0`, then the orchestrator
// with its targets set through environment overrides (grounding as the round-robin target
// "ipv4:127.0.0.1:p1,127.0.0.1:p2,..."), and waits until every process reports SERVING on the standard health
// service. A dependency can be left out: the orchestrator then points at a loopback port where nothing
// listens, so the dependency is "down" from the first call. The orchestrator's task store is a SQLite file in
// a fresh temporary folder unless a path is given, so RestartOrchestrator() can start a new orchestrator on
// it.
//
// Every process is stopped (SIGTERM, then SIGKILL) when the stack is destroyed. Status codes: Start() returns
// what ServiceProcess::Start returns (INTERNAL with the log tail when a binary exits, DEADLINE_EXCEEDED when
// it does not bind in time), DEADLINE_EXCEEDED when a service does not become SERVING within the start
// timeout, INTERNAL when a temporary folder cannot be made.
//
// Thread-safety: one owner (the test fixture); the stubs it hands out are thread-safe.
#ifndef EXS2D_TESTS_INTEGRATION_SERVICE_STACK_H_
#define EXS2D_TESTS_INTEGRATION_SERVICE_STACK_H_

#include <grpcpp/channel.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "exs2d/arm/v1/arm_gateway.grpc.pb.h"
#include "exs2d/orchestrator/v1/orchestrator.grpc.pb.h"
#include "tests/support/service_process.h"

namespace exs2d::integration {

struct ServiceStackOptions {
  // Arm gateway backend: "sim" (MuJoCo worlds, the default) or "fake".
  std::string arm_backend = "sim";
  // Grounding replicas behind the orchestrator's round-robin target; 0 leaves grounding down.
  int grounding_replicas = 1;
  // False leaves the dependency down (its target is a loopback port with no listener).
  bool start_arm_gateway = true;
  bool start_coordinator = true;
  bool start_subtask_generator = true;
  // False defers the orchestrator to an explicit StartOrchestrator() (e.g. after a proxy was put in front of
  // the gateway with set_orchestrator_arm_gateway_target()).
  bool start_orchestrator = true;
  // Task store file; empty for <temp folder>/tasks.db.
  std::string store_path;
  // Extra KEY=VALUE entries for the orchestrator and the arm gateway.
  std::vector<std::string> orchestrator_env;
  std::vector<std::string> arm_gateway_env;
  // Every service also serves Prometheus /metrics on a kernel-chosen port (server.metrics_port -1); the
  // addresses are in metrics_targets().
  bool metrics = false;
  // Bound on each process's start (listening line and health SERVING).
  absl::Duration start_timeout = absl::Seconds(60);
};

class ServiceStack final {
 public:
  static absl::StatusOr<std::unique_ptr<ServiceStack>> Start(const ServiceStackOptions& options);
  ~ServiceStack();

  ServiceStack(const ServiceStack&) = delete;
  ServiceStack& operator=(const ServiceStack&) = delete;

  // Starts (or, after it stopped, starts again) the orchestrator on the same store and targets.
  // FAILED_PRECONDITION when one is still running.
  absl::Status StartOrchestrator();
  // The address the next orchestrator uses for the cell (default: the gateway's own).
  void set_orchestrator_arm_gateway_target(std::string target) { arm_gateway_target_ = std::move(target); }
  // SIGTERM (graceful) and wait; returns the exit status as from waitpid.
  absl::StatusOr<int> TerminateOrchestrator();
  // SIGKILL: no shutdown at all, as a crash.
  void KillOrchestrator();
  // SIGKILL one grounding replica.
  void KillGroundingReplica(int index);
  // Sends `signal` to the coordinator (SIGSTOP: a stalled dependency that still holds its connections;
  // SIGCONT: back).
  void SignalCoordinator(int signal);

  // A stub on the current orchestrator (new after every StartOrchestrator()).
  exs2d::orchestrator::v1::OrchestratorService::Stub* orchestrator() const {
    return orchestrator_stub_.get();
  }
  // A stub on the arm gateway itself (not the proxy).
  exs2d::arm::v1::ArmGatewayService::Stub* arm_gateway() const { return arm_gateway_stub_.get(); }
  // The gateway's own "127.0.0.1:port" (or the unused address when it was left down).
  const std::string& arm_gateway_address() const { return arm_gateway_address_; }
  const std::string& store_path() const { return store_path_; }
  const std::string& grounding_target() const { return grounding_target_; }
  const std::string& coordinator_target() const { return coordinator_target_; }
  const std::string& subtask_generator_target() const { return subtask_generator_target_; }
  int grounding_replicas() const { return static_cast<int>(grounding_.size()); }
  bool grounding_replica_running(int index) const { return grounding_[index]->running(); }

  // With options.metrics: one {"<service>", "127.0.0.1:<port>"} per process started, in start order
  // (grounding replicas as "grounding-1", "grounding-2", ...; a restarted orchestrator adds a new entry).
  const std::vector<std::pair<std::string, std::string>>& metrics_targets() const { return metrics_targets_; }

  // The last bytes of every process's log, labelled, for failure messages.
  std::string LogTails(int max_bytes_each = 3000) const;

 private:
  ServiceStack() = default;

  absl::StatusOr<std::unique_ptr<testing::ServiceProcess>> StartService(const std::string& name,
                                                                        std::vector<std::string> env);

  ServiceStackOptions options_;
  std::string run_dir_;
  std::string store_path_;
  std::string arm_gateway_address_;
  std::string arm_gateway_target_;
  std::string grounding_target_;
  std::string subtask_generator_target_;
  std::string coordinator_target_;
  std::unique_ptr<testing::ServiceProcess> arm_gateway_;
  std::unique_ptr<testing::ServiceProcess> coordinator_;
  std::unique_ptr<testing::ServiceProcess> subtask_generator_;
  std::vector<std::unique_ptr<testing::ServiceProcess>> grounding_;
  std::unique_ptr<testing::ServiceProcess> orchestrator_;
  // Earlier orchestrators, kept for their logs.
  std::vector<std::unique_ptr<testing::ServiceProcess>> old_orchestrators_;
  std::unique_ptr<exs2d::orchestrator::v1::OrchestratorService::Stub> orchestrator_stub_;
  std::unique_ptr<exs2d::arm::v1::ArmGatewayService::Stub> arm_gateway_stub_;
  std::vector<std::pair<std::string, std::string>> metrics_targets_;
};

// A loopback "host:port" where nothing listens: a port the kernel handed out and that was closed again.
absl::StatusOr<std::string> UnusedLoopbackAddress();

// Waits until the server at `address` reports SERVING for the whole server (health service name "").
// DEADLINE_EXCEEDED with the last status seen otherwise.
absl::Status WaitForServing(const std::string& address, absl::Duration timeout);

}  // namespace exs2d::integration

#endif  // EXS2D_TESTS_INTEGRATION_SERVICE_STACK_H_
