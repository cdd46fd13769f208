#include "services/arm_gateway/gateway_config.h"

#include <cstdint>
#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/robot/collision_types.h"
#include "common/status/status_macros.h"

namespace exs2d::arm_gateway {
namespace {

absl::Status BadKey(ConfigReader& reader, const std::string& key, absl::string_view reason) {
  return absl::InvalidArgumentError(
      absl::StrCat("config key '", key, "' (or ", reader.EnvVarName(key), "): ", reason));
}

// "host" or "host:port" ("[v6]:port" for IPv6 literals); port 1..65535. Keeps `*port` when none is given.
absl::Status ParseAddress(ConfigReader& reader, const std::string& key, const std::string& value, std::string* host,
                          int* port) {
  std::string host_part = value;
  std::string port_part;
  if (!value.empty() && value.front() == '[') {
    const size_t close = value.find(']');
    if (close == std::string::npos) return BadKey(reader, key, absl::StrCat("unterminated '[' in '", value, "'"));
    host_part = value.substr(1, close - 1);
    if (close + 1 < value.size()) {
      if (value[close + 1] != ':') return BadKey(reader, key, absl::StrCat("expected host:port, got '", value, "'"));
      port_part = value.substr(close + 2);
    }
  } else if (const size_t colon = value.rfind(':'); colon != std::string::npos) {
    host_part = value.substr(0, colon);
    port_part = value.substr(colon + 1);
    if (host_part.find(':') != std::string::npos) {
      return BadKey(reader, key, absl::StrCat("write an IPv6 address as [addr]:port, got '", value, "'"));
    }
  }
  if (host_part.empty() || host_part.find_first_of(" \t/") != std::string::npos) {
    return BadKey(reader, key, absl::StrCat("expected host or host:port, got '", value, "'"));
  }
  if (value.rfind(':') == value.size() - 1 || (!port_part.empty() && port_part.find_first_not_of("0123456789") != std::string::npos)) {
    return BadKey(reader, key, absl::StrCat("port must be an integer in [1, 65535], got '", value, "'"));
  }
  if (!port_part.empty()) {
    int parsed = 0;
    if (!absl::SimpleAtoi(port_part, &parsed) || parsed < 1 || parsed > 65535) {
      return BadKey(reader, key, absl::StrCat("port must be an integer in [1, 65535], got '", value, "'"));
    }
    *port = parsed;
  }
  *host = host_part;
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<GatewayConfig> ReadGatewayConfig(ConfigReader& reader) {
  GatewayConfig config;
  ASSIGN_OR_RETURN(config.cell_path, reader.GetString("cell", std::string("deploy/cells/sim_default.yaml")));
  ASSIGN_OR_RETURN(config.backend.backend, ArmBackends().ReadName(reader, "sim"));
  ASSIGN_OR_RETURN(config.backend.elephant.wait_command_done, reader.GetBool("elephant.wait_command_done", false));
  ASSIGN_OR_RETURN(config.backend.elephant.poll_interval_s, reader.GetDouble("elephant.poll_interval_s", 0.001, 1.0, 0.02));
  ASSIGN_OR_RETURN(config.backend.elephant.full_scale_speed_deg_per_s,
                   reader.GetDouble("elephant.full_scale_speed_deg_per_s", 1.0, 1000.0, 108.0));
  ASSIGN_OR_RETURN(config.backend.elephant.command_timeout_s,
                   reader.GetDouble("elephant.command_timeout_s", 0.1, 600.0, 10.0));
  ASSIGN_OR_RETURN(config.backend.elephant.liveness_timeout_s,
                   reader.GetDouble("elephant.liveness_timeout_s", 0.02, 10.0, 0.3));
  ASSIGN_OR_RETURN(config.backend.sim.camera_noise_depth_m, reader.GetDouble("sim.camera_noise_depth_m", 0.0, 0.05, 0.0));
  ASSIGN_OR_RETURN(config.backend.sim.camera_noise_color, reader.GetDouble("sim.camera_noise_color", 0.0, 50.0, 0.0));
  ASSIGN_OR_RETURN(int64_t seed, reader.GetInt("sim.noise_seed", 0, INT64_MAX, 1));
  config.backend.sim.noise_seed = static_cast<uint64_t>(seed);
  ASSIGN_OR_RETURN(config.backend.sim.fault_injection_arm, reader.GetString("sim.fault_injection.arm", std::string()));
  ASSIGN_OR_RETURN(int64_t after_rounds, reader.GetInt("sim.fault_injection.after_rounds", 0, 1000000, 0));
  config.backend.sim.fault_injection_after_rounds = static_cast<int>(after_rounds);
  ASSIGN_OR_RETURN(int64_t max_worlds, reader.GetInt("sim.max_worlds", 1, 4096, 64));
  config.gateway.max_worlds = static_cast<int>(max_worlds);
  ASSIGN_OR_RETURN(int64_t per_client, reader.GetInt("sim.max_worlds_per_client", 1, 4096, 32));
  if (per_client > max_worlds) {
    return BadKey(reader, "sim.max_worlds_per_client",
                  absl::StrCat(per_client, " is more than sim.max_worlds = ", max_worlds));
  }
  config.gateway.max_worlds_per_client = static_cast<int>(per_client);
  // 0 = never; otherwise at least a second (the reaper wakes every timeout / 4) and at most a day.
  ASSIGN_OR_RETURN(config.gateway.world_idle_timeout_s,
                   reader.GetDouble("sim.world_idle_timeout_s", 0.0, 86400.0, 600.0));
  if (config.gateway.world_idle_timeout_s > 0 && config.gateway.world_idle_timeout_s < 1.0) {
    return BadKey(reader, "sim.world_idle_timeout_s", "must be 0 (never) or in [1, 86400] seconds");
  }
  ASSIGN_OR_RETURN(config.safety.start_tolerance_rad, reader.GetDouble("safety.start_tolerance_rad", 1e-4, 0.5, 0.01));
  ASSIGN_OR_RETURN(config.safety.speed_tolerance, reader.GetDouble("safety.speed_tolerance", 0.0, 1.0, 0.05));
  ASSIGN_OR_RETURN(config.safety.check_resolution_rad,
                   reader.GetDouble("safety.check_resolution_rad", 1e-3, 0.5, 0.02));
  ASSIGN_OR_RETURN(
      config.safety.support_clearance_m,
      reader.GetDouble("safety.support_clearance_m", 0.0, 0.05, robot::kDefaultSupportClearanceM));
  ASSIGN_OR_RETURN(config.gateway.progress_period_s, reader.GetDouble("progress_period_s", 0.001, 10.0, 0.1));
  return config;
}

absl::Status ApplyCellSettings(ConfigReader& reader, const GatewayConfig& config, cell::CellConfig* cell) {
  std::vector<std::string> names;
  for (const cell::ArmConfig& arm : cell->arms) names.push_back(arm.name);
  const std::string& fault_arm = config.backend.sim.fault_injection_arm;
  if (!fault_arm.empty() && cell->FindArm(fault_arm) == nullptr) {
    return BadKey(reader, "sim.fault_injection.arm",
                  absl::StrCat("no arm '", fault_arm, "' in cell ", cell->name, " (arms: ", absl::StrJoin(names, ", "),
                               "; empty turns fault injection off)"));
  }
  for (cell::ArmConfig& arm : cell->arms) {
    const std::string key = absl::StrCat("elephant.arms.", arm.name, ".address");
    if (!reader.Has(key)) continue;
    ASSIGN_OR_RETURN(std::string value, reader.GetString(key));
    RETURN_IF_ERROR(ParseAddress(reader, key, value, &arm.hardware.host, &arm.hardware.port));
  }
  return absl::OkStatus();
}

}  // namespace exs2d::arm_gateway
