#!/usr/bin/env bash
# Grounding scale-out, measured the way a cluster runs replicas (issue 18 point 5; tools/scaleout/README.md):
# each exs2d_grounding replica limited to one core with `taskset -c K`, the C++ load generator
# (exs2d_scaleout_load: GroundSubtask by observation_id, closed loop) kept off the replicas' cores where the
# host has a third core, and niced below them where it has not; 1 replica against 2, per-replica channels
# and the orchestrator's round-robin channel, --repeats times, one JSON per run and a summary.
#
#   tools/scaleout/scaleout_bench.sh [--build-dir build] [--service-bin-dir BUILD/bin] [--out-dir results/scaleout]
#       [--repeats 3] [--calls 6000] [--duration-s 10] [--in-flight 4] [--nice 0]
#
# The observation comes from a sim arm gateway (started unpinned, idle during the load).
#
# --nice: the replicas' niceness (0 default: the measurement is short and other work on a shared host
# would otherwise take the replicas' cores; say so when reporting). The generator runs at --nice + 10 on a
# 2-core host. Writes OUT_DIR/run-<repeat>-<replicas>x-<balancing>.json and OUT_DIR/summary.json (per
# repeat: calls/s at 1 and 2 replicas and their ratio; the median ratio; uptime before and after).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export EXS2D_SOURCE_DIR="${EXS2D_SOURCE_DIR:-$(cd "$here/../.." && pwd)}"
cd "$EXS2D_SOURCE_DIR"
build_dir=build bin_dir="" out_dir=results/scaleout repeats=3 calls=6000 duration_s=10 in_flight=4 nice_level=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --service-bin-dir) bin_dir="$2"; shift 2 ;;
    --out-dir) out_dir="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --calls) calls="$2"; shift 2 ;;
    --duration-s) duration_s="$2"; shift 2 ;;
    --in-flight) in_flight="$2"; shift 2 ;;
    --nice) nice_level="$2"; shift 2 ;;
    *) echo "scaleout_bench.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
build_dir="$(cd "$build_dir" && pwd)"
bin_dir="$(cd "${bin_dir:-$build_dir/bin}" && pwd)"
load="$build_dir/bin/exs2d_scaleout_load"
[[ -x "$load" ]] || { echo "scaleout_bench.sh: $load not built (cmake --build $build_dir --target exs2d_scaleout_load exs2d_grounding)" >&2; exit 2; }
mkdir -p "$out_dir"
# shellcheck source=replicas.sh
source "$here/replicas.sh"
logs="$(mktemp -d /tmp/exs2d-scaleout.XXXXXX)"
trap 'stop_replicas' EXIT

cores="$(nproc)"
if ((cores >= 3)); then
  generator=(taskset -c "2-$((cores - 1))" nice -n "$nice_level")
  generator_note="load generator on cores 2-$((cores - 1)) (taskset), no replica core"
else
  generator=(nice -n "$((nice_level + 10))")
  generator_note="host has $cores cores: load generator unpinned at nice $((nice_level + 10)), below the replicas (nice $nice_level), so it takes a replica core only for its own few percent (client_cpu_per_call_us)"
fi
replica_note="replica 1: taskset -c 0, replica 2: taskset -c 1, nice $nice_level"

# Replicas at --nice (start_replica runs them under taskset; renice them after start).
start_gateway "$bin_dir" "$logs"
start_replica "$bin_dir" "$logs" grounding_1 0
start_replica "$bin_dir" "$logs" grounding_2 1
for pid in "${REPLICA_PIDS[@]:1}"; do renice -n "$nice_level" -p "$pid" >/dev/null; done
echo "replicas: ${REPLICA_TARGETS[*]} (metrics ${REPLICA_METRICS[*]}); $replica_note; $generator_note"

uptime_before="$(uptime)"
for ((r = 1; r <= repeats; r++)); do
  for setup in "1 per_replica" "2 per_replica" "2 round_robin"; do
    read -r n balancing <<<"$setup"
    targets="$(IFS=,; echo "${REPLICA_TARGETS[*]:0:$n}")"
    metrics="$(IFS=,; echo "${REPLICA_METRICS[*]:0:$n}")"
    pids="$(IFS=,; echo "${REPLICA_PIDS[*]:1:$n}")"
    out="$out_dir/run-$r-${n}x-$balancing.json"
    echo "repeat $r: $n replica(s), $balancing; $(uptime)"
    "${generator[@]}" "$load" --arm_gateway="$GATEWAY_TARGET" --targets="$targets" --metrics="$metrics" --balancing="$balancing" \
      --replica_pids="$pids" --in_flight_per_replica="$in_flight" --calls="$calls" --duration_s="$duration_s" \
      --pinning="$replica_note; $generator_note" --label="repeat $r" --out="$out" >/dev/null
    /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print('  %.1f calls/s, p50 %.2f ms, p90 %.2f ms, per replica %s, core share %s, calls per CPU-s %s, load %s -> %s' % (d['calls_per_s'], d['latency_ms']['p50'], d['latency_ms']['p90'], [r['ground_subtask_ok'] for r in d['per_replica']], [round(r['core_share'], 2) for r in d['per_replica']], [round(r['calls_per_cpu_s']) for r in d['per_replica']], d['load_average_1min']['start'], d['load_average_1min']['end']))" "$out"
  done
done
uptime_after="$(uptime)"

/usr/bin/python3 - "$out_dir" "$repeats" "$uptime_before" "$uptime_after" "$replica_note" "$generator_note" <<'PY'
import json, os, statistics, sys
out_dir, repeats, before, after, replica_note, generator_note = sys.argv[1], int(sys.argv[2]), *sys.argv[3:]
rows = []
for r in range(1, repeats + 1):
    runs = {k: json.load(open(os.path.join(out_dir, f"run-{r}-{k}.json")))
            for k in ("1x-per_replica", "2x-per_replica", "2x-round_robin")}
    one = runs["1x-per_replica"]["calls_per_s"]
    rows.append({
        "repeat": r,
        "calls_per_s": {k: v["calls_per_s"] for k, v in runs.items()},
        "per_replica_calls_per_s": {k: [p["calls_per_s"] for p in v["per_replica"]] for k, v in runs.items()},
        "latency_p50_ms": {k: v["latency_ms"]["p50"] for k, v in runs.items()},
        "latency_p90_ms": {k: v["latency_ms"]["p90"] for k, v in runs.items()},
        "replica_core_share": {k: [p["core_share"] for p in v["per_replica"]] for k, v in runs.items()},
        "replica_calls_per_cpu_s": {k: [p["calls_per_cpu_s"] for p in v["per_replica"]] for k, v in runs.items()},
        # Throughput if every replica had had its whole core: calls per CPU-second x replicas.
        "speedup_2x_per_replica_cpu_normalised": (
            sum(p["calls_per_cpu_s"] for p in runs["2x-per_replica"]["per_replica"]) /
            runs["1x-per_replica"]["per_replica"][0]["calls_per_cpu_s"]),
        "speedup_2x_per_replica": runs["2x-per_replica"]["calls_per_s"] / one if one else None,
        "speedup_2x_round_robin": runs["2x-round_robin"]["calls_per_s"] / one if one else None,
        "load_average_1min": {k: v["load_average_1min"] for k, v in runs.items()},
        "client_cpu_per_call_us": {k: v["client_cpu_per_call_us"] for k, v in runs.items()},
    })
summary = {
    "bench": "grounding_scaleout_summary",
    "target": "calls/s at 2 single-core replicas >= 1.8 x calls/s at 1",
    "pinning": f"{replica_note}; {generator_note}",
    "host_cores": os.cpu_count(),
    "uptime_before": before.strip(),
    "uptime_after": after.strip(),
    "repeats": rows,
    "median_speedup_2x_per_replica": statistics.median(r["speedup_2x_per_replica"] for r in rows),
    "median_speedup_2x_round_robin": statistics.median(r["speedup_2x_round_robin"] for r in rows),
    "median_speedup_2x_per_replica_cpu_normalised": statistics.median(
        r["speedup_2x_per_replica_cpu_normalised"] for r in rows),
    "note": ("speedup_*: calls/s at 2 replicas over calls/s at 1, as measured. *_cpu_normalised: the same with "
             "each replica's calls per CPU-second (from /proc/<pid>/stat), i.e. what 2 replicas give when each "
             "has its core to itself; core_share says how much of its core each replica got on this host."),
}
json.dump(summary, open(os.path.join(out_dir, "summary.json"), "w"), indent=2)
print(json.dumps({k: summary[k] for k in ("median_speedup_2x_per_replica", "median_speedup_2x_round_robin",
                                          "median_speedup_2x_per_replica_cpu_normalised",
                                          "uptime_before", "uptime_after")}, indent=2))
PY
