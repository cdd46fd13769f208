// The arm gateway's configuration (services/arm_gateway/config.yaml): typed, validated, every key overridable
// by EXS2D_ARM_GATEWAY_<KEY> (dots as underscores; common/config/config_reader.h).
//
// Two steps, because some keys depend on the cell: ReadGatewayConfig reads the keys that do not, then the
// caller loads the cell file named by `cell` and calls ApplyCellSettings, which
//   - overrides each arm's Pro 630 controller address from `elephant.arms.<arm>.address` ("host" or
//     "host:port"; env EXS2D_ARM_GATEWAY_ELEPHANT_ARMS_<ARM>_ADDRESS), so that a lab can point the gateway at
//     its controllers without editing the cell file;
//   - checks `sim.fault_injection.arm` against the cell's arms.
// Then ConfigReader::CheckAllKeysUsed rejects unknown keys (e.g. an address for an arm the cell lacks).
//
// Status codes: INVALID_ARGUMENT naming the key ("config key 'elephant.arms.left.address': ..."); the binary
// exits 2 on it. Thread-safety: start-up only (ConfigReader is not thread-safe).
#ifndef EXS2D_SERVICES_ARM_GATEWAY_GATEWAY_CONFIG_H_
#define EXS2D_SERVICES_ARM_GATEWAY_GATEWAY_CONFIG_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/cell/cell_config.h"
#include "common/config/config_reader.h"
#include "services/arm_gateway/arm_gateway_service.h"
#include "services/arm_gateway/backend_factory.h"
#include "services/arm_gateway/safety/trajectory_validator.h"

namespace exs2d::arm_gateway {

struct GatewayConfig {
  std::string cell_path;
  BackendSettings backend;
  SafetyOptions safety;
  GatewayOptions gateway;
};

absl::StatusOr<GatewayConfig> ReadGatewayConfig(ConfigReader& reader);

// Cell-dependent keys (see above); edits `cell` in place.
absl::Status ApplyCellSettings(ConfigReader& reader, const GatewayConfig& config, cell::CellConfig* cell);

}  // namespace exs2d::arm_gateway

#endif  // EXS2D_SERVICES_ARM_GATEWAY_GATEWAY_CONFIG_H_
