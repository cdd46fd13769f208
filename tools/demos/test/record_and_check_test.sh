#!/usr/bin/env bash
# exs2d_record_demos and exs2d_check_demos end to end: one demonstration recorded and checked (exit 0), the
# eval split refused without --allow_eval_split (exit 2, saying why), a damaged copy refused (exit 1, naming
# the file), a missing folder refused.
set -euo pipefail
BIN="$1/bin"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT

"$BIN/exs2d_record_demos" --family=stack-blocks-in-zone --demos=1 --seed_start=3 --out="$TMP/demos" > "$TMP/record.log"
cat "$TMP/record.log"
grep -q '^\[stack-blocks-in-zone 1/1\] seed 3: ' "$TMP/record.log"
grep -q '^check: ok (1 episodes' "$TMP/record.log"
"$BIN/exs2d_check_demos" --demos="$TMP/demos" | grep -q 'ok, 1 episodes'

if "$BIN/exs2d_record_demos" --split=eval --out="$TMP/eval" 2> "$TMP/eval.err"; then
  echo "eval split was not refused"; exit 1
fi
grep -q 'allow_eval_split' "$TMP/eval.err"
test ! -e "$TMP/eval/dataset.json"

cp -r "$TMP/demos" "$TMP/damaged"
printf 'garbage' > "$TMP/damaged/stack-blocks-in-zone_000003/step_000_depth.png"
set +e
"$BIN/exs2d_check_demos" --demos="$TMP/damaged" 2> "$TMP/damaged.err"
code=$?
set -e
cat "$TMP/damaged.err"
test "$code" -eq 1
grep -q 'stack-blocks-in-zone_000003/step_000_depth.png' "$TMP/damaged.err"

set +e
"$BIN/exs2d_check_demos" --demos="$TMP/nothing" 2> /dev/null
code=$?
set -e
test "$code" -eq 1
echo "record and check binaries: ok"
