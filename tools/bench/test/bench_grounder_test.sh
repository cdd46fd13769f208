#!/usr/bin/env bash
# ctest tools.bench_grounder (labels integration): tools/bench.sh --grounder=oracle starts the stack with the
# oracle grounding backend and one dual_optimal episode per family runs on it; the grounder reaches the
# service (its log reports the backend ready) and is recorded in episodes.jsonl, summary.json and report.md;
# the oracle run then feeds Table II's oracle row (--oracle_from) and a two-point few-shot curve (--fewshot)
# without a server.
#   tools/bench/test/bench_grounder_test.sh <build_dir>
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
BUILD_DIR="$(cd "${1:?usage: bench_grounder_test.sh <build_dir>}" && pwd)"
WORK="$(mktemp -d /tmp/exs2d-bench-grounder-XXXXXX)"
status=1
cleanup() { if [[ "${KEEP_RUN_DIR:-0}" != 1 && "$status" == 0 ]]; then rm -rf "$WORK"; fi; }
trap cleanup EXIT

"$ROOT/tools/bench.sh" "$BUILD_DIR" --grounder=oracle --modes=dual_optimal --episodes=1 --seed_start=7 \
  --concurrency=2 --deadline_s=120 --time_budget_s=150 --out="$WORK/oracle" | tee "$WORK/bench.log"
LOGS="$(sed -n 's/^service logs: //p' "$WORK/bench.log" | tail -1)"
grep -q 'grounding backend "oracle" ready' "$LOGS/grounding_1.log" ||
  { echo "bench grounder: the grounding service did not run the oracle backend" >&2; exit 1; }

# A bad grounder name is refused before anything starts.
if "$ROOT/tools/bench.sh" "$BUILD_DIR" --grounder=psychic --out="$WORK/bad" 2>"$WORK/bad.err"; then
  echo "bench grounder: --grounder=psychic was accepted" >&2; exit 1
fi
grep -q "psychic" "$WORK/bad.err" || { echo "bench grounder: the refusal does not name the grounder" >&2; exit 1; }

# The oracle run as Table II's oracle row and as a (degenerate) few-shot curve, re-aggregated without a server.
"$BUILD_DIR/bin/exs2d_bench" --from="$WORK/oracle/episodes.jsonl" --oracle_from="$WORK/oracle" \
  --cell_file="$ROOT/deploy/cells/sim_default.yaml" --out="$WORK/reaggregated" >/dev/null
"$BUILD_DIR/bin/exs2d_bench" --fewshot="1:$WORK/oracle,10:$WORK/reaggregated" --out="$WORK/fewshot" >/dev/null

/usr/bin/python3 - "$WORK" <<'PY'
import json, sys
work = sys.argv[1]
def fail(message):
    print("bench grounder: " + message, file=sys.stderr)
    sys.exit(1)
records = [json.loads(line) for line in open(f"{work}/oracle/episodes.jsonl") if line.strip()]
if len(records) != 4:
    fail(f"{len(records)} records, expected one per family")
for r in records:
    if r.get("grounder") != "oracle":
        fail(f"record {r['family']} names grounder {r.get('grounder')!r}")
    if not r["finished"]:
        fail(f"{r['family']} did not finish on the oracle grounder: {r['failure_reason']}")
    if r["single_arm_steps"] < 1 or r["rounds_reach_bound"] < 1 or r["paper_steps"] < r["rounds"] * r["success"]:
        fail(f"paper fields missing or implausible in {r}")
summary = json.load(open(f"{work}/oracle/summary.json"))
if summary["run"]["grounder"] != "oracle":
    fail(f"summary run.grounder {summary['run']['grounder']!r}")
macro = summary["configs"][0]["macro"]
if abs(macro["sr"] - 100 * macro["mean_reward"]) > 1e-9:
    fail(f"macro SR {macro['sr']} is not 100 x mean reward {macro['mean_reward']}")
if len(summary["paper"]["table_one"]) != 4 or len(summary["paper"]["table_two"]) != 6:
    fail("summary.json lacks the paper's tables")
report = open(f"{work}/oracle/report.md").read()
for text in ["- Grounder: `oracle`", "| CLIPort, single arm (paper) | 87.82 | 7.25 |", "not of identical experiments"]:
    if text not in report:
        fail(f"report.md lacks {text!r}")
if "not retrievable" in report or "n/a" in report:
    fail("report.md still claims the paper's figures are unavailable")
again = open(f"{work}/reaggregated/report.md").read()
if "with oracle (perfect upstream predictions): dual optimal (ours), grounder oracle" not in again:
    fail("the re-aggregated report has no oracle row")
if json.load(open(f"{work}/reaggregated/summary.json"))["oracle"]["grounder"] != "oracle":
    fail("summary.json's oracle row does not name its grounder")
fewshot = json.load(open(f"{work}/fewshot/fewshot.json"))
if [p["demonstrations"] for p in fewshot["points"]] != [1, 10]:
    fail(f"few-shot points {fewshot['points']}")
png = open(f"{work}/fewshot/fewshot_chart.png", "rb").read()
if png[:8] != b"\x89PNG\r\n\x1a\n":
    fail("fewshot_chart.png is not a PNG")
print(f"bench grounder: oracle SR {macro['sr']:.2f}, strict {macro['strict_success_pct']:.1f} %, outputs well-formed")
PY
status=0
