#!/usr/bin/env bash
# libFuzzer runs of every target in tests/fuzz (issue 17 point 7), in a clang build folder of their own.
#
#   tools/fuzz.sh                  offline: each target to >= 10 M executions (EXS2D_FUZZ_RUNS), in parallel
#                                  over EXS2D_JOBS cores; summary in <build>/fuzz-summary.tsv
#   tools/fuzz.sh --ci             a short run of each (20 000 executions), what ./exs2d test calls
#   tools/fuzz.sh [--ci] name...   only the named targets (request_validator, pro630_reply_reader, ...)
#
# Environment: EXS2D_FUZZ_BUILD_DIR (default build-fuzz), EXS2D_FUZZ_RUNS, EXS2D_FUZZ_MAX_TIME_S (per target,
# default 0 = no limit), EXS2D_JOBS. Each target works on a copy of its seeds in <build>/fuzz-corpus/<name>
# (new inputs accumulate there, tests/fuzz/corpus is not touched); a crash leaves its input in
# <build>/fuzz-artifacts/<name>/ and the script exits 1 -- copy it to tests/fuzz/regressions/<name>/ with the
# fix, so the replay test keeps it fixed.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${EXS2D_FUZZ_BUILD_DIR:-$ROOT/build-fuzz}"
JOBS="${EXS2D_JOBS:-$(nproc)}"
RUNS="${EXS2D_FUZZ_RUNS:-10000000}"
MAX_TIME="${EXS2D_FUZZ_MAX_TIME_S:-0}"
ALL_TARGETS=(request_validator pro630_reply_reader model_reply image_decode observation_decode instruction_parser
             config_yaml kserve_response)
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$ROOT}"
export CCACHE_NOHASHDIR=true

if [[ "${1:-}" == "--ci" ]]; then
  RUNS=20000
  shift
fi
TARGETS=("$@")
((${#TARGETS[@]})) || TARGETS=("${ALL_TARGETS[@]}")

log() { printf '\033[1m[fuzz]\033[0m %s\n' "$*"; }

log "configuring $BUILD (clang, -fsanitize=fuzzer,address,undefined)"
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DEXS2D_FUZZ=ON -DEXS2D_BUILD_BENCHMARKS=OFF >/dev/null
log "building ${TARGETS[*]}"
cmake --build "$BUILD" -j "$JOBS" --target "${TARGETS[@]/#/exs2d_fuzz_}"

# max_len per target: enough for a plan, a trajectory or a small image.
max_len() {
  case "$1" in
    image_decode|observation_decode) echo 65536 ;;
    request_validator|model_reply|config_yaml|kserve_response) echo 16384 ;;
    *) echo 4096 ;;
  esac
}

run_one() {
  local name="$1" corpus="$BUILD/fuzz-corpus/$1" artifacts="$BUILD/fuzz-artifacts/$1/"
  mkdir -p "$corpus" "$artifacts"
  cp -n "$ROOT/tests/fuzz/corpus/$name/"* "$corpus/" 2>/dev/null || true
  local start; start=$(date +%s)
  set +e
  ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "$BUILD/bin/exs2d_fuzz_$name" -runs="$RUNS" -max_total_time="$MAX_TIME" -max_len="$(max_len "$name")" \
    -print_final_stats=1 -artifact_prefix="$artifacts" -rss_limit_mb=2048 "$corpus" \
    >"$BUILD/fuzz-$name.log" 2>&1
  local rc=$?
  set -e
  local seconds=$(( $(date +%s) - start ))
  local execs cov features crashes
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$BUILD/fuzz-$name.log" | awk '{print $2}' | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$BUILD/fuzz-$name.log" | tail -1 | awk '{print $2}')
  features=$(grep -o 'ft: [0-9]*' "$BUILD/fuzz-$name.log" | tail -1 | awk '{print $2}')
  crashes=$(find "$artifacts" -type f | wc -l)
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "${execs:-?}" "${cov:-?}" "${features:-?}" "$seconds" "$crashes" "$rc" \
    >"$BUILD/fuzz-$name.tsv"
  if ((rc != 0)); then
    log "$name: exit $rc, input in $artifacts (log: $BUILD/fuzz-$name.log)"
    tail -30 "$BUILD/fuzz-$name.log" >&2
  fi
}

pids=()
for name in "${TARGETS[@]}"; do
  while (( $(jobs -rp | wc -l) >= JOBS )); do sleep 1; done
  run_one "$name" &
  pids+=($!)
done
wait "${pids[@]}" || true

{
  printf 'target\texecutions\tcoverage_edges\tfeatures\tseconds\tcrash_inputs\texit\n'
  for name in "${TARGETS[@]}"; do cat "$BUILD/fuzz-$name.tsv"; done
} >"$BUILD/fuzz-summary.tsv"
column -t -s $'\t' "$BUILD/fuzz-summary.tsv"
if awk -F'\t' 'NR > 1 && $7 != 0 { bad = 1 } END { exit !bad }' "$BUILD/fuzz-summary.tsv"; then
  log "a target failed (see above)"
  exit 1
fi
log "every target ran cleanly; summary: $BUILD/fuzz-summary.tsv"
