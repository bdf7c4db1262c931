#!/bin/sh
# Fuzz smoke test: the libFuzzer targets (fuzz/, -DPRT_FUZZ=ON with clang), each for SECONDS
# (default 10) from its seed corpus in fuzz/corpus/<target>/, JOBS (default: the cores) at a
# time, with ASan + UBSan, a 10 s per-input timeout and a 2 GB memory limit. New inputs go to a
# scratch folder, never into the committed corpus. Any crash, hang, leak or UB fails the run;
# the input that caused it is left in $BUILD/artifacts/. BUILD=dir (default build-fuzz) and
# SECONDS_PER_TARGET=n (or a first argument) override.
#
# A BUILD already configured with PRT_FUZZ=ON is reused as it is: CI builds the fuzz targets in
# scripts/sanitize.sh's tree (build-asan, clang, the same ASan + UBSan), so they cost no build
# of their own here. Every input of every seed corpus runs first, whatever the time cap: the
# regression inputs of the past findings (fuzz/RESULTS.md) stay in the smoke run.
# The long runs whose figures are in fuzz/RESULTS.md used -max_total_time=600 per target.
#
# `fuzz-smoke.sh seeds` (CI): every input of every seed corpus once (-runs=0), no mutations:
# the same inputs on every machine and every run, so that CI's verdict depends on the code
# alone. A time (the default, or a number of seconds) explores with a random seed: new inputs
# each run, which may find a bug at any time, so it runs outside CI (fuzz/RESULTS.md), and what
# it finds joins the seeds. (libFuzzer with a fixed -seed and -runs is not repeatable for these
# targets: the inputs go through temporary paths whose names feed its comparison tables.)
set -eu
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD=${BUILD:-build-fuzz}
SECS=${SECONDS_PER_TARGET:-${1:-10}}
SEEDS=0
[ "$SECS" = seeds ] && SEEDS=1
JOBS=${JOBS:-$(nproc)}
CC=${FUZZ_CC:-clang}
CXX=${FUZZ_CXX:-clang++}
command -v "$CXX" >/dev/null 2>&1 || { echo "fuzz-smoke: $CXX not found (apt-get install clang libclang-rt-14-dev)" >&2; exit 1; }
mkdir -p "$BUILD"
echo '*' > "$BUILD/.gitignore"
if ! grep -q '^PRT_FUZZ:BOOL=ON' "$BUILD/CMakeCache.txt" 2>/dev/null; then
  CC=$CC CXX=$CXX cmake -S . -B "$BUILD" -DPRT_FUZZ=ON -DPRT_BUILD_TESTS=OFF -DPRT_BUILD_BENCH=OFF \
    -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
fi
cmake --build "$BUILD" -j "$JOBS" --target prt_fuzz_all
BUILD=$(cd "$BUILD" && pwd)
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
mkdir -p "$BUILD/artifacts"
# One target: its log in fuzz-work/<t>.log, its line in fuzz-work/<t>.result.
one() {
  t=$1
  work="$BUILD/fuzz-work/$t"
  rm -rf "$work"
  mkdir -p "$work"
  if [ "$SEEDS" = 1 ]; then
    limit="-runs=0"
    what="every seed input"
  else
    limit="-max_total_time=$SECS"
    what="${SECS}s"
  fi
  # shellcheck disable=SC2086
  if TMPDIR="$BUILD/fuzz-work" "$BUILD/bin/fuzz_$t" "$work" "$ROOT/fuzz/corpus/$t" $limit \
       -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$BUILD/artifacts/$t-" \
       >"$BUILD/fuzz-work/$t.log" 2>&1; then
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$BUILD/fuzz-work/$t.log")
    cov=$(grep -o 'cov: [0-9]*' "$BUILD/fuzz-work/$t.log" | tail -1)
    echo "fuzz_$t: $what ... ok ($runs runs, $cov)" >"$BUILD/fuzz-work/$t.result"
  else
    echo "fuzz_$t: $what ... FAILED" >"$BUILD/fuzz-work/$t.result"
  fi
}
TARGETS="mesh gltf exr hdr ldr xml light transport texel_exr"
mkdir -p "$BUILD/fuzz-work"
rm -f "$BUILD"/fuzz-work/*.result
# JOBS targets at a time (each libFuzzer process is one thread).
running=0
for t in $TARGETS; do
  one "$t" &
  running=$((running + 1))
  if [ "$running" -ge "$JOBS" ]; then
    wait
    running=0
  fi
done
wait
status=0
ok=0
bad=0
for t in $TARGETS; do
  cat "$BUILD/fuzz-work/$t.result"
  if grep -q ' ok ' "$BUILD/fuzz-work/$t.result"; then
    ok=$((ok + 1))
  else
    tail -n 40 "$BUILD/fuzz-work/$t.log"
    status=1
    bad=$((bad + 1))
  fi
done
echo "fuzz: $ok passed, $bad failed"
exit $status
