#!/usr/bin/env bash
# ctest tools.scaleout_smoke: two exs2d_grounding replicas on loopback, exs2d_scaleout_load with tiny counts
# in both balancing modes; checks that the JSON is well-formed and that every call landed on a replica, as
# counted by the replicas' own /metrics. No timing is asserted.
#   bash tools/scaleout/test/scaleout_smoke_test.sh BUILD_DIR [SERVICE_BIN_DIR]
# SERVICE_BIN_DIR (default BUILD_DIR/bin): where exs2d_grounding and exs2d_arm_gateway are.
set -euo pipefail
build_dir="$(cd "${1:?usage: scaleout_smoke_test.sh BUILD_DIR [SERVICE_BIN_DIR]}" && pwd)"
bin_dir="$(cd "${2:-$build_dir/bin}" && pwd)"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export EXS2D_SOURCE_DIR="${EXS2D_SOURCE_DIR:-$(cd "$here/../../.." && pwd)}"
cd "$EXS2D_SOURCE_DIR"
# shellcheck source=../replicas.sh
source "$here/../replicas.sh"
work="$(mktemp -d /tmp/exs2d-scaleout-smoke.XXXXXX)"
trap 'stop_replicas; rm -rf "$work"' EXIT

start_gateway "$bin_dir" "$work"
start_replica "$bin_dir" "$work" grounding_1
start_replica "$bin_dir" "$work" grounding_2
targets="$(IFS=,; echo "${REPLICA_TARGETS[*]}")"
metrics="$(IFS=,; echo "${REPLICA_METRICS[*]}")"
pids="$(IFS=,; echo "${REPLICA_PIDS[*]:1}")"  # [0] is the gateway.

for balancing in per_replica round_robin; do
  "$build_dir/bin/exs2d_scaleout_load" --arm_gateway="$GATEWAY_TARGET" --targets="$targets" --metrics="$metrics" --balancing="$balancing" \
    --replica_pids="$pids" --in_flight_per_replica=2 --calls=40 --duration_s=60 --warmup_calls=2 --pinning="none (smoke)" \
    --label="smoke $balancing" --out="$work/$balancing.json" >/dev/null
  /usr/bin/python3 - "$work/$balancing.json" "$balancing" <<'PY'
import json, sys
run = json.load(open(sys.argv[1]))
balancing = sys.argv[2]
def check(ok, what):
    if not ok:
        sys.exit(f"scaleout smoke ({balancing}): {what}: {json.dumps(run)[:2000]}")
check(run["bench"] == "grounding_scaleout" and run["balancing"] == balancing, "bench/balancing")
check(run["replicas"] == 2 and len(run["per_replica"]) == 2, "two replicas")
check(run["calls_ok"] == 40 and run["calls_failed"] == 0, "40 calls, none failed")
check(run["calls_per_s"] > 0 and run["wall_s"] > 0, "a rate")
lat = run["latency_ms"]
check(0 < lat["p50"] <= lat["p90"] <= lat["p99"] <= lat["max"], "latency percentiles in order")
landed = [r["ground_subtask_ok"] for r in run["per_replica"]]
check(sum(landed) == 40, f"the replicas' /metrics count every call ({landed})")
check(all(n > 0 for n in landed), f"both replicas answered ({landed})")
check(all(r["describe_scene"] == 0 for r in run["per_replica"]), "no DescribeScene during the load")
if balancing == "per_replica":
    check([r["calls_sent"] for r in run["per_replica"]] == landed, "sent per channel == landed per replica")
check(run["request_bytes"] < 2000 < run["observation_bytes"], "requests by observation_id, not the frame")
check(all(r["cpu_s"] > 0 and 0 < r["core_share"] and r["calls_per_cpu_s"] > 0 for r in run["per_replica"]),
      "each replica's CPU time read")
for key in ("load_average_1min", "host_cores", "pinning", "client_cpu_per_call_us"):
    check(key in run, key)
PY
done
echo "scaleout smoke: ok"
