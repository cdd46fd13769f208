#!/usr/bin/env bash
# The ExS2D benchmark (called by ./exs2d bench after it built everything; docs/benchmarks.md): starts the five
# services on loopback with the simulated cell (tools/stack.sh), runs exs2d_bench against the orchestrator,
# stops the services, and leaves episodes.jsonl, summary.json, report.md and rounds_chart.png in the output
# folder.
#
#   tools/bench.sh <build_dir> [--quick] [--out=DIR] [--grounding-replicas=N] [--microbenchmarks]
#                              [--grounder=classical|learned|oracle|model] [--grounder_config=FILE]
#                              [exs2d_bench flags: --episodes=50 --split=eval --modes=... --ablations=table2
#                               --concurrency=N --seeds=... --time_budget_s=S ...]
#
#   --quick              3 episodes per family (a few minutes) instead of the default 50
#   --out=DIR            output folder (default: out/bench; the committed figures live in results/bench)
#   --grounding-replicas grounding processes behind the orchestrator's round-robin target (default 1)
#   --grounder=NAME      the grounding backend the stack runs (tools/stack.sh --grounder; default classical,
#                        the sample config's): classical, learned (the trained model; give its config with
#                        --grounder_config), oracle (the sim world's ground truth through the arm gateway,
#                        Table II's "with oracle" row) or model. Recorded in episodes.jsonl, summary.json and
#                        report.md.
#   --grounder_config=F  the grounding service's config file instead of services/grounding/config.yaml
#   --cell=F             the cell file of the stack and of the physical bound (default
#                        deploy/cells/sim_default.yaml; e.g. deploy/cells/sim_gripper.yaml)
#   --microbenchmarks    afterwards, also run every Google Benchmark binary in <build_dir>/bench, writing
#                        <out>/microbenchmarks/<name>.json
# Exit code: exs2d_bench's (0 when the run completed and every output was written), or 1 when the services
# did not start.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${1:?usage: tools/bench.sh <build_dir> [--quick] [--out=DIR] [exs2d_bench flags]}"
shift
BUILD_DIR="$(cd "$BUILD_DIR" && pwd)"
BENCH="$BUILD_DIR/bin/exs2d_bench"
[[ -x "$BENCH" ]] || { echo "tools/bench.sh: $BENCH is not built" >&2; exit 1; }

OUT="$ROOT/out/bench"
REPLICAS=1
MICRO=0
GROUNDER=classical
GROUNDER_CONFIG=""
CELL="$ROOT/deploy/cells/sim_default.yaml"
ARGS=()
RECORDED=()
for arg in "$@"; do
  case "$arg" in
    --quick) ARGS+=(--episodes=3); RECORDED+=("$arg") ;;
    --out=*) OUT="${arg#--out=}"; RECORDED+=("$arg") ;;
    --grounding-replicas=*) REPLICAS="${arg#*=}"; RECORDED+=("$arg") ;;
    --microbenchmarks) MICRO=1 ;;
    --grounder=*) GROUNDER="${arg#*=}"; RECORDED+=("$arg") ;;
    --grounder_config=*) GROUNDER_CONFIG="${arg#*=}"; RECORDED+=("$arg") ;;
    --cell=*) CELL="${arg#*=}"; RECORDED+=("$arg") ;;
    --address=*) echo "tools/bench.sh: --address is set from the stack it starts" >&2; exit 2 ;;
    *) ARGS+=("$arg"); RECORDED+=("$arg") ;;
  esac
done
case "$GROUNDER" in
  classical | learned | oracle | model) ;;
  *) echo "tools/bench.sh: --grounder must be classical, learned, oracle or model (got '$GROUNDER')" >&2; exit 2 ;;
esac
[[ -f "$CELL" ]] || { echo "tools/bench.sh: --cell: no file '$CELL'" >&2; exit 2; }
CELL="$(cd "$(dirname "$CELL")" && pwd)/$(basename "$CELL")"
STACK_ARGS=(--grounding-replicas "$REPLICAS" --grounder "$GROUNDER" --cell "$CELL")
if [[ -n "$GROUNDER_CONFIG" ]]; then
  [[ -f "$GROUNDER_CONFIG" ]] || { echo "tools/bench.sh: --grounder_config: no file '$GROUNDER_CONFIG'" >&2; exit 2; }
  GROUNDER_CONFIG="$(cd "$(dirname "$GROUNDER_CONFIG")" && pwd)/$(basename "$GROUNDER_CONFIG")"
  STACK_ARGS+=(--grounder-config "$GROUNDER_CONFIG")
fi
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"

RUN_DIR="$(mktemp -d /tmp/exs2d-bench-XXXXXX)"
cleanup() { "$ROOT/tools/stack.sh" stop "$RUN_DIR" >/dev/null 2>&1 || true; }
trap cleanup EXIT
"$ROOT/tools/stack.sh" start "$BUILD_DIR" "$RUN_DIR" "${STACK_ARGS[@]}"
# shellcheck disable=SC1091
source "$RUN_DIR/addresses.env"

# The command recorded in the report: this script as a user would type it from the repository root.
BUILD_REL="${BUILD_DIR#"$ROOT"/}"
COMMAND="tools/bench.sh $BUILD_REL${RECORDED[*]:+ ${RECORDED[*]}}"
COMMAND="${COMMAND//"$ROOT"\//}"

status=0
"$BENCH" --address="$EXS2D_ADDRESS" --out="$OUT" --command="$COMMAND" \
  --cell_file="$CELL" --grounder="$GROUNDER" \
  --grounder_config="${GROUNDER_CONFIG#"$ROOT"/}" ${ARGS[@]+"${ARGS[@]}"} || status=$?

if ((MICRO)) && [[ -d "$BUILD_DIR/bench" ]]; then
  mkdir -p "$OUT/microbenchmarks"
  for binary in "$BUILD_DIR"/bench/*; do
    [[ -x "$binary" && -f "$binary" ]] || continue
    name="$(basename "$binary")"
    echo "[bench] $name"
    (cd "$ROOT" && "$binary" --benchmark_out="$OUT/microbenchmarks/$name.json" --benchmark_out_format=json) ||
      echo "[bench] $name failed" >&2
  done
fi
echo "service logs: $RUN_DIR"
exit "$status"
