#!/usr/bin/env bash
# The orchestrator's console in a real browser (issue 18 point 4): tools/stack.sh starts the services, exs2dctl
# runs one simulated task (blocks-in-bowls, seed 3, dual) with recording on and fetches its MCAP recording
# (exs2dctl recording), then headless Chromium (Debian `chromium`) loads the
# console on the orchestrator's metrics port, lets its scripts fetch the task (virtual time budget) and
#   - dumps the DOM: it must show the task SUCCEEDED, a "round 1" column in the two-arm timeline, DAG levels,
#     the stage table and the recording link;
#   - takes a screenshot, written to $1 (default: a temporary file; docs/images/console.png is this output).
# Exit 0 when every check holds. ctest: integration.console (skipped with exit 77 when chromium is missing).
#   tests/integration/console_test.sh <build_dir> [screenshot.png]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD_DIR="${1:?usage: console_test.sh <build_dir> [screenshot.png]}"
SHOT="${2:-}"
CHROMIUM="$(command -v chromium || command -v chromium-browser || true)"
[[ -n "$CHROMIUM" ]] || { echo "console_test: chromium not installed (apt-get install chromium)"; exit 77; }
RUN_DIR="$(mktemp -d /tmp/exs2d-console-XXXXXX)"
cleanup() { "$ROOT/tools/stack.sh" stop "$RUN_DIR" >/dev/null 2>&1 || true; }
trap cleanup EXIT
EXS2D_ORCHESTRATOR_RECORDING_ENABLED=true EXS2D_ORCHESTRATOR_RECORDING_DIR="$RUN_DIR/recordings" \
  "$ROOT/tools/stack.sh" start "$BUILD_DIR" "$RUN_DIR" --timeout 90
# shellcheck disable=SC1091
source "$RUN_DIR/addresses.env"
[[ -n "${EXS2D_METRICS_ADDRESS:-}" ]] || { echo "console_test: no EXS2D_METRICS_ADDRESS"; exit 1; }
"$BUILD_DIR/bin/exs2dctl" execute --address="$EXS2D_ADDRESS" --family=blocks-in-bowls --seed=3 >"$RUN_DIR/task.txt"
TASK_ID="$("$BUILD_DIR/bin/exs2dctl" list --address="$EXS2D_ADDRESS" --json | python3 -c \
  'import json,sys; t=json.load(sys.stdin)["tasks"][0]; print(t.get("taskId", t.get("task_id")))')"
# exs2dctl fetches the task's recording: an MCAP file (magic at both ends).
"$BUILD_DIR/bin/exs2dctl" recording "$TASK_ID" --address="$EXS2D_ADDRESS" --out="$RUN_DIR/task.mcap"
python3 - "$RUN_DIR/task.mcap" <<'PY'
import sys
data = open(sys.argv[1], "rb").read()
magic = b"\x89MCAP0\r\n"
assert data[:8] == magic and data[-8:] == magic, "not an MCAP file"
print(f"console_test: ok: exs2dctl recording wrote {len(data)} bytes of MCAP")
PY
URL="http://$EXS2D_METRICS_ADDRESS/?task=$TASK_ID"
browse() {
  timeout --foreground 90 "$CHROMIUM" --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=1400,1000 \
    --user-data-dir="$RUN_DIR/chromium" --virtual-time-budget=8000 "$@" "$URL" </dev/null 2>"$RUN_DIR/chromium.log"
}
browse --dump-dom >"$RUN_DIR/dom.html"
fail=0
check() {
  if grep -q -- "$1" "$RUN_DIR/dom.html"; then echo "console_test: ok: $2"; else echo "console_test: FAIL: $2"; fail=1; fi
}
check "Task $TASK_ID" "the task is shown"
check 'class="st SUCCEEDED"' "its status SUCCEEDED in the list"
check '<th>round 1</th>' "the two-arm timeline has round 1"
check 'level 1' "the DAG is shown by level"
check '<td style="width:70px">execute</td>' "stage timings"
check "/recording?task_id=$TASK_ID" "the recording link"
if [[ -n "$SHOT" ]]; then
  browse --screenshot="$SHOT" >/dev/null
  [[ -s "$SHOT" ]] || { echo "console_test: FAIL: no screenshot"; fail=1; }
  echo "console_test: screenshot $SHOT"
fi
exit "$fail"
