#!/usr/bin/env bash
# exs2dctl against a real stack (issue 18 point 6): tools/stack.sh starts the five services on loopback (sim
# cell, recordings on), then every command is run as a user would and its output and exit code checked:
#   execute  a sim episode: live progress lines (subtasks, rounds with the progress bar, "done by"), the summary
#            table, exit 0 on SUCCEEDED;
#   list     the task, succeeded; --status filters; a bad --status is exit 2;
#   get      the task (--json parses, the status field);
#   watch    the same events again (after 0), the same summary; --after skips what came before;
#   recording the MCAP file (magic bytes at both ends);
#   cancel   a finished task: exit 1 with the server's FAILED_PRECONDITION (code 9) reason;
#   usage    no command / unknown command: exit 2.
#
#   clients/cpp/test/exs2dctl_test.sh BUILD_DIR
set -euo pipefail
BUILD="${1:?usage: exs2dctl_test.sh BUILD_DIR}"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
CTL="$BUILD/bin/exs2dctl"
RUN="$(mktemp -d /tmp/exs2dctl-test.XXXXXX)"
fail() { echo "exs2dctl_test: FAIL: $*" >&2; exit 1; }
cleanup() { "$ROOT/tools/stack.sh" stop "$RUN" >/dev/null 2>&1 || true; rm -rf "$RUN"; }
trap cleanup EXIT

[[ -x "$CTL" ]] || fail "$CTL is not built"
export EXS2D_ORCHESTRATOR_RECORDING_ENABLED=true
export EXS2D_ORCHESTRATOR_RECORDING_DIR="$RUN/recordings"
"$ROOT/tools/stack.sh" start "$BUILD" "$RUN" --timeout 120 >/dev/null 2>"$RUN/stack.err" ||
  { cat "$RUN/stack.err" >&2; fail "stack did not start"; }
# shellcheck disable=SC1091
source "$RUN/addresses.env"
export EXS2D_ADDRESS

# execute: progress while it runs, the summary at the end, exit 0.
"$CTL" execute --family=symmetric-letters --seed=7 --split=eval >"$RUN/execute.out" 2>&1 ||
  { cat "$RUN/execute.out" >&2; fail "execute exited $?"; }
out="$(cat "$RUN/execute.out")"
task_id="$(sed -n 's/^task \([^ ]*\) accepted:.*/\1/p' "$RUN/execute.out" | head -1)"
[[ -n "$task_id" ]] || fail "no 'task ... accepted' line: $out"
grep -q "subtasks (rules), at least" "$RUN/execute.out" || fail "no subtasks line: $out"
grep -Eq "^  round 1 +\[\.+\]" "$RUN/execute.out" || fail "no first round with an empty progress bar: $out"
grep -Eq "\[#+\] +s[0-9]+ done by (left|right)" "$RUN/execute.out" || fail "no 'done by' progress line: $out"
grep -Eq "^succeeded +[0-9.]+ +[0-9]+ " "$RUN/execute.out" || fail "no summary row 'succeeded ...': $out"
grep -q "^subtasks: [0-9]*/[0-9]* done, 0 failed" "$RUN/execute.out" || fail "no subtask summary: $out"

# list, with and without a filter; a bad filter is a usage error.
"$CTL" list >"$RUN/list.out" || fail "list exited $?"
grep -Eq "^$task_id +succeeded " "$RUN/list.out" || fail "list does not show $task_id succeeded: $(cat "$RUN/list.out")"
"$CTL" list --status=failed >"$RUN/list-failed.out" || fail "list --status=failed exited $?"
! grep -q "$task_id" "$RUN/list-failed.out" || fail "list --status=failed shows the succeeded task"
set +e
"$CTL" list --status=sideways >/dev/null 2>&1
code=$?
set -e
[[ $code -eq 2 ]] || fail "list --status=sideways exited $code, not 2"

# get, as JSON.
"$CTL" get "$task_id" --json >"$RUN/get.json" || fail "get exited $?"
/usr/bin/python3 - "$RUN/get.json" "$task_id" <<'PY' || fail "get --json: $(cat "$RUN/get.json")"
import json, sys
task = json.load(open(sys.argv[1]))
assert task["task_id"] == sys.argv[2], task.get("task_id")
assert task["status"] == "TASK_STATUS_SUCCEEDED", task["status"]
assert task["metrics"]["rounds"] >= 1, task["metrics"]
PY

# watch replays the same story; --after skips the first events.
"$CTL" watch "$task_id" >"$RUN/watch.out" || fail "watch exited $?"
diff <(grep -E "done by|^succeeded" "$RUN/execute.out") <(grep -E "done by|^succeeded" "$RUN/watch.out") >/dev/null ||
  fail "watch does not replay what execute showed: $(cat "$RUN/watch.out")"
"$CTL" watch "$task_id" --after=1 >"$RUN/watch-after.out" || fail "watch --after=1 exited $?"
! grep -q "accepted:" "$RUN/watch-after.out" || fail "watch --after=1 replayed TaskAccepted (event 1)"

# recording: an MCAP file.
"$CTL" recording "$task_id" --out="$RUN/task.mcap" >"$RUN/recording.out" || fail "recording exited $?"
/usr/bin/python3 - "$RUN/task.mcap" <<'PY' || fail "not an MCAP file"
import sys
data = open(sys.argv[1], "rb").read()
magic = b"\x89MCAP0\r\n"
assert len(data) > 1000 and data[:8] == magic and data[-8:] == magic, len(data)
PY

# cancel of a finished task: exit 1, the server's reason.
set +e
"$CTL" cancel "$task_id" >"$RUN/cancel.out" 2>&1
code=$?
set -e
[[ $code -eq 1 ]] || fail "cancel of a finished task exited $code, not 1"
grep -q "already ended as TASK_STATUS_SUCCEEDED (code 9)" "$RUN/cancel.out" || fail "cancel gave no reason: $(cat "$RUN/cancel.out")"

# usage errors.
for args in "" "launch"; do
  set +e
  # shellcheck disable=SC2086
  "$CTL" $args >/dev/null 2>&1
  code=$?
  set -e
  [[ $code -eq 2 ]] || fail "exs2dctl '$args' exited $code, not 2"
done
echo "exs2dctl_test: every command behaved (task $task_id)"
