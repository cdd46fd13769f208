#!/usr/bin/env bash
# Sanitizer runs of the tests (issue 17 point 8), each in a build folder of its own (gcc):
#
#   tools/sanitize.sh address [ctest-regex]   ASan + UBSan (-DEXS2D_SANITIZE=address,undefined) in build-asan:
#                                              the unit and integration tests (default regex: all)
#   tools/sanitize.sh thread [ctest-regex]    TSan in build-tsan: the concurrent tests (default: orchestrator,
#                                              server runtime, grounding caches/fan-out, gateway worlds). With
#                                              Debian's uninstrumented Abseil, absl::Mutex is invisible to
#                                              TSan, so tests that lock one still report races that the lock
#                                              orders: see tools/sanitize/tsan.supp.
#
# Only the test binaries the regex selects (and the service binaries, for integration tests) are built.
# Every finding fails its test (halt_on_error, UBSan not recoverable). Environment: EXS2D_JOBS,
# EXS2D_SANITIZE_BUILD_DIR.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
MODE="${1:-address}"
JOBS="${EXS2D_JOBS:-$(nproc)}"
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$ROOT}"
export CCACHE_NOHASHDIR=true

case "$MODE" in
  address)
    SANITIZE=address,undefined
    BUILD="${EXS2D_SANITIZE_BUILD_DIR:-$ROOT/build-asan}"
    REGEX="${2:-.}"
    ;;
  thread)
    SANITIZE=thread
    BUILD="${EXS2D_SANITIZE_BUILD_DIR:-$ROOT/build-tsan}"
    REGEX="${2:-^(orchestrator|common\.server|common\.client|grounding|arm_gateway)}"
    ;;
  *) echo "usage: tools/sanitize.sh address|thread [ctest-regex]" >&2; exit 2 ;;
esac

log() { printf '\033[1m[sanitize]\033[0m %s\n' "$*"; }

log "configuring $BUILD (-fsanitize=$SANITIZE)"
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEXS2D_SANITIZE="$SANITIZE" \
  -DEXS2D_BUILD_BENCHMARKS=OFF >/dev/null

# The test binaries behind the selected ctest names. They are read from the generated CTestTestfile.cmake
# files (add_test(<name> "<binary>" ...)), not from `ctest -N -V`: that prints an empty "Test command" for a
# binary that is not built yet, which in a fresh sanitizer build folder is every one of them.
mapfile -t names < <(ctest --test-dir "$BUILD" -N -R "$REGEX" | sed -n 's/^ *Test *#[0-9]*: \(.*\)$/\1/p')
mapfile -t targets < <(
  find "$BUILD" -name CTestTestfile.cmake -exec grep -h '^add_test(' {} + |
    sed -n 's|^add_test(\[=\[\([^]]*\)\]=\] "'"$BUILD"'/tests/\([^"/]*\)".*|\1 \2|p' |
    awk 'NR == FNR { want[$0] = 1; next } ($1 in want) { print $2 }' <(printf '%s\n' "${names[@]}") - |
    sort -u)
((${#targets[@]})) || { log "no test matches '$REGEX'"; exit 2; }
if ctest --test-dir "$BUILD" -N -L integration -R "$REGEX" | grep -q 'Test *#'; then
  targets+=(exs2d_arm_gateway exs2d_grounding exs2d_subtask_generator exs2d_coordinator exs2d_orchestrator)
fi
log "building ${#targets[@]} targets"
cmake --build "$BUILD" -j "$JOBS" --target "${targets[@]}"

# Suppressions (tools/sanitize/<tool>.supp, each entry commented with why) are for findings inside system
# libraries only; a finding in our code is fixed, never suppressed.
SUPP="$ROOT/tools/sanitize"
supp() { [[ -f "$SUPP/$1.supp" ]] && printf ':suppressions=%s' "$SUPP/$1.supp"; true; }
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1:abort_on_error=0$(supp asan)}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-print_suppressions=0$(supp lsan)}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1$(supp ubsan)}"
export TSAN_OPTIONS="${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1$(supp tsan)}"
log "running ctest -R '$REGEX'"
ctest --test-dir "$BUILD" -R "$REGEX" -j "$JOBS" --output-on-failure --timeout 900
