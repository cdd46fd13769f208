#!/usr/bin/env bash
# Runs the five ExS2D services as local processes on 127.0.0.1 (free ports), with the simulated cell.
#
#   tools/stack.sh start <build_dir> <run_dir> [--grounding-replicas N] [--backend sim|fake] [--cell FILE]
#                                              [--grounder NAME] [--grounder-config FILE] [--timeout S]
#   tools/stack.sh status <run_dir>
#   tools/stack.sh stop <run_dir> [--timeout S]
#
# start: launches arm_gateway, coordinator, N grounding replicas and subtask_generator with --port 0, reads
#   each one's "EXS2D_LISTENING <host>:<port>" line, then the orchestrator wired to them (grounding through
#   the round-robin target ipv4:127.0.0.1:p1,127.0.0.1:p2,...), waits until every process answers SERVING
#   (exs2d_health_probe), and writes
#     <run_dir>/addresses.env   EXS2D_ADDRESS (the orchestrator) and EXS2D_<SERVICE>_ADDRESS for each service,
#                               EXS2D_GROUNDING_ADDRESSES (comma list) and EXS2D_GROUNDING_TARGET
#                               and EXS2D_METRICS_ADDRESS (the orchestrator's /metrics and console)
#     <run_dir>/prometheus.yml  a Prometheus config scraping every process's /metrics (job = process name)
#     <run_dir>/pids            "<name> <pid>" per process, in start order
#     <run_dir>/<name>.log      stdout and stderr of each process
#     <run_dir>/tasks.db        the orchestrator's task store
#   On any failure it prints the failing log's tail, stops what it started and exits 1. Bounded by --timeout
#   seconds (default 60, or EXS2D_STACK_TIMEOUT_S) for start-up and health.
#   --grounder NAME: the grounding backend (EXS2D_GROUNDING_BACKEND: classical, model, learned, oracle); the
#   oracle grounder is given the arm gateway's address (EXS2D_GROUNDING_ORACLE_ARM_GATEWAY_TARGET). Without
#   it the grounding config decides. --grounder-config FILE: the grounding service's config file instead of
#   services/grounding/config.yaml (e.g. a learned model's paths). After start-up the grounding log must
#   name the backend that was asked for.
# stop: SIGTERM to every process (orchestrator first), waits up to --timeout seconds (default 20) for each to
#   exit after its graceful shutdown, then SIGKILL. Exits 0 when every process was gone by SIGTERM.
# status: prints each process's health; exits 0 when all are SERVING.
#
# Sample configs come from services/<name>/config.yaml (a service without one runs on its defaults); every
# setting is overridable by environment variables (EXS2D_<SERVICE>_<KEY>), which this script uses for the
# listen host, the task store and the orchestrator's targets, and which callers may export too.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

die() { printf 'stack.sh: %s\n' "$*" >&2; exit 1; }
log() { printf '[stack] %s\n' "$*" >&2; }

usage() {
  sed -n '4,7p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

now_ms() { date +%s%3N; }

# Prints the tail of a log for failure messages.
show_log() {
  local file="$1"
  if [[ -f "$file" ]]; then
    printf -- '---- last lines of %s ----\n' "$file" >&2
    tail -n 30 "$file" >&2
    printf -- '----\n' >&2
  fi
}

# stop_all <run_dir> <timeout_s>: SIGTERM in reverse start order, bounded wait, then SIGKILL.
stop_all() {
  local run_dir="$1" timeout_s="$2"
  [[ -f "$run_dir/pids" ]] || return 0
  local -a names=() pids=()
  local name pid
  while read -r name pid; do
    [[ -n "${pid:-}" ]] || continue
    names=("$name" "${names[@]}")
    pids=("$pid" "${pids[@]}")
  done <"$run_dir/pids"
  local i clean=0
  for i in "${!pids[@]}"; do
    if kill -0 "${pids[$i]}" 2>/dev/null; then kill -TERM "${pids[$i]}" 2>/dev/null || true; fi
  done
  local deadline=$(($(now_ms) + timeout_s * 1000))
  for i in "${!pids[@]}"; do
    while kill -0 "${pids[$i]}" 2>/dev/null && (($(now_ms) < deadline)); do sleep 0.05; done
    if kill -0 "${pids[$i]}" 2>/dev/null; then
      log "${names[$i]} (pid ${pids[$i]}) did not stop within ${timeout_s}s: SIGKILL"
      kill -KILL "${pids[$i]}" 2>/dev/null || true
      clean=1
    fi
  done
  rm -f "$run_dir/pids"
  return "$clean"
}

cmd_start() {
  [[ $# -ge 2 ]] || usage
  local build_dir run_dir
  build_dir="$(cd "$1" 2>/dev/null && pwd)" || die "build dir '$1' does not exist"
  mkdir -p "$2"
  run_dir="$(cd "$2" && pwd)"
  shift 2
  local replicas=1 backend=sim cell="$ROOT/deploy/cells/sim_default.yaml" grounder="" grounder_config=""
  local timeout_s="${EXS2D_STACK_TIMEOUT_S:-60}"
  while [[ $# -gt 0 ]]; do
    case "$1" in
      --grounding-replicas) replicas="${2:?--grounding-replicas needs a number}"; shift 2 ;;
      --grounding-replicas=*) replicas="${1#*=}"; shift ;;
      --backend) backend="${2:?--backend needs sim or fake}"; shift 2 ;;
      --backend=*) backend="${1#*=}"; shift ;;
      --cell) cell="${2:?--cell needs a file}"; shift 2 ;;
      --cell=*) cell="${1#*=}"; shift ;;
      --grounder) grounder="${2:?--grounder needs a backend name}"; shift 2 ;;
      --grounder=*) grounder="${1#*=}"; shift ;;
      --grounder-config) grounder_config="${2:?--grounder-config needs a file}"; shift 2 ;;
      --grounder-config=*) grounder_config="${1#*=}"; shift ;;
      --timeout) timeout_s="${2:?--timeout needs seconds}"; shift 2 ;;
      --timeout=*) timeout_s="${1#*=}"; shift ;;
      *) die "unknown option '$1'" ;;
    esac
  done
  if [[ -n "$grounder" && ! "$grounder" =~ ^(classical|model|learned|oracle)$ ]]; then
    die "--grounder must be classical, model, learned or oracle (got '$grounder')"
  fi
  if [[ -n "$grounder_config" ]]; then
    [[ -f "$grounder_config" ]] || die "grounder config '$grounder_config' does not exist"
    grounder_config="$(cd "$(dirname "$grounder_config")" && pwd)/$(basename "$grounder_config")"
  fi
  [[ "$replicas" =~ ^[1-9][0-9]*$ && "$replicas" -le 16 ]] || die "--grounding-replicas must be 1..16"
  [[ "$timeout_s" =~ ^[1-9][0-9]*$ ]] || die "--timeout must be a positive number of seconds"
  [[ "$backend" == sim || "$backend" == fake ]] || die "--backend must be sim or fake (loopback only)"
  [[ -f "$cell" ]] || die "cell file '$cell' does not exist"
  cell="$(cd "$(dirname "$cell")" && pwd)/$(basename "$cell")"
  local probe="$build_dir/bin/exs2d_health_probe"
  local service
  for service in arm_gateway coordinator grounding subtask_generator orchestrator; do
    [[ -x "$build_dir/bin/exs2d_$service" ]] || die "$build_dir/bin/exs2d_$service is not built"
  done
  [[ -x "$probe" ]] || die "$probe is not built"
  log "plaintext on loopback only: every service on 127.0.0.1, no TLS, no bearer tokens (for mutual TLS and" \
    "tokens use docker-compose or deploy/k8s: docs/deployment.md, Security)"
  if [[ -f "$run_dir/pids" ]]; then
    die "$run_dir already holds a running stack (tools/stack.sh stop $run_dir first)"
  fi
  : >"$run_dir/pids"
  echo "$build_dir" >"$run_dir/build_dir"
  rm -f "$run_dir/addresses.env"

  local deadline=$(($(now_ms) + timeout_s * 1000))
  local -A address=()
  local -A metrics=()
  local -a order=()

  fail() {
    log "$1"
    [[ -n "${2:-}" ]] && show_log "$2"
    stop_all "$run_dir" 10 || true
    exit 1
  }

  # launch <name> <service> [env...]: starts one process with --port 0 and waits for its listening line.
  launch() {
    local name="$1" service="$2"
    shift 2
    local upper
    upper="$(tr '[:lower:]' '[:upper:]' <<<"$service")"
    local logfile="$run_dir/$name.log"
    local -a args=(--port 0)
    if [[ "$service" == grounding && -n "$grounder_config" ]]; then
      args+=(--config "$grounder_config")
    elif [[ -f "$ROOT/services/$service/config.yaml" ]]; then
      args+=(--config "$ROOT/services/$service/config.yaml")
    fi
    (
      cd "$ROOT"
      export "EXS2D_${upper}_SERVER_HOST=127.0.0.1"
      # Prometheus /metrics on a free port too (printed as EXS2D_METRICS before the listening line).
      export "EXS2D_${upper}_SERVER_METRICS_PORT=-1"
      local assignment
      for assignment in "$@"; do export "${assignment?}"; done
      exec "$build_dir/bin/exs2d_$service" "${args[@]}" </dev/null >"$logfile" 2>&1
    ) &
    local pid=$!
    echo "$name $pid" >>"$run_dir/pids"
    local line=""
    while :; do
      line="$(grep -m1 '^EXS2D_LISTENING ' "$logfile" 2>/dev/null || true)"
      [[ -n "$line" ]] && break
      kill -0 "$pid" 2>/dev/null || fail "$name exited before listening" "$logfile"
      (($(now_ms) < deadline)) || fail "$name did not report EXS2D_LISTENING within ${timeout_s}s" "$logfile"
      sleep 0.05
    done
    local port="${line##*:}"
    address[$name]="127.0.0.1:$port"
    line="$(grep -m1 '^EXS2D_METRICS ' "$logfile" 2>/dev/null || true)"
    metrics[$name]="${line#EXS2D_METRICS }"
    order+=("$name")
    log "$name listening on ${address[$name]} (pid $pid)"
  }

  launch arm_gateway arm_gateway "EXS2D_ARM_GATEWAY_BACKEND=$backend" "EXS2D_ARM_GATEWAY_CELL=$cell"
  launch coordinator coordinator "EXS2D_COORDINATOR_CELL=$cell"
  local i grounding_list=""
  local -a grounding_env=()
  [[ -n "$grounder" ]] && grounding_env+=("EXS2D_GROUNDING_BACKEND=$grounder")
  [[ "$grounder" == oracle ]] && grounding_env+=("EXS2D_GROUNDING_ORACLE_ARM_GATEWAY_TARGET=${address[arm_gateway]}")
  for ((i = 1; i <= replicas; i++)); do
    launch "grounding_$i" grounding ${grounding_env[@]+"${grounding_env[@]}"}
    grounding_list+="${grounding_list:+,}${address[grounding_$i]}"
  done
  launch subtask_generator subtask_generator
  local grounding_target="ipv4:$grounding_list"
  launch orchestrator orchestrator \
    "EXS2D_ORCHESTRATOR_STORE_PATH=$run_dir/tasks.db" \
    "EXS2D_ORCHESTRATOR_CELL_ARM_GATEWAY_TARGET=${address[arm_gateway]}" \
    "EXS2D_ORCHESTRATOR_GROUNDING_TARGET=$grounding_target" \
    "EXS2D_ORCHESTRATOR_SUBTASK_GENERATOR_TARGET=${address[subtask_generator]}" \
    "EXS2D_ORCHESTRATOR_COORDINATOR_TARGET=${address[coordinator]}"

  local name
  for name in "${order[@]}"; do
    while ! "$probe" --addr="${address[$name]}" --timeout_s=2 >/dev/null 2>&1; do
      (($(now_ms) < deadline)) || fail "$name at ${address[$name]} is not SERVING after ${timeout_s}s" \
        "$run_dir/$name.log"
      sleep 0.1
    done
  done

  if [[ -n "$grounder" ]]; then
    for ((i = 1; i <= replicas; i++)); do
      grep -q "grounding backend \"$grounder\" ready" "$run_dir/grounding_$i.log" ||
        fail "grounding_$i does not report backend \"$grounder\" ready" "$run_dir/grounding_$i.log"
    done
  fi

  {
    echo "# written by tools/stack.sh start; source it (set -a) or read it as KEY=VALUE lines"
    echo "EXS2D_ADDRESS=${address[orchestrator]}"
    echo "EXS2D_ORCHESTRATOR_ADDRESS=${address[orchestrator]}"
    echo "EXS2D_COORDINATOR_ADDRESS=${address[coordinator]}"
    echo "EXS2D_GROUNDING_ADDRESS=${address[grounding_1]}"
    echo "EXS2D_GROUNDING_ADDRESSES=$grounding_list"
    echo "EXS2D_GROUNDING_TARGET=$grounding_target"
    echo "EXS2D_SUBTASK_GENERATOR_ADDRESS=${address[subtask_generator]}"
    echo "EXS2D_ARM_GATEWAY_ADDRESS=${address[arm_gateway]}"
    echo "EXS2D_METRICS_ADDRESS=${metrics[orchestrator]}"
    echo "EXS2D_RUN_DIR=$run_dir"
    echo "EXS2D_GROUNDER=$grounder"
  } >"$run_dir/addresses.env.tmp"
  # A Prometheus config scraping every process: prometheus --config.file=<run_dir>/prometheus.yml ...
  {
    echo "# written by tools/stack.sh start"
    echo "global: {scrape_interval: 5s, evaluation_interval: 5s}"
    echo "scrape_configs:"
    for name in "${order[@]}"; do
      [[ -n "${metrics[$name]}" ]] || continue
      echo "  - job_name: '$name'"
      echo "    static_configs: [{targets: ['${metrics[$name]}'], labels: {service: '${name%%_[0-9]*}'}}]"
    done
  } >"$run_dir/prometheus.yml"
  mv "$run_dir/addresses.env.tmp" "$run_dir/addresses.env"
  log "all services SERVING; orchestrator at ${address[orchestrator]}; see $run_dir/addresses.env"
}

cmd_stop() {
  [[ $# -ge 1 ]] || usage
  local run_dir="$1" timeout_s=20
  shift
  while [[ $# -gt 0 ]]; do
    case "$1" in
      --timeout) timeout_s="${2:?}"; shift 2 ;;
      --timeout=*) timeout_s="${1#*=}"; shift ;;
      *) die "unknown option '$1'" ;;
    esac
  done
  [[ -d "$run_dir" ]] || die "run dir '$run_dir' does not exist"
  [[ -f "$run_dir/pids" ]] || { log "nothing running in $run_dir"; return 0; }
  stop_all "$run_dir" "$timeout_s"
}

cmd_status() {
  [[ $# -ge 1 ]] || usage
  local run_dir="$1"
  [[ -f "$run_dir/pids" && -f "$run_dir/addresses.env" ]] || die "no running stack in $run_dir"
  local probe
  probe="$(cat "$run_dir/build_dir" 2>/dev/null)/bin/exs2d_health_probe"
  local name pid addr bad=0
  while read -r name pid; do
    if ! kill -0 "$pid" 2>/dev/null; then
      echo "$name (pid $pid): not running"
      bad=1
      continue
    fi
    addr="$(grep -m1 '^EXS2D_LISTENING ' "$run_dir/$name.log" | sed 's/^EXS2D_LISTENING .*:/127.0.0.1:/')"
    if [[ -x "$probe" ]] && "$probe" --addr="$addr" --timeout_s=2 >/dev/null 2>&1; then
      echo "$name (pid $pid, $addr): SERVING"
    else
      echo "$name (pid $pid, $addr): not SERVING"
      bad=1
    fi
  done <"$run_dir/pids"
  return "$bad"
}

case "${1:-}" in
  start) shift; cmd_start "$@" ;;
  stop) shift; cmd_stop "$@" ;;
  status) shift; cmd_status "$@" ;;
  *) usage ;;
esac
