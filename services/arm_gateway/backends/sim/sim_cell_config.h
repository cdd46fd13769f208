// Builds the simulator's world configuration from the cell config (common/cell, deploy/cells/*.yaml), the
// single source of truth for arm bases, table, obstacles and camera.
//
// Frames and units: world frame, SI (the cell config's own). Each arm's URDF file is read here.
// Thread-safety: pure function (reads files).
// Errors: NOT_FOUND when a URDF file cannot be read; INVALID_ARGUMENT (from SimWorld::Create later) for
// values the simulator cannot represent (e.g. fx != fy).
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_CELL_CONFIG_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_CELL_CONFIG_H_

#include "absl/status/statusor.h"
#include "common/cell/cell_config.h"
#include "services/arm_gateway/backends/sim/sim_types.h"

namespace exs2d::arm_gateway::sim {

// Sensor noise is not part of the cell geometry; pass it (and physics tuning) separately.
struct SimCellOptions {
  SimPhysicsOptions physics;
  double color_noise_stddev = 0.0;
  double depth_noise_stddev_m = 0.0;
};

absl::StatusOr<SimWorldConfig> SimWorldConfigFromCell(const cell::CellConfig& cell,
                                                      const SimCellOptions& options = {});

}  // namespace exs2d::arm_gateway::sim

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_SIM_CELL_CONFIG_H_
