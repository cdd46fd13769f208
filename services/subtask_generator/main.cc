// exs2d_subtask_generator: VL-SubGen (docs/architecture.md §1 step 1) behind exs2d.subtask.v1.SubtaskService.
// Config: services/subtask_generator/config.yaml; backends "rules" (embedded) and "vlm".
#include "common/service/service_main.h"
#include "common/status/status_macros.h"
#include "services/subtask_generator/backends/backend_factory.h"
#include "services/subtask_generator/subtask_service.h"

namespace exs2d::subtask {
namespace {

absl::StatusOr<SubtaskGeneratorConfig> ReadConfig(ConfigReader& reader) {
  SubtaskGeneratorConfig config;
  ASSIGN_OR_RETURN(config.backend, SubtaskBackends().ReadName(reader, "rules"));
  RulesBackendConfig& rules = config.rules;
  ASSIGN_OR_RETURN(rules.colors, reader.GetStringList("rules.colors", rules.colors));
  ASSIGN_OR_RETURN(rules.shapes, reader.GetStringList("rules.shapes", rules.shapes));
  ASSIGN_OR_RETURN(rules.horizontal_symmetry_letters,
                   reader.GetString("rules.horizontal_symmetry_letters", rules.horizontal_symmetry_letters));
  ASSIGN_OR_RETURN(rules.vertical_symmetry_letters,
                   reader.GetString("rules.vertical_symmetry_letters", rules.vertical_symmetry_letters));
  ASSIGN_OR_RETURN(rules.half_turn_symmetry_letters,
                   reader.GetString("rules.half_turn_symmetry_letters", rules.half_turn_symmetry_letters));
  ASSIGN_OR_RETURN(rules.next_to_max_distance_m,
                   reader.GetDouble("rules.next_to_max_distance_m", 0.001, 10, rules.next_to_max_distance_m));
  ASSIGN_OR_RETURN(std::string stack_order,
                   reader.GetString("rules.stack_order", std::string(StackOrderName(rules.stack_order))));
  absl::StatusOr<StackOrder> parsed_order = ParseStackOrder(stack_order);
  if (!parsed_order.ok()) return ConfigReader::KeyError("rules.stack_order", parsed_order.status().message());
  rules.stack_order = *parsed_order;
  ASSIGN_OR_RETURN(std::string target_choice,
                   reader.GetString("rules.target_choice", std::string(TargetChoiceName(rules.target_choice))));
  absl::StatusOr<TargetChoice> parsed_choice = ParseTargetChoice(target_choice);
  if (!parsed_choice.ok()) return ConfigReader::KeyError("rules.target_choice", parsed_choice.status().message());
  rules.target_choice = *parsed_choice;

  VlmBackendConfig& vlm = config.vlm;
  ASSIGN_OR_RETURN(vlm.base_url, reader.GetString("vlm.base_url", vlm.base_url));
  ASSIGN_OR_RETURN(vlm.model, reader.GetString("vlm.model", vlm.model));
  ASSIGN_OR_RETURN(vlm.api_key_env, reader.GetString("vlm.api_key_env", vlm.api_key_env));
  ASSIGN_OR_RETURN(vlm.prompt_dir, reader.GetString("vlm.prompt_dir", vlm.prompt_dir));
  ASSIGN_OR_RETURN(vlm.connect_timeout_s, reader.GetDouble("vlm.connect_timeout_s", 0.01, 600, vlm.connect_timeout_s));
  ASSIGN_OR_RETURN(vlm.request_timeout_s, reader.GetDouble("vlm.request_timeout_s", 0.01, 3600, vlm.request_timeout_s));
  ASSIGN_OR_RETURN(int64_t attempts, reader.GetInt("vlm.max_attempts", 1, 10, vlm.max_attempts));
  vlm.max_attempts = static_cast<int>(attempts);
  ASSIGN_OR_RETURN(vlm.initial_backoff_s, reader.GetDouble("vlm.initial_backoff_s", 0, 60, vlm.initial_backoff_s));
  ASSIGN_OR_RETURN(vlm.backoff_multiplier, reader.GetDouble("vlm.backoff_multiplier", 1, 10, vlm.backoff_multiplier));
  ASSIGN_OR_RETURN(vlm.max_backoff_s, reader.GetDouble("vlm.max_backoff_s", 0, 600, vlm.max_backoff_s));
  ASSIGN_OR_RETURN(vlm.max_retry_after_s, reader.GetDouble("vlm.max_retry_after_s", 0, 600, vlm.max_retry_after_s));
  ASSIGN_OR_RETURN(int64_t max_tokens, reader.GetInt("vlm.max_tokens", 16, 131072, vlm.max_tokens));
  vlm.max_tokens = static_cast<int>(max_tokens);
  ASSIGN_OR_RETURN(vlm.temperature, reader.GetDouble("vlm.temperature", 0, 2, vlm.temperature));
  ASSIGN_OR_RETURN(vlm.structured_output, reader.GetBool("vlm.structured_output", vlm.structured_output));
  ASSIGN_OR_RETURN(int64_t repair_rounds, reader.GetInt("vlm.repair_rounds", 0, 5, vlm.repair_rounds));
  vlm.repair_rounds = static_cast<int>(repair_rounds);
  ASSIGN_OR_RETURN(int64_t quality, reader.GetInt("vlm.jpeg_quality", 10, 100, vlm.jpeg_quality));
  vlm.jpeg_quality = static_cast<int>(quality);
  ASSIGN_OR_RETURN(vlm.send_image, reader.GetBool("vlm.send_image", vlm.send_image));
  ASSIGN_OR_RETURN(vlm.fallback_to_rules, reader.GetBool("vlm.fallback_to_rules", vlm.fallback_to_rules));
  return config;
}

int Main(int argc, char** argv) {
  ServiceMain service("subtask_generator", "ExS2D subtask generator (VL-SubGen): rules | vlm", 50053, argc, argv);
  absl::StatusOr<SubtaskGeneratorConfig> config = ReadConfig(service.config());
  service.ExitIfError(config.status());
  service.CheckAllKeysUsed();
  absl::StatusOr<std::unique_ptr<SubtaskBackend>> backend = CreateSubtaskBackend(*config);
  service.ExitIfError(backend.status());
  SubtaskServiceImpl impl(std::move(*backend));
  return service.Serve({BindService<exs2d::subtask::v1::SubtaskService>(&impl)});
}

}  // namespace
}  // namespace exs2d::subtask

int main(int argc, char** argv) { return exs2d::subtask::Main(argc, argv); }
