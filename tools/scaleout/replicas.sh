# Sourced by tools/scaleout/scaleout_bench.sh and test/scaleout_smoke_test.sh: starts exs2d_grounding
# replicas and a sim arm gateway on 127.0.0.1 (gRPC and /metrics on free ports) and stops them.
#
#   start_replica BIN_DIR LOG_DIR NAME [CPU_LIST]   # CPU_LIST: run under `taskset -c CPU_LIST`
#   -> appends to REPLICA_PIDS, REPLICA_TARGETS (host:port) and REPLICA_METRICS (host:port)
#   start_gateway BIN_DIR LOG_DIR                   # -> GATEWAY_TARGET (its pid joins REPLICA_PIDS)
#   stop_replicas
REPLICA_PIDS=()
REPLICA_TARGETS=()
REPLICA_METRICS=()

GATEWAY_TARGET=""

# Starts SERVICE (grounding, arm_gateway) with its sample config; waits for its listening lines.
# -> _STARTED_TARGET, _STARTED_METRICS
_start_service() {
  local bin_dir="$1" log_dir="$2" name="$3" service="$4" cpus="${5:-}"
  local source_dir="${EXS2D_SOURCE_DIR:-$(pwd)}"
  local upper="${service^^}"
  local log="$log_dir/$name.log"
  local -a prefix=()
  [[ -n "$cpus" ]] && prefix=(taskset -c "$cpus")
  env "EXS2D_${upper}_SERVER_HOST=127.0.0.1" "EXS2D_${upper}_SERVER_METRICS_PORT=-1" \
    "${prefix[@]}" "$bin_dir/exs2d_$service" --port 0 \
    --config "$source_dir/services/$service/config.yaml" >"$log" 2>&1 </dev/null &
  local pid=$!
  REPLICA_PIDS+=("$pid")
  local i listening="" metrics=""
  for ((i = 0; i < 600; i++)); do
    listening="$(grep -m1 '^EXS2D_LISTENING ' "$log" 2>/dev/null || true)"
    metrics="$(grep -m1 '^EXS2D_METRICS ' "$log" 2>/dev/null || true)"
    [[ -n "$listening" && -n "$metrics" ]] && break
    if ! kill -0 "$pid" 2>/dev/null; then
      echo "replicas.sh: $name exited; its log:" >&2
      cat "$log" >&2
      return 1
    fi
    sleep 0.1
  done
  if [[ -z "$listening" || -z "$metrics" ]]; then
    echo "replicas.sh: $name did not print EXS2D_LISTENING and EXS2D_METRICS in 60 s; see $log" >&2
    return 1
  fi
  _STARTED_TARGET="127.0.0.1:${listening##*:}"
  _STARTED_METRICS="${metrics#EXS2D_METRICS }"
}

start_replica() {
  _start_service "$1" "$2" "$3" grounding "${4:-}" || return 1
  REPLICA_TARGETS+=("$_STARTED_TARGET")
  REPLICA_METRICS+=("$_STARTED_METRICS")
}

# The sim arm gateway (services/arm_gateway/config.yaml: backend sim, deploy/cells/sim_default.yaml),
# from the source folder so its relative cell path resolves.
start_gateway() {
  _start_service "$1" "$2" arm_gateway arm_gateway || return 1
  GATEWAY_TARGET="$_STARTED_TARGET"
}

stop_replicas() {
  local pid
  for pid in "${REPLICA_PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${REPLICA_PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
  REPLICA_PIDS=()
  REPLICA_TARGETS=()
  REPLICA_METRICS=()
  GATEWAY_TARGET=""
}
