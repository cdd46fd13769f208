// Chooses the subtask backend by name from config ("rules", the embedded default, or "vlm"). The service's
// YAML maps onto SubtaskGeneratorConfig (README.md "Config keys").
//
// Thread-safety: CreateSubtaskBackend is safe to call from any thread.
// Errors: INVALID_ARGUMENT for an unknown backend name (the message lists the known ones) or a bad backend
// config; start-up should exit with that message.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_BACKEND_FACTORY_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_BACKEND_FACTORY_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/subtask_generator/backends/rules/rules_backend_config.h"
#include "services/subtask_generator/backends/vlm/vlm_backend_config.h"
#include "services/subtask_generator/subtask_backend.h"

namespace exs2d::subtask {

struct SubtaskGeneratorConfig {
  std::string backend = "rules";  // "rules" or "vlm".
  RulesBackendConfig rules;       // Also the vlm backend's fallback when vlm.fallback_to_rules is set.
  VlmBackendConfig vlm;
};

// "rules", "vlm".
std::vector<std::string> SubtaskBackendNames();

absl::StatusOr<std::unique_ptr<SubtaskBackend>> CreateSubtaskBackend(const SubtaskGeneratorConfig& config);

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_BACKEND_FACTORY_H_
