// exs2d_coordinator: P-DCoord (docs/architecture.md §1 step 3, §6) behind exs2d.coordination.v1.CoordinationService.
// Config: services/coordinator/config.yaml (the cell YAML gives the arms, URDF, table and obstacles).
#include "common/cell/cell_config.h"
#include "common/cell/cell_model.h"
#include "common/service/service_main.h"
#include "services/coordinator/coordination_service.h"
#include "services/coordinator/coordinator_config.h"

namespace exs2d::coordinator {
namespace {

int Main(int argc, char** argv) {
  ServiceMain service("coordinator", "ExS2D coordinator (P-DCoord): levels, allocation, dual-arm motion", 50051,
                      argc, argv);
  absl::StatusOr<CoordinatorConfig> config = ReadCoordinatorConfig(service.config());
  service.ExitIfError(config.status());
  service.CheckAllKeysUsed();
  absl::StatusOr<cell::CellConfig> cell_config = cell::LoadCellConfigFile(config->cell_path);
  service.ExitIfError(cell_config.status());
  cell::CellModelOptions cell_options;
  cell_options.collision.padding_m = config->collision_padding_m;
  absl::StatusOr<std::unique_ptr<cell::CellModel>> cell = cell::CellModel::Create(*cell_config, cell_options);
  service.ExitIfError(cell.status());
  CoordinationServiceImpl impl(std::move(*cell), config->options);
  return service.Serve({BindService<exs2d::coordination::v1::CoordinationService>(&impl)});
}

}  // namespace
}  // namespace exs2d::coordinator

int main(int argc, char** argv) { return exs2d::coordinator::Main(argc, argv); }
