#!/usr/bin/env bash
# ctest tools.bench_smoke (labels integration, slow): starts the five services on loopback (tools/stack.sh),
# runs a quick bench (EXS2D_BENCH_SMOKE_EPISODES episodes per family, default 1, the three main modes) through
# the real ExecuteTask API, and checks that episodes.jsonl, summary.json, report.md and rounds_chart.png are
# produced and well-formed: one finished record per planned episode with every issue-8 field, summary figures
# and a verdict per target, the report's tables, and a PNG of the chart's size.
#   tools/bench/test/bench_smoke_test.sh <build_dir>
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
BUILD_DIR="$(cd "${1:?usage: bench_smoke_test.sh <build_dir>}" && pwd)"
EPISODES="${EXS2D_BENCH_SMOKE_EPISODES:-1}"
RUN_DIR="$(mktemp -d /tmp/exs2d-bench-smoke-XXXXXX)"
OUT="$RUN_DIR/bench"
cleanup() {
  "$ROOT/tools/stack.sh" stop "$RUN_DIR" >/dev/null 2>&1 || true
  if [[ "${KEEP_RUN_DIR:-0}" != 1 && "${status:-1}" == 0 ]]; then rm -rf "$RUN_DIR"; fi
}
trap cleanup EXIT
status=1

"$ROOT/tools/stack.sh" start "$BUILD_DIR" "$RUN_DIR" --timeout 90
# shellcheck disable=SC1091
source "$RUN_DIR/addresses.env"
# Bounded: a 150 s dispatch budget and a 120 s deadline per episode keep the test within ctest's timeout.
"$BUILD_DIR/bin/exs2d_bench" --address="$EXS2D_ADDRESS" --out="$OUT" --episodes="$EPISODES" --seed_start=7 \
  --concurrency=2 --deadline_s=120 --time_budget_s=150

/usr/bin/python3 - "$OUT" "$EPISODES" <<'PY'
import json, struct, sys
out, episodes = sys.argv[1], int(sys.argv[2])
families = ["stack-blocks-in-zone", "blocks-in-bowls", "symmetric-letters", "assemble-kit"]
modes = ["sequential", "dual_paper_greedy", "dual_optimal"]
def fail(message):
    print("bench smoke: " + message, file=sys.stderr)
    sys.exit(1)

records = [json.loads(line) for line in open(f"{out}/episodes.jsonl") if line.strip()]
planned = len(families) * len(modes) * episodes
if len(records) != planned:
    fail(f"{len(records)} episode records, expected {planned}")
required = ["config", "family", "seed", "split", "finished", "status", "reward", "reward_available", "success",
            "rounds", "rounds_lower_bound", "cost_m", "stage_times_s", "wall_time_s", "failure_reason"]
seen = set()
for r in records:
    missing = [k for k in required if k not in r]
    if missing:
        fail(f"record {r.get('config')}/{r.get('family')} lacks {missing}")
    if not r["finished"]:
        fail(f"{r['config']}/{r['family']}/{r['seed']} did not finish: {r['failure_reason']}")
    if r["split"] != "eval" or not 0.0 <= r["reward"] <= 1.0 or r["rounds"] < 0:
        fail(f"implausible record {r}")
    if r["success"] != (r["reward_available"] and r["reward"] >= 0.99):
        fail(f"success flag disagrees with the reward in {r}")
    if r["success"] == (r["failure_reason"] != ""):
        fail(f"failure_reason inconsistent with success in {r}")
    if r["rounds"] > 0 and "execute" not in r["stage_times_s"]:
        fail(f"no execute stage time in {r}")
    seen.add((r["config"], r["family"]))
if len(seen) != len(families) * len(modes):
    fail(f"configuration/family pairs covered: {sorted(seen)}")

summary = json.load(open(f"{out}/summary.json"))
if [c["name"] for c in summary["configs"]] != modes:
    fail(f"summary configurations {[c['name'] for c in summary['configs']]}")
for c in summary["configs"]:
    if len(c["families"]) != len(families) or not c["macro"]["complete"]:
        fail(f"summary of {c['name']} does not cover every family")
verdicts = {t["id"]: t["verdict"] for t in summary["targets"]}
if len(verdicts) != 7 or any(v not in ("PASS", "FAIL", "NOT MEASURED", "INFO") for v in verdicts.values()):
    fail(f"target verdicts {verdicts}")
if summary["run"]["episodes_run"] != planned:
    fail("run.episodes_run disagrees with the records")

report = open(f"{out}/report.md").read()
for heading in ["## Table I", "## Table II", "## Targets", "## Per-round overhead", "| ExS2D (paper) |",
                "| dual optimal (ours) |", "88.57", "2.86"]:
    if heading not in report:
        fail(f"report.md lacks '{heading}'")
if report.count("**PASS**") + report.count("**FAIL**") + report.count("**NOT MEASURED**") + \
        report.count("**INFO**") != 7:
    fail("report.md does not carry one verdict per target")

png = open(f"{out}/rounds_chart.png", "rb").read()
if png[:8] != b"\x89PNG\r\n\x1a\n" or png[12:16] != b"IHDR":
    fail("rounds_chart.png is not a PNG")
width, height = struct.unpack(">II", png[16:24])
if (width, height) != (1100, 600):
    fail(f"rounds_chart.png is {width}x{height}")
print(f"bench smoke: {len(records)} episodes, outputs well-formed; verdicts {verdicts}")
PY
status=0
