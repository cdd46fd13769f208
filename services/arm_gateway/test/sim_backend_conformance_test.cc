// The shared ArmBackend conformance suite on the `sim` backend (a MuJoCo world of the default cell).
#include "common/cell/cell_config.h"
#include "common/cell/workspace_bounds_of.h"
#include "services/arm_gateway/backends/sim/gateway_sim_backend.h"
#include "services/arm_gateway/backends/sim/sim_cell_config.h"
#include "services/arm_gateway/test/arm_backend_conformance.h"

namespace exs2d::arm_gateway::testing {
namespace {

ArmBackendConformanceParams SimParams() {
  ArmBackendConformanceParams params;
  params.name = "Sim";
  params.make_backend = []() -> absl::StatusOr<std::unique_ptr<ArmBackend>> {
    absl::StatusOr<cell::CellConfig> cell = cell::LoadCellConfigFile("deploy/cells/sim_default.yaml");
    if (!cell.ok()) return cell.status();
    absl::StatusOr<sim::SimWorldConfig> config = sim::SimWorldConfigFromCell(*cell);
    if (!config.ok()) return config.status();
    absl::StatusOr<std::unique_ptr<sim::GatewaySimBackend>> backend =
        sim::GatewaySimBackend::Create(*config, cell::BoundsOf(cell->workspace));
    if (!backend.ok()) return backend.status();
    return std::unique_ptr<ArmBackend>(std::move(*backend));
  };
  params.expected_backend_name = "sim";
  params.expected_arms = {{"left", 6}, {"right", 6}};
  params.round_duration_s = 0.5;
  params.position_tolerance_rad = 0.02;
  params.takes_time = true;
  params.supports_capture = true;
  return params;
}

INSTANTIATE_TEST_SUITE_P(Sim, ArmBackendConformanceTest, ::testing::Values(SimParams()), ConformanceParamName);

}  // namespace
}  // namespace exs2d::arm_gateway::testing
