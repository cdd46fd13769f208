#include "services/subtask_generator/backends/backend_factory.h"

#include "services/subtask_generator/backends/rules/rules_backend.h"
#include "services/subtask_generator/backends/vlm/vlm_backend.h"

namespace exs2d::subtask {
namespace {

// The vlm backend, with the rules backend behind it when vlm.fallback_to_rules is set.
absl::StatusOr<std::unique_ptr<VlmBackend>> MakeVlm(const SubtaskGeneratorConfig& config) {
  std::unique_ptr<SubtaskBackend> fallback;
  if (config.vlm.fallback_to_rules) {
    absl::StatusOr<std::unique_ptr<RulesBackend>> rules = RulesBackend::Create(config.rules);
    if (!rules.ok()) return rules.status();
    fallback = *std::move(rules);
  }
  return VlmBackend::Create(config.vlm, std::move(fallback));
}

}  // namespace

const SubtaskBackendRegistry& SubtaskBackends() {
  static const SubtaskBackendRegistry* const registry = [] {
    auto* backends = new SubtaskBackendRegistry("subtask backend", "backend");
    backends->Register(std::string(RulesBackend::kName), [](const SubtaskGeneratorConfig& config) {
      return RulesBackend::Create(config.rules);
    });
    backends->Register(std::string(VlmBackend::kName), MakeVlm);
    return backends;
  }();
  return *registry;
}

absl::StatusOr<std::unique_ptr<SubtaskBackend>> CreateSubtaskBackend(const SubtaskGeneratorConfig& config) {
  return SubtaskBackends().Create(config.backend, config);
}

}  // namespace exs2d::subtask
