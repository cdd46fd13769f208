// The grounding service's configuration (services/grounding/config.yaml): which backend, its settings, and
// the service limits. Read once at start-up from a ConfigReader (every key overridable by
// EXS2D_GROUNDING_<KEY>); a bad value is INVALID_ARGUMENT naming the key, so the binary exits with it.
//
// Thread-safety: start-up only.
#ifndef EXS2D_SERVICES_GROUNDING_GROUNDING_CONFIG_H_
#define EXS2D_SERVICES_GROUNDING_GROUNDING_CONFIG_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "common/config/config_reader.h"
#include "common/service/backend_registry.h"
#include "services/grounding/backends/classical/classical_config.h"
#include "services/grounding/backends/learned/learned_config.h"
#include "services/grounding/backends/model/model_config.h"
#include "services/grounding/backends/oracle/oracle_config.h"
#include "services/grounding/grounder.h"
#include "services/grounding/grounding_service.h"

namespace exs2d::grounding {

struct GroundingConfig {
  std::string backend = "classical";  // "classical", "model", "learned" or "oracle" (sim only).
  GroundingServiceOptions service;
  ClassicalConfig classical;
  ModelBackendConfig model;
  learned::LearnedConfig learned;  // Its detection stage is `classical`.
  OracleConfig oracle;
};

absl::StatusOr<GroundingConfig> ReadGroundingConfig(ConfigReader& reader);

using GrounderRegistry = BackendRegistry<std::unique_ptr<Grounder>, GroundingConfig>;

// "classical", "model", "learned", "oracle", in that order (config key `backend`).
const GrounderRegistry& GroundingBackends();

// Builds the backend named by config.backend: loads models (onnx) or waits for the model server (kserve) up
// to its ready timeout. INVALID_ARGUMENT for an unknown backend (BackendRegistry's error) or a bad model
// file, UNAVAILABLE for a server that never became ready.
absl::StatusOr<std::unique_ptr<Grounder>> CreateGrounder(const GroundingConfig& config);

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_GROUNDING_CONFIG_H_
