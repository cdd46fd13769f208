// exs2d_orchestrator: the public ExecuteTask API (docs/architecture.md §2, §7). Config: services/orchestrator/config.yaml.
#include <cmath>
#include <filesystem>
#include <memory>
#include <system_error>

#include "absl/strings/str_cat.h"
#include "common/client/channel_factory.h"
#include "common/metrics/metric_registry.h"
#include "common/service/channel_config.h"
#include "common/service/service_main.h"
#include "common/status/status_macros.h"
#include "services/orchestrator/console/task_console.h"
#include "services/orchestrator/event_log.h"
#include "services/orchestrator/orchestrator_service.h"
#include "services/orchestrator/recording/mcap_task_recorder.h"
#include "services/orchestrator/store/task_store.h"
#include "services/orchestrator/store/task_store_config.h"
#include "services/orchestrator/task_manager.h"
#include "spdlog/spdlog.h"

namespace exs2d::orchestrator {
namespace {

struct OrchestratorConfig {
  std::string store_path;
  TaskStoreOptions store_options;
  bool recording_enabled = false;  // recording.enabled: one MCAP file per task
  std::string recording_dir;       // recording.dir
  std::string cell_id;
  bool cell_simulated = true;
  ChannelOptions arm_gateway;
  ChannelOptions grounding;
  ChannelOptions subtask_generator;
  ChannelOptions coordinator;
  TaskManagerOptions manager;
};

absl::StatusOr<OrchestratorConfig> ReadConfig(ConfigReader& reader) {
  OrchestratorConfig config;
  ASSIGN_OR_RETURN(config.store_path, reader.GetString("store.path", std::string("exs2d-tasks.db")));
  ASSIGN_OR_RETURN(config.store_options, ReadTaskStoreOptions(reader));
  ASSIGN_OR_RETURN(config.recording_enabled, reader.GetBool("recording.enabled", false));
  ASSIGN_OR_RETURN(config.recording_dir, reader.GetString("recording.dir", std::string("exs2d-recordings")));
  ASSIGN_OR_RETURN(config.cell_id, reader.GetString("cell.id", std::string("sim_default")));
  ASSIGN_OR_RETURN(config.cell_simulated, reader.GetBool("cell.simulated", true));
  ASSIGN_OR_RETURN(config.arm_gateway,
                   ReadChannelOptions(reader, "cell.arm_gateway",
                                      {"exs2d.arm.v1.ArmGatewayService/ListArms",
                                       "exs2d.arm.v1.ArmGatewayService/GetArmState",
                                       "exs2d.arm.v1.ArmGatewayService/Capture",
                                       "exs2d.arm.v1.ArmGatewayService/GetCellModel",
                                       "exs2d.arm.v1.ArmGatewayService/EvaluateWorld",
                                       "exs2d.arm.v1.ArmGatewayService/Stop"},
                                      std::string("127.0.0.1:50054")));
  // Grounding, subtask generation and coordination are pure functions of their requests: retry all.
  ASSIGN_OR_RETURN(config.grounding, ReadChannelOptions(reader, "grounding", {"exs2d.grounding.v1.GroundingService"},
                                                        std::string("dns:///127.0.0.1:50052")));
  ASSIGN_OR_RETURN(config.subtask_generator,
                   ReadChannelOptions(reader, "subtask_generator", {"exs2d.subtask.v1.SubtaskService"},
                                      std::string("127.0.0.1:50053")));
  ASSIGN_OR_RETURN(config.coordinator,
                   ReadChannelOptions(reader, "coordinator", {"exs2d.coordination.v1.CoordinationService"},
                                      std::string("127.0.0.1:50051")));
  LoopConfig& loop = config.manager.loop;
  ASSIGN_OR_RETURN(int64_t max_rounds, reader.GetInt("loop.default_max_rounds", 1, 1000, 20));
  loop.default_max_rounds = static_cast<uint32_t>(max_rounds);
  ASSIGN_OR_RETURN(int64_t retries, reader.GetInt("loop.max_retries_per_subtask", 0, 10, 2));
  loop.default_max_retries_per_subtask = static_cast<uint32_t>(retries);
  ASSIGN_OR_RETURN(int64_t replans, reader.GetInt("loop.max_replans", 0, 10, 2));
  loop.max_replans = static_cast<uint32_t>(replans);
  ASSIGN_OR_RETURN(loop.verify_tolerance_m, reader.GetDouble("loop.verify_tolerance_m", 0.001, 0.5, 0.03));
  ASSIGN_OR_RETURN(double verify_yaw_deg, reader.GetDouble("loop.verify_yaw_tolerance_deg", 1, 90, 15));
  loop.verify_yaw_tolerance_rad = verify_yaw_deg * M_PI / 180.0;
  ASSIGN_OR_RETURN(loop.default_deadline_s, reader.GetDouble("loop.default_deadline_s", 1, 86400, 900));
  ASSIGN_OR_RETURN(double round_timeout_s, reader.GetDouble("loop.round_timeout_s", 1, 3600, 120));
  loop.round_timeout = absl::Seconds(round_timeout_s);
  loop.grounding_timeout = config.grounding.default_deadline;
  loop.generate_timeout = config.subtask_generator.default_deadline;
  loop.plan_timeout = config.coordinator.default_deadline;
  loop.capture_timeout = config.arm_gateway.default_deadline;
  ASSIGN_OR_RETURN(loop.speculative_grounding, reader.GetBool("loop.speculative_grounding", true));
  // Transient dependency failures (TaskRunner: retried with backoff until a lasting outage).
  ASSIGN_OR_RETURN(double initial_backoff_s,
                   reader.GetDouble("loop.retry_initial_backoff_s", 0.001, 10, 0.1));
  loop.retry_initial_backoff = absl::Seconds(initial_backoff_s);
  ASSIGN_OR_RETURN(double max_backoff_s,
                   reader.GetDouble("loop.retry_max_backoff_s", initial_backoff_s, 60, 2));
  loop.retry_max_backoff = absl::Seconds(max_backoff_s);
  ASSIGN_OR_RETURN(double outage_limit_s, reader.GetDouble("loop.dependency_outage_limit_s", 0, 600, 20));
  loop.outage_limit = absl::Seconds(outage_limit_s);
  ASSIGN_OR_RETURN(double retry_budget_s, reader.GetDouble("loop.dependency_retry_budget_s", 0, 3600, 60));
  loop.retry_budget = absl::Seconds(retry_budget_s);
  ASSIGN_OR_RETURN(double stop_timeout_s, reader.GetDouble("loop.stop_timeout_s", 0.1, 60, 6));
  loop.stop_timeout = absl::Seconds(stop_timeout_s);
  ASSIGN_OR_RETURN(double cleanup_timeout_s, reader.GetDouble("loop.cleanup_timeout_s", 0.1, 60, 3));
  loop.cleanup_timeout = absl::Seconds(cleanup_timeout_s);
  ASSIGN_OR_RETURN(loop.gateway_scene_check, reader.GetBool("loop.gateway_scene_check", true));
  ASSIGN_OR_RETURN(std::string color_encoding,
                   reader.GetEnum("loop.capture_color_encoding", {"raw_rgb8", "png", "jpeg"}, std::string("raw_rgb8")));
  loop.capture_color_encoding = color_encoding == "jpeg"  ? exs2d::common::v1::IMAGE_ENCODING_JPEG
                                : color_encoding == "png" ? exs2d::common::v1::IMAGE_ENCODING_PNG
                                                          : exs2d::common::v1::IMAGE_ENCODING_RAW_RGB8;
  ASSIGN_OR_RETURN(int64_t queue, reader.GetInt("loop.hardware_queue_capacity", 0, 100, 4));
  config.manager.queue_capacity = static_cast<int>(queue);
  return config;
}

int Main(int argc, char** argv) {
  ServiceMain service("orchestrator", "ExS2D orchestrator: the public ExecuteTask API", 50050, argc, argv);
  absl::StatusOr<OrchestratorConfig> config = ReadConfig(service.config());
  service.ExitIfError(config.status());
  service.CheckAllKeysUsed();

  absl::StatusOr<std::unique_ptr<TaskStore>> store = TaskStore::Open(config->store_path, config->store_options);
  service.ExitIfError(store.status());
  // Tasks that were running when the last process stopped: record them as INTERRUPTED and stop the cell.
  absl::StatusOr<std::vector<std::string>> interrupted =
      (*store)->InterruptUnfinished(absl::Now(), "orchestrator restarted while the task was running");
  service.ExitIfError(interrupted.status());

  auto channel = [&](const ChannelOptions& options) {
    absl::StatusOr<std::shared_ptr<grpc::Channel>> created = ChannelFactory::Create(options);
    service.ExitIfError(created.status());
    return *created;
  };
  auto arm_stub = exs2d::arm::v1::ArmGatewayService::NewStub(channel(config->arm_gateway));
  auto grounding_stub = exs2d::grounding::v1::GroundingService::NewStub(channel(config->grounding));
  auto subtask_stub = exs2d::subtask::v1::SubtaskService::NewStub(channel(config->subtask_generator));
  auto coordinator_stub = exs2d::coordination::v1::CoordinationService::NewStub(channel(config->coordinator));

  CellDependencies cell;
  cell.cell_id = config->cell_id;
  cell.simulated = config->cell_simulated;
  cell.services.arm_gateway = arm_stub.get();
  cell.services.grounding = grounding_stub.get();
  cell.services.subtask_generator = subtask_stub.get();
  cell.services.coordinator = coordinator_stub.get();
  cell.services.arm_gateway_name = absl::StrCat("arm_gateway (", config->arm_gateway.target, ")");
  cell.services.grounding_name = absl::StrCat("grounding (", config->grounding.target, ")");
  cell.services.subtask_generator_name = absl::StrCat("subtask_generator (", config->subtask_generator.target, ")");
  cell.services.coordinator_name = absl::StrCat("coordinator (", config->coordinator.target, ")");

  if (!interrupted->empty()) {
    spdlog::warn("{} task(s) were running at the last stop and are now INTERRUPTED; stopping the cell",
                 interrupted->size());
    // Stop the default world (the hardware cell) and every world an interrupted task ran in, then free those.
    std::vector<std::string> worlds = {""};
    for (const std::string& id : *interrupted) {
      absl::StatusOr<exs2d::orchestrator::v1::Task> task = (*store)->GetTask(id);
      if (task.ok() && !task->world_id().empty()) worlds.push_back(task->world_id());
    }
    for (const std::string& world : worlds) {
      exs2d::arm::v1::StopRequest stop;
      stop.set_world_id(world);
      stop.set_reason("orchestrator restarted while a task was running");
      exs2d::arm::v1::StopResponse stopped;
      grpc::ClientContext context;
      context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(5)));
      grpc::Status status = arm_stub->Stop(&context, stop, &stopped);
      if (!status.ok()) spdlog::warn("could not stop world '{}': {}", world, status.error_message());
      if (world.empty()) continue;
      exs2d::arm::v1::DeleteWorldRequest remove;
      remove.set_world_id(world);
      exs2d::arm::v1::DeleteWorldResponse removed;
      grpc::ClientContext delete_context;
      delete_context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(5)));
      arm_stub->DeleteWorld(&delete_context, remove, &removed).ok();
    }
  }

  // Store size: the SQLite file (0 while it cannot be read, e.g. ":memory:").
  metrics::GaugeCallbackHandle store_bytes = metrics::MetricRegistry::Default().AddGaugeCallback(
      "exs2d_task_store_bytes", "Size of the task store's SQLite file, bytes.", {}, {}, [path = config->store_path] {
        std::error_code error;
        const std::uintmax_t bytes = std::filesystem::file_size(path, error);
        return error ? 0.0 : static_cast<double>(bytes);
      });
  if (config->recording_enabled) {
    absl::StatusOr<std::shared_ptr<recording::McapTaskRecorder>> recorder =
        recording::McapTaskRecorder::Create(config->recording_dir);
    service.ExitIfError(recorder.status());
    recording::InstallTaskRecorder(*recorder);
    spdlog::info("recording every task as MCAP under {}", config->recording_dir);
  }
  // The console shares the metrics port (server.metrics_port): http://<host>:<metrics port>/
  for (auto& [path, handler] : console::ConsoleRoutes(store->get())) service.AddHttpRoute(path, std::move(handler));
  EventLog events(store->get());
  TaskManager manager({cell}, config->manager, store->get(), &events);
  // SIGTERM: running tasks end INTERRUPTED (their arms stopped, their worlds freed) while the server's grace
  // period lets their WatchTask/ExecuteTask streams deliver the TaskFinished event.
  service.OnShutdown([&manager] { manager.InterruptAll("orchestrator shutting down"); });
  OrchestratorServiceImpl impl(store->get(), &events, &manager);
  return service.Serve({BindService<exs2d::orchestrator::v1::OrchestratorService>(&impl)});
}

}  // namespace
}  // namespace exs2d::orchestrator

int main(int argc, char** argv) { return exs2d::orchestrator::Main(argc, argv); }
