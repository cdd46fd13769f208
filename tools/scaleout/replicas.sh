# Sourced by tools/scaleout/scaleout_bench.sh and test/scaleout_smoke_test.sh: starts exs2d_grounding
# replicas on 127.0.0.1 (gRPC and /metrics on free ports) and stops them.
#
#   start_replica BUILD_DIR LOG_DIR NAME [CPU_LIST]   # CPU_LIST: run under `taskset -c CPU_LIST`
#   -> appends to REPLICA_PIDS, REPLICA_TARGETS (host:port) and REPLICA_METRICS (host:port)
#   stop_replicas
REPLICA_PIDS=()
REPLICA_TARGETS=()
REPLICA_METRICS=()

start_replica() {
  local build_dir="$1" log_dir="$2" name="$3" cpus="${4:-}"
  local source_dir="${EXS2D_SOURCE_DIR:-$(pwd)}"
  local log="$log_dir/$name.log"
  local -a prefix=()
  [[ -n "$cpus" ]] && prefix=(taskset -c "$cpus")
  EXS2D_GROUNDING_SERVER_HOST=127.0.0.1 EXS2D_GROUNDING_SERVER_METRICS_PORT=-1 \
    "${prefix[@]}" "$build_dir/bin/exs2d_grounding" --port 0 \
    --config "$source_dir/services/grounding/config.yaml" >"$log" 2>&1 </dev/null &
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
  REPLICA_TARGETS+=("127.0.0.1:${listening##*:}")
  REPLICA_METRICS+=("${metrics#EXS2D_METRICS }")
}

stop_replicas() {
  local pid
  for pid in "${REPLICA_PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${REPLICA_PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
  REPLICA_PIDS=()
  REPLICA_TARGETS=()
  REPLICA_METRICS=()
}
