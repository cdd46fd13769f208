#include "tests/integration/service_stack.h"

#include <arpa/inet.h>
#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace exs2d::integration {
namespace {

using ::exs2d::testing::BinaryPath;
using ::exs2d::testing::ServiceProcess;
using ::exs2d::testing::ServiceProcessOptions;
using ::exs2d::testing::SourcePath;

std::string ConfigPath(const std::string& service) {
  return SourcePath(absl::StrCat("services/", service, "/config.yaml"));
}

}  // namespace

absl::StatusOr<std::string> UnusedLoopbackAddress() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return absl::InternalError(absl::StrCat("socket: ", std::strerror(errno)));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof(address);
  if (bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    const std::string error = std::strerror(errno);
    close(fd);
    return absl::InternalError(absl::StrCat("bind: ", error));
  }
  // Bound but never listening, then closed: connections to it are refused.
  close(fd);
  return absl::StrCat("127.0.0.1:", ntohs(address.sin_port));
}

absl::Status WaitForServing(const std::string& address, absl::Duration timeout) {
  const absl::Time deadline = absl::Now() + timeout;
  auto channel = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
  if (!channel->WaitForConnected(absl::ToChronoTime(deadline))) {
    return absl::DeadlineExceededError(
        absl::StrCat(address, ": no connection within ", absl::FormatDuration(timeout)));
  }
  auto health = grpc::health::v1::Health::NewStub(channel);
  std::string last = "no answer";
  // Watch streams every change of the serving status, so no polling is needed; a stream that ends early
  // (server restarting its health service) is opened again until the deadline.
  while (absl::Now() < deadline) {
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(deadline));
    grpc::health::v1::HealthCheckRequest request;
    auto reader = health->Watch(&context, request);
    grpc::health::v1::HealthCheckResponse response;
    while (reader->Read(&response)) {
      last = grpc::health::v1::HealthCheckResponse::ServingStatus_Name(response.status());
      if (response.status() == grpc::health::v1::HealthCheckResponse::SERVING) {
        context.TryCancel();
        reader->Finish().ok();
        return absl::OkStatus();
      }
    }
    const grpc::Status status = reader->Finish();
    last = absl::StrCat(last, " (watch ended: ", status.error_message(), ")");
    if (status.error_code() == grpc::StatusCode::UNIMPLEMENTED) break;
  }
  return absl::DeadlineExceededError(
      absl::StrCat(address, " not SERVING within ", absl::FormatDuration(timeout), "; last status ", last));
}

absl::StatusOr<std::unique_ptr<ServiceProcess>> ServiceStack::StartService(const std::string& name,
                                                                           std::vector<std::string> env) {
  ServiceProcessOptions options;
  options.binary = BinaryPath(absl::StrCat("exs2d_", name));
  const std::string config = ConfigPath(name);
  // A service without a sample config runs on its defaults.
  if (std::filesystem::exists(config)) options.args = {"--config", config};
  options.env = std::move(env);
  if (options_.metrics) {
    std::string variable = absl::AsciiStrToUpper(name);
    options.env.push_back(absl::StrCat("EXS2D_", variable, "_SERVER_METRICS_PORT=-1"));
  }
  options.start_timeout = options_.start_timeout;
  static int started = 0;
  options.log_path = absl::StrCat(run_dir_, "/", name, "-", ++started, ".log");
  absl::StatusOr<std::unique_ptr<ServiceProcess>> process = ServiceProcess::Start(options);
  if (!process.ok()) return process.status();
  if (options_.metrics) {
    // The service prints "EXS2D_METRICS <address>" before its listening line, which Start() waited for.
    std::ifstream log(options.log_path);
    std::string line;
    std::string address;
    while (std::getline(log, line)) {
      if (line.rfind("EXS2D_METRICS ", 0) == 0) address = line.substr(std::strlen("EXS2D_METRICS "));
    }
    if (address.empty()) {
      return absl::InternalError(absl::StrCat("exs2d_", name, " printed no EXS2D_METRICS line; log tail:\n",
                                              (*process)->log_tail()));
    }
    int same = 0;
    for (const auto& [label, target] : metrics_targets_) same += label.rfind(name, 0) == 0 ? 1 : 0;
    metrics_targets_.emplace_back(name == "grounding" ? absl::StrCat(name, "-", same + 1) : name, address);
  }
  if (absl::Status serving = WaitForServing((*process)->address(), options_.start_timeout); !serving.ok()) {
    return absl::DeadlineExceededError(
        absl::StrCat("exs2d_", name, ": ", serving.message(), "; log tail:\n", (*process)->log_tail()));
  }
  return process;
}

absl::StatusOr<std::unique_ptr<ServiceStack>> ServiceStack::Start(const ServiceStackOptions& options) {
  std::unique_ptr<ServiceStack> stack(new ServiceStack());
  stack->options_ = options;
  char run_dir[] = "/tmp/exs2d-integration-XXXXXX";
  if (mkdtemp(run_dir) == nullptr)
    return absl::InternalError(absl::StrCat("mkdtemp: ", std::strerror(errno)));
  stack->run_dir_ = run_dir;
  stack->store_path_ = options.store_path.empty() ? absl::StrCat(run_dir, "/tasks.db") : options.store_path;

  if (options.start_arm_gateway) {
    std::vector<std::string> env = {
        absl::StrCat("EXS2D_ARM_GATEWAY_BACKEND=", options.arm_backend),
        absl::StrCat("EXS2D_ARM_GATEWAY_CELL=", SourcePath("deploy/cells/sim_default.yaml"))};
    env.insert(env.end(), options.arm_gateway_env.begin(), options.arm_gateway_env.end());
    auto process = stack->StartService("arm_gateway", std::move(env));
    if (!process.ok()) return process.status();
    stack->arm_gateway_ = std::move(*process);
    stack->arm_gateway_address_ = stack->arm_gateway_->address();
  } else {
    absl::StatusOr<std::string> unused = UnusedLoopbackAddress();
    if (!unused.ok()) return unused.status();
    stack->arm_gateway_address_ = *unused;
  }
  stack->arm_gateway_target_ = stack->arm_gateway_address_;
  stack->arm_gateway_stub_ = exs2d::arm::v1::ArmGatewayService::NewStub(
      grpc::CreateChannel(stack->arm_gateway_address_, grpc::InsecureChannelCredentials()));

  if (options.start_coordinator) {
    auto process = stack->StartService("coordinator", {});
    if (!process.ok()) return process.status();
    stack->coordinator_ = std::move(*process);
    stack->coordinator_target_ = stack->coordinator_->address();
  } else {
    absl::StatusOr<std::string> unused = UnusedLoopbackAddress();
    if (!unused.ok()) return unused.status();
    stack->coordinator_target_ = *unused;
  }

  std::vector<std::string> grounding_addresses;
  for (int i = 0; i < options.grounding_replicas; ++i) {
    auto process = stack->StartService("grounding", {});
    if (!process.ok()) return process.status();
    grounding_addresses.push_back((*process)->address());
    stack->grounding_.push_back(std::move(*process));
  }
  if (grounding_addresses.empty()) {
    absl::StatusOr<std::string> unused = UnusedLoopbackAddress();
    if (!unused.ok()) return unused.status();
    grounding_addresses.push_back(*unused);
  }
  stack->grounding_target_ = absl::StrCat("ipv4:", absl::StrJoin(grounding_addresses, ","));

  if (options.start_subtask_generator) {
    auto process = stack->StartService("subtask_generator", {});
    if (!process.ok()) return process.status();
    stack->subtask_generator_ = std::move(*process);
    stack->subtask_generator_target_ = stack->subtask_generator_->address();
  } else {
    absl::StatusOr<std::string> unused = UnusedLoopbackAddress();
    if (!unused.ok()) return unused.status();
    stack->subtask_generator_target_ = *unused;
  }

  if (options.start_orchestrator) {
    if (absl::Status started = stack->StartOrchestrator(); !started.ok()) return started;
  }
  return stack;
}

absl::Status ServiceStack::StartOrchestrator() {
  if (orchestrator_ != nullptr && orchestrator_->running()) {
    return absl::FailedPreconditionError("the orchestrator is still running");
  }
  std::vector<std::string> env = {
      absl::StrCat("EXS2D_ORCHESTRATOR_STORE_PATH=", store_path_),
      absl::StrCat("EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TARGET=", arm_gateway_target_),
      absl::StrCat("EXS2D_ORCHESTRATOR_GROUNDING_TARGET=", grounding_target_),
      absl::StrCat("EXS2D_ORCHESTRATOR_SUBTASK_GENERATOR_TARGET=", subtask_generator_target_),
      absl::StrCat("EXS2D_ORCHESTRATOR_COORDINATOR_TARGET=", coordinator_target_),
  };
  env.insert(env.end(), options_.orchestrator_env.begin(), options_.orchestrator_env.end());
  auto process = StartService("orchestrator", std::move(env));
  if (!process.ok()) return process.status();
  if (orchestrator_ != nullptr) old_orchestrators_.push_back(std::move(orchestrator_));
  orchestrator_ = std::move(*process);
  orchestrator_stub_ = exs2d::orchestrator::v1::OrchestratorService::NewStub(
      grpc::CreateChannel(orchestrator_->address(), grpc::InsecureChannelCredentials()));
  return absl::OkStatus();
}

absl::StatusOr<int> ServiceStack::TerminateOrchestrator() {
  if (orchestrator_ == nullptr) return absl::FailedPreconditionError("no orchestrator was started");
  return orchestrator_->Terminate(absl::Seconds(30));
}

void ServiceStack::KillOrchestrator() {
  if (orchestrator_ != nullptr) orchestrator_->Kill();
}

void ServiceStack::KillGroundingReplica(int index) { grounding_[index]->Kill(); }

void ServiceStack::SignalCoordinator(int signal) {
  if (coordinator_ != nullptr && coordinator_->running()) ::kill(coordinator_->pid(), signal);
}

std::string ServiceStack::LogTails(int max_bytes_each) const {
  std::string out;
  auto add = [&](const std::string& label, const std::unique_ptr<ServiceProcess>& process) {
    if (process == nullptr) return;
    absl::StrAppend(&out, "\n==== ", label, " (", process->address(), process->running() ? "" : ", stopped",
                    ") ====\n", process->log_tail(max_bytes_each));
  };
  for (size_t i = 0; i < old_orchestrators_.size(); ++i) {
    add(absl::StrCat("orchestrator #", i + 1), old_orchestrators_[i]);
  }
  add("orchestrator", orchestrator_);
  add("arm_gateway", arm_gateway_);
  add("coordinator", coordinator_);
  for (size_t i = 0; i < grounding_.size(); ++i) add(absl::StrCat("grounding[", i, "]"), grounding_[i]);
  add("subtask_generator", subtask_generator_);
  return out;
}

ServiceStack::~ServiceStack() {
  // The orchestrator first, so that it does not see its dependencies vanish under a running task.
  orchestrator_stub_.reset();
  orchestrator_.reset();
  old_orchestrators_.clear();
  subtask_generator_.reset();
  grounding_.clear();
  coordinator_.reset();
  arm_gateway_.reset();
  if (std::getenv("EXS2D_KEEP_INTEGRATION_RUNS") == nullptr && !run_dir_.empty()) {
    std::error_code ignored;
    std::filesystem::remove_all(run_dir_, ignored);
  }
}

}  // namespace exs2d::integration
