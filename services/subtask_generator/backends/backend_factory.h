// Chooses the subtask backend by name from config (key `backend`: "rules", the embedded default, or "vlm")
// through SubtaskBackends(). The service's YAML maps onto SubtaskGeneratorConfig (README.md "Config keys").
//
// Thread-safety: CreateSubtaskBackend is safe to call from any thread.
// Errors: INVALID_ARGUMENT for an unknown backend name (BackendRegistry's error: the key and the known names)
// or a bad backend config; start-up should exit with that message.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_BACKEND_FACTORY_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_BACKEND_FACTORY_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/service/backend_registry.h"
#include "services/subtask_generator/backends/rules/rules_backend_config.h"
#include "services/subtask_generator/backends/vlm/vlm_backend_config.h"
#include "services/subtask_generator/subtask_backend.h"

namespace exs2d::subtask {

struct SubtaskGeneratorConfig {
  std::string backend = "rules";  // "rules" or "vlm".
  RulesBackendConfig rules;       // Also the vlm backend's fallback when vlm.fallback_to_rules is set.
  VlmBackendConfig vlm;
};

using SubtaskBackendRegistry = BackendRegistry<std::unique_ptr<SubtaskBackend>, SubtaskGeneratorConfig>;

// "rules", "vlm", in that order.
const SubtaskBackendRegistry& SubtaskBackends();

// The backend named by config.backend.
absl::StatusOr<std::unique_ptr<SubtaskBackend>> CreateSubtaskBackend(const SubtaskGeneratorConfig& config);

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_BACKEND_FACTORY_H_
