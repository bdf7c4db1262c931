#!/bin/sh
# valgrind memcheck over a minimal set of command-line runs of the release build: `prt light` on a
# small HDR, `prt bake` (shadowed and interreflected) of a tiny mesh with few samples, and the
# error paths of malformed inputs and bad arguments. Fails when memcheck reports an error (an
# invalid read or write, a use of uninitialised memory, a definite leak) outside
# scripts/valgrind.supp. BUILD=dir picks the build (default build/, built here if needed).
# The kernels are compiled once outside valgrind first, so that PoCL's LLVM does not run under
# it (much slower, and its own allocations are not prt's).
# Eight runs (2026-12: from eleven): memcheck has reported nothing in any CI run so far
# (docs/reliability.md section 9); what it alone finds is a read of uninitialised memory, so it
# keeps the runs that go through prt's main paths (projection, shadowed and interreflected
# bakes) and one error path per front door (missing file, malformed mesh, prt.xml, light.txt,
# option). The three malformed files it dropped (truncated EXR, corrupt HDR run, OFF without
# counts) are read under ASan + UBSan by the malformed corpus and by fuzz_exr, fuzz_hdr and
# fuzz_mesh from seeds of their own.
set -eu
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD=${BUILD:-build}
command -v valgrind >/dev/null 2>&1 || { echo "valgrind.sh: valgrind not found (apt-get install valgrind)" >&2; exit 1; }
[ -x "$BUILD/bin/prt" ] || { cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >/dev/null && cmake --build "$BUILD" -j "$(nproc)" --target prt_cli; }
PRT=$(cd "$BUILD/bin" && pwd)/prt
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$(cd "$BUILD" && pwd)/pocl-cache}
mkdir -p "$POCL_CACHE_DIR"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
mkdir -p "$TMP/warm" "$TMP/shadowed" "$TMP/inter" "$TMP/x" "$TMP/x4" "$TMP/x5"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\nv 0 0 -0.5\nv 2 0 -0.5\nv 0 2 -0.5\nf 5 6 7\n' >"$TMP/tet.obj"
HDR=$ROOT/tests/data/env/forest_posx.hdr
BAD=$ROOT/tests/data/malformed

# Warm PoCL's kernel cache (orders 2 and 4, float) outside valgrind.
"$PRT" light "$HDR" --order 4 -o "$TMP/warm.txt" >/dev/null
"$PRT" light "$HDR" --order 2 -o "$TMP/warm.txt" >/dev/null
"$PRT" bake --mesh "$TMP/tet.obj" --env "$HDR" --type interreflection --bounces 1 --samples 8 -o "$TMP/warm" >/dev/null 2>&1

status=0
n=0
JOBS=${JOBS:-$(nproc)}
running=0
# vg EXPECTED_EXIT ARGS...: runs prt under memcheck, JOBS runs at a time (memcheck is one
# thread); the tool's own exit code must be EXPECTED_EXIT. Results are read in order at the end.
vg() {
  expect=$1
  shift
  n=$((n + 1))
  (
    log="$TMP/vg$n.log"
    set +e
    valgrind --tool=memcheck --error-exitcode=99 --leak-check=full --errors-for-leak-kinds=definite \
      --show-leak-kinds=definite --num-callers=30 --suppressions="$ROOT/scripts/valgrind.supp" \
      --log-file="$log" "$PRT" "$@" >"$TMP/out$n.txt" 2>&1
    rc=$?
    errors=$(sed -n 's/.*ERROR SUMMARY: \([0-9]*\) errors.*/\1/p' "$log" | tail -1)
    if [ "$rc" = "$expect" ] && [ "${errors:-1}" = 0 ]; then
      echo "ok   prt $* (exit $rc, 0 memcheck errors)" >"$TMP/result$n"
    else
      { echo "FAIL prt $* (exit $rc, expected $expect; ${errors:-?} memcheck errors)"; cat "$log"; } >"$TMP/result$n"
    fi
  ) &
  running=$((running + 1))
  if [ "$running" -ge "$JOBS" ]; then
    wait
    running=0
  fi
}
vg 0 light "$HDR" --order 4 -o "$TMP/light.txt"
vg 0 bake --mesh "$TMP/tet.obj" --env "$HDR" --type shadowed --samples 16 -o "$TMP/shadowed"
vg 0 bake --mesh "$TMP/tet.obj" --env "$HDR" --type interreflection --bounces 1 --samples 8 -o "$TMP/inter"
vg 1 light /no/such/environment.hdr -o "$TMP/x1.txt"
vg 1 bake --mesh "$BAD/ply_garbage_header.ply" --env "$HDR" -o "$TMP/x4"
vg 1 bake "$BAD/xml_bad_type.prt.xml"
vg 1 rotate "$BAD/light_nan.txt" --axis 0,1,0 --angle 90 -o "$TMP/x6.txt"
vg 1 light "$HDR" --order 99 -o "$TMP/x7.txt"
wait
ok=0
bad=0
i=1
while [ "$i" -le "$n" ]; do
  cat "$TMP/result$i"
  if grep -q '^ok ' "$TMP/result$i"; then ok=$((ok + 1)); else bad=$((bad + 1)); status=1; fi
  i=$((i + 1))
done
echo "valgrind: $ok passed, $bad failed"
exit $status
