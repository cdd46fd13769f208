// Builds the configured arm backend for a cell, chosen by name (config key `backend`) from ArmBackends():
//   "sim"      MuJoCo worlds (a WorldFactory: many independent worlds per process)
//   "elephant" the Pro 630 arms over their TCP protocol (addresses from the cell's hardware fields)
//   "fake"     instant, deterministic arms for other services' tests
// Status codes: INVALID_ARGUMENT for an unknown backend name (BackendRegistry's error: the key and the known
// names) or bad options; what the backend's Create returns otherwise (UNAVAILABLE for an unreachable Pro 630
// controller).
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKEND_FACTORY_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKEND_FACTORY_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"
#include "common/service/backend_registry.h"
#include "services/arm_gateway/arm_backend.h"

namespace exs2d::arm_gateway {

struct ElephantSettings {
  bool wait_command_done = false;       // false: poll check_running (one connection per arm).
  double poll_interval_s = 0.02;
  double full_scale_speed_deg_per_s = 108.0;
  double command_timeout_s = 10.0;
  // Reply deadline, inside a round, of the commands a controller answers at once: a controller silent this
  // long is faulted and the other arm stopped (Pro630ClientOptions::liveness_timeout).
  double liveness_timeout_s = 0.3;
};

struct SimSettings {
  double camera_noise_depth_m = 0.0;
  double camera_noise_color = 0.0;
  uint64_t noise_seed = 1;
  // Test hook (sim.fault_injection.*, see SimFaultInjection): in every world, once `after_rounds` rounds have
  // completed since its last reset, the next round moving this arm faults it halfway. Empty: off.
  std::string fault_injection_arm;
  int fault_injection_after_rounds = 0;
};

struct BackendSettings {
  std::string backend = "sim";
  ElephantSettings elephant;
  SimSettings sim;
};

struct CellBackends {
  std::unique_ptr<ArmBackend> default_world;
  std::unique_ptr<WorldFactory> factory;  // Null for hardware and fake cells.
};

using ArmBackendRegistry = BackendRegistry<CellBackends, cell::CellModel, BackendSettings>;

// "sim", "elephant", "fake", in that order.
const ArmBackendRegistry& ArmBackends();

// The backend named by settings.backend, built for `cell`.
absl::StatusOr<CellBackends> MakeCellBackends(std::shared_ptr<const cell::CellModel> cell,
                                              const BackendSettings& settings);

}  // namespace exs2d::arm_gateway

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKEND_FACTORY_H_
