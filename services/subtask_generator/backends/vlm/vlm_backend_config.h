// Configuration of the "vlm" backend (a plain struct: the service maps its YAML onto it). Times in seconds.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_VLM_BACKEND_CONFIG_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_VLM_BACKEND_CONFIG_H_

#include <string>

namespace exs2d::subtask {

struct VlmBackendConfig {
  // OpenAI-compatible API root; requests go to {base_url}/chat/completions (vLLM, SGLang, llama.cpp server,
  // Ollama's /v1, DashScope compatible mode).
  std::string base_url = "http://127.0.0.1:8000/v1";
  std::string model = "Qwen/Qwen2.5-VL-7B-Instruct";
  // Name of the environment variable holding the API key; the key is sent as "Authorization: Bearer <key>".
  // Empty name, or the variable unset or empty: no Authorization header (local servers need none).
  std::string api_key_env = "EXS2D_VLM_API_KEY";
  // Folder of the prompt templates (README.md "Prompts"); relative paths resolve against the working dir.
  std::string prompt_dir = "services/subtask_generator/prompts";

  double connect_timeout_s = 2.0;   // Per attempt, and never beyond the caller's deadline.
  double request_timeout_s = 60.0;  // Whole attempt (connect + send + model time + receive), same bound.
  int max_attempts = 3;             // Transport attempts per model call (429, 5xx, timeouts are retried).
  double initial_backoff_s = 0.25;  // Backoff before the 2nd attempt; multiplied for each next one.
  double backoff_multiplier = 2.0;
  double max_backoff_s = 4.0;       // Cap on computed backoff.
  double max_retry_after_s = 30.0;  // Cap on a server's Retry-After.

  int max_tokens = 2048;
  double temperature = 0.0;
  // Send response_format = {type: json_schema, ...}. Turn off for servers without structured output.
  bool structured_output = true;
  int repair_rounds = 1;    // Times the model is shown its invalid answer and the reason.
  int jpeg_quality = 90;    // For images that arrive raw or PNG and are re-encoded as JPEG.
  bool send_image = true;   // false: text-only prompts (a model without vision).

  // When the model fails (unreachable, invalid plan after repair...), answer with the rules backend and say so
  // in SubtaskPlan::fallback_reason. Never for a bad request (INVALID_ARGUMENT).
  bool fallback_to_rules = false;
};

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_BACKENDS_VLM_VLM_BACKEND_CONFIG_H_
