// Configuration of the oracle grounding backend (oracle_grounder.h), the `oracle:` section of the grounding
// config: where the arm gateway that holds the simulated worlds listens and how the channel to it is secured
// (TLS, mutual TLS, a bearer token: the same keys as every other client section, common/service/
// channel_config.h), and the grid the masks are drawn on. Every key is overridable as
// EXS2D_GROUNDING_ORACLE_<KEY> (tools/stack.sh sets the target).
//
// Thread-safety: plain value; ReadOracleConfig runs at start-up. Errors: INVALID_ARGUMENT naming the key.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_ORACLE_ORACLE_CONFIG_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_ORACLE_ORACLE_CONFIG_H_

#include <string>

#include "absl/status/status.h"
#include "common/client/channel_factory.h"
#include "common/config/config_reader.h"

namespace exs2d::grounding {

struct OracleConfig {
  std::string arm_gateway_target;  // host:port (or any gRPC target) of the arm gateway; required.
  ChannelTlsOptions tls;           // oracle.tls.*: off unless enabled (the gateway's server.tls decides).
  std::string token_file;          // oracle.token_file: bearer token for a gateway with auth; "" = none.
  double timeout_s = 5.0;          // Per GetWorldTruth call (bounded by the request's own deadline).
  double pixel_size_m = 0.003125;  // Heightmap grid of the masks (Ravens').
};

// Reads `oracle.arm_gateway_target`, `oracle.tls.{enabled, ca_file, cert_file, key_file, server_name}`,
// `oracle.token_file`, `oracle.timeout_s` and `oracle.pixel_size_m` (an empty target is accepted here and
// refused by OracleGrounder::Create, so other backends need no gateway).
absl::Status ReadOracleConfig(ConfigReader& reader, OracleConfig& config);

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_ORACLE_ORACLE_CONFIG_H_
