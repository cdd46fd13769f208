# exs2d_subtask_generator configuration. Every key can be overridden by an environment variable:
# EXS2D_SUBTASK_GENERATOR_<KEY> with dots as underscores (vlm.base_url -> EXS2D_SUBTASK_GENERATOR_VLM_BASE_URL).
server:
  host: 127.0.0.1               # loopback for local runs; containers set 0.0.0.0
  port: 50053
  log_level: info
backend: rules                  # rules (embedded planner) | vlm (OpenAI-compatible chat API)
rules:
  stack_order: largest_first    # largest_first | nearest_first | farthest_first | scene_order
  target_choice: scene_order    # scene_order | nearest
  horizontal_symmetry_letters: BCDEHIKOX
  vertical_symmetry_letters: AHIMOTUVWXY
  half_turn_symmetry_letters: HINOSXZ   # "the letters that look the same upside down"
vlm:
  base_url: http://127.0.0.1:8000/v1     # vLLM, SGLang, llama.cpp server, Ollama (/v1), DashScope compatible mode
  model: Qwen/Qwen2.5-VL-7B-Instruct
  api_key_env: EXS2D_VLM_API_KEY          # the key itself never goes in this file
  prompt_dir: services/subtask_generator/prompts
  connect_timeout_s: 2
  request_timeout_s: 60
  max_attempts: 3
  structured_output: true
  repair_rounds: 1
  fallback_to_rules: false
