#include "services/grounding/backends/oracle/oracle_config.h"

#include "common/service/channel_config.h"
#include "common/status/status_macros.h"

namespace exs2d::grounding {

absl::Status ReadOracleConfig(ConfigReader& reader, OracleConfig& config) {
  ASSIGN_OR_RETURN(config.arm_gateway_target, reader.GetString("oracle.arm_gateway_target", config.arm_gateway_target));
  ChannelOptions security;
  RETURN_IF_ERROR(ReadChannelSecurity(reader, "oracle", security));
  config.tls = security.tls;
  config.token_file = security.token_file;
  ASSIGN_OR_RETURN(config.timeout_s, reader.GetDouble("oracle.timeout_s", 0.01, 600.0, config.timeout_s));
  ASSIGN_OR_RETURN(config.pixel_size_m, reader.GetDouble("oracle.pixel_size_m", 1e-4, 0.1, config.pixel_size_m));
  return absl::OkStatus();
}

}  // namespace exs2d::grounding
