// The coordinator's configuration (services/coordinator/config.yaml): the cell file, the collision padding
// and the planner's options. Read once at start-up from a ConfigReader (every key overridable by
// EXS2D_COORDINATOR_<KEY>); a value out of its range is INVALID_ARGUMENT naming the key and the range, so the
// binary exits with it. A key left out keeps RoundPlannerOptions' default.
//
// Thread-safety: start-up only.
#ifndef EXS2D_SERVICES_COORDINATOR_COORDINATOR_CONFIG_H_
#define EXS2D_SERVICES_COORDINATOR_COORDINATOR_CONFIG_H_

#include <string>

#include "absl/status/statusor.h"
#include "common/config/config_reader.h"
#include "services/coordinator/coordination_service.h"

namespace exs2d::coordinator {

struct CoordinatorConfig {
  std::string cell_path = "deploy/cells/sim_default.yaml";
  // Against the other arm and the environment only; an arm's own links keep their real shapes.
  double collision_padding_m = 0.005;
  CoordinatorOptions options;
};

absl::StatusOr<CoordinatorConfig> ReadCoordinatorConfig(ConfigReader& reader);

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_COORDINATOR_CONFIG_H_
