// exs2d_arm_gateway: one robot cell (docs/architecture.md §2): MuJoCo simulation, the Pro 630 arms, or the fake backend,
// behind exs2d.arm.v1.ArmGatewayService with the safety layer in front. Config: services/arm_gateway/config.yaml.
#include <fstream>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "common/cell/cell_config.h"
#include "common/cell/cell_model.h"
#include "common/service/service_main.h"
#include "common/status/status_macros.h"
#include "services/arm_gateway/arm_gateway_service.h"
#include "services/arm_gateway/backend_factory.h"
#include "services/arm_gateway/gateway_config.h"
#include "spdlog/spdlog.h"

namespace exs2d::arm_gateway {
namespace {

int Main(int argc, char** argv) {
  ServiceMain service("arm_gateway", "ExS2D arm gateway: one robot cell (sim | elephant | fake)", 50054, argc, argv);
  absl::StatusOr<GatewayConfig> config = ReadGatewayConfig(service.config());
  service.ExitIfError(config.status());
  absl::StatusOr<cell::CellConfig> cell_config = cell::LoadCellConfigFile(config->cell_path);
  service.ExitIfError(cell_config.status());
  // Per-arm controller addresses and the fault-injection arm depend on the cell's arms.
  service.ExitIfError(ApplyCellSettings(service.config(), *config, &*cell_config));
  service.CheckAllKeysUsed();
  absl::StatusOr<std::unique_ptr<cell::CellModel>> cell = cell::CellModel::Create(*cell_config);
  service.ExitIfError(cell.status());
  std::shared_ptr<const cell::CellModel> cell_model = std::move(*cell);
  std::ifstream urdf_file(cell_config->arms.front().urdf_path);
  std::stringstream urdf;
  urdf << urdf_file.rdbuf();
  config->gateway.urdf_text = urdf.str();
  config->gateway.cell_id = cell_config->name;

  absl::StatusOr<std::unique_ptr<TrajectoryValidator>> validator =
      TrajectoryValidator::Create(cell_model, config->safety);
  service.ExitIfError(validator.status());
  absl::StatusOr<CellBackends> backends = MakeCellBackends(cell_model, config->backend);
  if (!backends.ok()) {
    spdlog::critical("cannot start the {} backend: {}", config->backend.backend, backends.status().ToString());
    return 1;
  }
  ArmGatewayServiceImpl impl(cell_model, std::move(backends->default_world), std::move(backends->factory),
                             std::move(*validator), config->gateway);
  spdlog::info("cell {} with backend {}", cell_config->name, config->backend.backend);
  // Every motion command is audit-logged with the caller's identity (common/server/audit_interceptor.h).
  return service.Serve(
      {BindService<exs2d::arm::v1::ArmGatewayService>(&impl, {}, {"ExecuteRound", "Stop", "ResetFault"})});
}

}  // namespace
}  // namespace exs2d::arm_gateway

int main(int argc, char** argv) { return exs2d::arm_gateway::Main(argc, argv); }
