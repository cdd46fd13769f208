#!/usr/bin/env bash
# The README's demo (called by ./exs2d demo after it installed and built): starts the five services on loopback
# with the simulated cell and the embedded backends, runs one task per family in dual and in sequential mode,
# prints the table and writes per task a frame strip and a two-arm timeline to the output folder, then stops
# the services.
#   tools/demo.sh <build_dir> [--out=DIR] [--seed=N] [other exs2d_demo flags]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${1:?usage: tools/demo.sh <build_dir> [exs2d_demo flags]}"
shift
OUT="$ROOT/out/demo"
for arg in "$@"; do
  case "$arg" in --out=*) OUT="${arg#--out=}" ;; esac
done
RUN_DIR="$(mktemp -d /tmp/exs2d-demo-XXXXXX)"
cleanup() { "$ROOT/tools/stack.sh" stop "$RUN_DIR" >/dev/null 2>&1 || true; }
trap cleanup EXIT
# Demo tasks are recorded (MCAP, one file per task under out/demo/recordings; open them in Foxglove Studio).
EXS2D_ORCHESTRATOR_RECORDING_ENABLED="${EXS2D_ORCHESTRATOR_RECORDING_ENABLED:-true}" \
  EXS2D_ORCHESTRATOR_RECORDING_DIR="${EXS2D_ORCHESTRATOR_RECORDING_DIR:-$OUT/recordings}" \
  "$ROOT/tools/stack.sh" start "$BUILD_DIR" "$RUN_DIR"
# shellcheck disable=SC1091
source "$RUN_DIR/addresses.env"
echo "console: http://$EXS2D_METRICS_ADDRESS/  (metrics: http://$EXS2D_METRICS_ADDRESS/metrics;" \
  "Prometheus: prometheus --config.file=$RUN_DIR/prometheus.yml)"
"$BUILD_DIR/bin/exs2d_demo" --address="$EXS2D_ADDRESS" --out="$OUT" "$@"
echo "service logs: $RUN_DIR"
