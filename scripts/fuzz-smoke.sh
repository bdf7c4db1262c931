#!/bin/sh
# Fuzz smoke test: builds the libFuzzer targets (fuzz/, -DPRT_FUZZ=ON with clang) in build-fuzz/
# and runs each for SECONDS (default 30) from its seed corpus in fuzz/corpus/<target>/, with
# ASan + UBSan, a 10 s per-input timeout and a 2 GB memory limit. New inputs go to a scratch
# folder, never into the committed corpus. Any crash, hang, leak or UB fails the run; the input
# that caused it is left in build-fuzz/artifacts/. BUILD=dir and SECONDS_PER_TARGET=n (or a first argument) override.
# The long runs whose figures are in fuzz/RESULTS.md used -max_total_time=600 per target.
set -eu
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD=${BUILD:-build-fuzz}
SECS=${SECONDS_PER_TARGET:-${1:-30}}
JOBS=${JOBS:-$(nproc)}
CC=${FUZZ_CC:-clang}
CXX=${FUZZ_CXX:-clang++}
command -v "$CXX" >/dev/null 2>&1 || { echo "fuzz-smoke: $CXX not found (apt-get install clang libclang-rt-14-dev)" >&2; exit 1; }
mkdir -p "$BUILD"
echo '*' > "$BUILD/.gitignore"
CC=$CC CXX=$CXX cmake -S . -B "$BUILD" -DPRT_FUZZ=ON -DPRT_BUILD_TESTS=OFF -DPRT_BUILD_BENCH=OFF \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$BUILD" -j "$JOBS" --target prt_fuzz_all
BUILD=$(cd "$BUILD" && pwd)
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
mkdir -p "$BUILD/artifacts"
status=0
ok=0
bad=0
for t in mesh gltf exr hdr ldr xml light transport; do
  work="$BUILD/fuzz-work/$t"
  rm -rf "$work"
  mkdir -p "$work"
  printf 'fuzz_%s: %ss ... ' "$t" "$SECS"
  if TMPDIR="$BUILD/fuzz-work" "$BUILD/bin/fuzz_$t" "$work" "$ROOT/fuzz/corpus/$t" -max_total_time="$SECS" \
       -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$BUILD/artifacts/$t-" \
       >"$BUILD/fuzz-work/$t.log" 2>&1; then
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$BUILD/fuzz-work/$t.log")
    cov=$(grep -o 'cov: [0-9]*' "$BUILD/fuzz-work/$t.log" | tail -1)
    echo "ok ($runs runs, $cov)"
    ok=$((ok + 1))
  else
    echo "FAILED"
    tail -n 40 "$BUILD/fuzz-work/$t.log"
    status=1
    bad=$((bad + 1))
  fi
done
echo "fuzz: $ok passed, $bad failed"
exit $status
