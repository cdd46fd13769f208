# exs2d_orchestrator configuration. Every key can be overridden by an environment variable:
# EXS2D_ORCHESTRATOR_<KEY> with dots as underscores (store.path -> EXS2D_ORCHESTRATOR_STORE_PATH).
server:
  host: 127.0.0.1               # loopback for local runs; containers set 0.0.0.0 (EXS2D_ORCHESTRATOR_SERVER_HOST)
  port: 50050
  log_level: info
  shutdown_grace_s: 10
store:
  path: exs2d-tasks.db           # SQLite (WAL); ":memory:" keeps nothing across restarts
  max_database_bytes: 1073741824 # new tasks RESOURCE_EXHAUSTED above 1 GiB in use (0 = no cap); reads keep working
  max_page_bytes: 2097152        # ListTasks pages end before 2 MiB of tasks
  retention:                     # finished tasks only, oldest first, checked at every new task
    max_age_s: 2592000           # 30 days (0 = keep)
    max_tasks: 10000             # (0 = no limit)
    max_bytes: 536870912         # 512 MiB in use (0 = no limit)
recording:
  enabled: false                 # one MCAP file per task (Foxglove Studio; GetTaskRecording, exs2dctl recording)
  dir: exs2d-recordings          # <dir>/<task id>.mcap
cell:
  id: sim_default
  simulated: true                # false for a hardware cell: one task at a time
  arm_gateway:
    target: 127.0.0.1:50054
    timeout_s: 30
grounding:
  target: dns:///127.0.0.1:50052 # every address the name resolves to, round-robin
  timeout_s: 10
subtask_generator:
  target: 127.0.0.1:50053
  timeout_s: 60
coordinator:
  target: 127.0.0.1:50051
  timeout_s: 20
loop:
  default_max_rounds: 20
  max_retries_per_subtask: 2
  max_replans: 2
  verify_tolerance_m: 0.03
  verify_yaw_tolerance_deg: 15   # a kit piece in its hole must be turned like it, modulo its shape's symmetry
  default_deadline_s: 900
  round_timeout_s: 120
  hardware_queue_capacity: 4
  speculative_grounding: true    # ground the subtasks expected next alongside DescribeScene (same observation)
  retry_initial_backoff_s: 0.1   # a dependency's UNAVAILABLE is retried after 0.1 s, doubling (+-20 % jitter) ...
  retry_max_backoff_s: 2         # ... up to 2 s a wait,
  dependency_outage_limit_s: 20  # until one call has failed for 20 s (a lasting outage: the task fails FAILED)
  dependency_retry_budget_s: 60  # or the task has waited 60 s on retries in all
  stop_timeout_s: 6              # a task ending early tells the arms to stop, retrying for up to 6 s
  cleanup_timeout_s: 3           # then EvaluateWorld and DeleteWorld get 3 s each (shutdown: 6 + 3 s < the 10 s grace)
  gateway_scene_check: true      # send each round's scene to the gateway's safety layer (arms and carried objects vs the scene)
  capture_color_encoding: raw_rgb8   # raw_rgb8 | png | jpeg. Lossless is what grounding is measured on: JPEG blurs
                                     # the thin zone outlines (a red zone reads pink). raw: ~0.9 MB a frame, no codec time
