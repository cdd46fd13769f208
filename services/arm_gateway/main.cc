// exs2d_arm_gateway: one robot cell (DESIGN §2): MuJoCo simulation, the Pro 630 arms, or the fake backend,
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
#include "spdlog/spdlog.h"

namespace exs2d::arm_gateway {
namespace {

struct GatewayConfig {
  std::string cell_path;
  BackendSettings backend;
  SafetyOptions safety;
  GatewayOptions gateway;
};

absl::StatusOr<GatewayConfig> ReadConfig(ConfigReader& reader) {
  GatewayConfig config;
  ASSIGN_OR_RETURN(config.cell_path, reader.GetString("cell", std::string("deploy/cells/sim_default.yaml")));
  ASSIGN_OR_RETURN(config.backend.backend, reader.GetEnum("backend", {"sim", "elephant", "fake"}, std::string("sim")));
  ASSIGN_OR_RETURN(config.backend.elephant.wait_command_done, reader.GetBool("elephant.wait_command_done", false));
  ASSIGN_OR_RETURN(config.backend.elephant.poll_interval_s, reader.GetDouble("elephant.poll_interval_s", 0.001, 1.0, 0.02));
  ASSIGN_OR_RETURN(config.backend.elephant.full_scale_speed_deg_per_s,
                   reader.GetDouble("elephant.full_scale_speed_deg_per_s", 1.0, 1000.0, 108.0));
  ASSIGN_OR_RETURN(config.backend.elephant.command_timeout_s,
                   reader.GetDouble("elephant.command_timeout_s", 0.1, 600.0, 10.0));
  ASSIGN_OR_RETURN(config.backend.sim.camera_noise_depth_m, reader.GetDouble("sim.camera_noise_depth_m", 0.0, 0.05, 0.0));
  ASSIGN_OR_RETURN(config.backend.sim.camera_noise_color, reader.GetDouble("sim.camera_noise_color", 0.0, 50.0, 0.0));
  ASSIGN_OR_RETURN(int64_t seed, reader.GetInt("sim.noise_seed", 0, INT64_MAX, 1));
  config.backend.sim.noise_seed = static_cast<uint64_t>(seed);
  ASSIGN_OR_RETURN(int64_t max_worlds, reader.GetInt("sim.max_worlds", 1, 4096, 64));
  config.gateway.max_worlds = static_cast<int>(max_worlds);
  ASSIGN_OR_RETURN(config.safety.start_tolerance_rad, reader.GetDouble("safety.start_tolerance_rad", 1e-4, 0.5, 0.01));
  ASSIGN_OR_RETURN(config.safety.speed_tolerance, reader.GetDouble("safety.speed_tolerance", 0.0, 1.0, 0.05));
  ASSIGN_OR_RETURN(config.safety.check_resolution_rad,
                   reader.GetDouble("safety.check_resolution_rad", 1e-3, 0.5, 0.02));
  ASSIGN_OR_RETURN(config.safety.envelope_margin_m, reader.GetDouble("safety.envelope_margin_m", 0.0, 2.0, 0.25));
  ASSIGN_OR_RETURN(config.safety.envelope_z_max_m, reader.GetDouble("safety.envelope_z_max_m", 0.1, 3.0, 1.0));
  ASSIGN_OR_RETURN(config.gateway.progress_period_s, reader.GetDouble("progress_period_s", 0.001, 10.0, 0.1));
  return config;
}

int Main(int argc, char** argv) {
  ServiceMain service("arm_gateway", "ExS2D arm gateway: one robot cell (sim | elephant | fake)", 50054, argc, argv);
  absl::StatusOr<GatewayConfig> config = ReadConfig(service.config());
  service.ExitIfError(config.status());
  service.CheckAllKeysUsed();

  absl::StatusOr<cell::CellConfig> cell_config = cell::LoadCellConfigFile(config->cell_path);
  service.ExitIfError(cell_config.status());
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
  return service.Serve({BindService<exs2d::arm::v1::ArmGatewayService>(&impl)});
}

}  // namespace
}  // namespace exs2d::arm_gateway

int main(int argc, char** argv) { return exs2d::arm_gateway::Main(argc, argv); }
