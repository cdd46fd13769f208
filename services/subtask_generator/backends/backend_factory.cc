#include "services/subtask_generator/backends/backend_factory.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "services/subtask_generator/backends/rules/rules_backend.h"
#include "services/subtask_generator/backends/vlm/vlm_backend.h"

namespace exs2d::subtask {

std::vector<std::string> SubtaskBackendNames() {
  return {std::string(RulesBackend::kName), std::string(VlmBackend::kName)};
}

absl::StatusOr<std::unique_ptr<SubtaskBackend>> CreateSubtaskBackend(const SubtaskGeneratorConfig& config) {
  if (config.backend == RulesBackend::kName) {
    auto rules = RulesBackend::Create(config.rules);
    if (!rules.ok()) return rules.status();
    return std::unique_ptr<SubtaskBackend>(*std::move(rules));
  }
  if (config.backend == VlmBackend::kName) {
    std::unique_ptr<SubtaskBackend> fallback;
    if (config.vlm.fallback_to_rules) {
      auto rules = RulesBackend::Create(config.rules);
      if (!rules.ok()) return rules.status();
      fallback = *std::move(rules);
    }
    auto vlm = VlmBackend::Create(config.vlm, std::move(fallback));
    if (!vlm.ok()) return vlm.status();
    return std::unique_ptr<SubtaskBackend>(*std::move(vlm));
  }
  return absl::InvalidArgumentError(absl::StrCat("backend \"", config.backend, "\" is unknown; known backends: ",
                                                 absl::StrJoin(SubtaskBackendNames(), ", ")));
}

}  // namespace exs2d::subtask
