// Configuration of the oracle grounding backend (oracle_grounder.h), the `oracle:` section of the grounding
// config: where the arm gateway that holds the simulated worlds listens, and the grid the masks are drawn
// on. Every key is overridable as EXS2D_GROUNDING_ORACLE_<KEY> (tools/stack.sh sets the target).
//
// Thread-safety: plain value; ReadOracleConfig runs at start-up. Errors: INVALID_ARGUMENT naming the key.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_ORACLE_ORACLE_CONFIG_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_ORACLE_ORACLE_CONFIG_H_

#include <string>

#include "absl/status/status.h"
#include "common/config/config_reader.h"

namespace exs2d::grounding {

struct OracleConfig {
  std::string arm_gateway_target;  // host:port (or any gRPC target) of the arm gateway; required.
  double timeout_s = 5.0;          // Per GetWorldTruth call (bounded by the request's own deadline).
  double pixel_size_m = 0.003125;  // Heightmap grid of the masks (Ravens').
};

// Reads `oracle.arm_gateway_target`, `oracle.timeout_s` and `oracle.pixel_size_m` (an empty target is
// accepted here and refused by OracleGrounder::Create, so other backends need no gateway).
absl::Status ReadOracleConfig(ConfigReader& reader, OracleConfig& config);

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_ORACLE_ORACLE_CONFIG_H_
