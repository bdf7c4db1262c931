#!/bin/sh
# Builds the test suite and the libFuzzer targets with clang's AddressSanitizer +
# UndefinedBehaviorSanitizer (-DPRT_SANITIZE=ON -DPRT_FUZZ=ON: -fsanitize=address,undefined
# -fno-omit-frame-pointer -fno-sanitize-recover=undefined; prt_core also instrumented for
# libFuzzer's coverage) in one tree, build-asan/, and runs the sanitized subset of the CTest
# entries there. Any ASan report, any UB, or a leak outside scripts/lsan.supp fails the run.
# scripts/fuzz-smoke.sh then runs the fuzz targets of the same tree (CI: BUILD=build-asan).
# BUILD=dir overrides the folder, CC/CXX the compilers (clang; clang++).
#
# What the sanitizers are told, and why (docs/reliability.md, section 5):
#  * intercept_tls_get_addr=0: LeakSanitizer scans the dynamic TLS blocks that its
#    __tls_get_addr interceptor records. Up to GCC 13 and LLVM 16 the interceptor takes a block
#    for one with glibc 2.19's header when its address is 16 mod 4096, which since glibc 2.25 is
#    a malloc coincidence, and then scans a garbage range: "Tracer caught signal 11" at exit,
#    after every assertion passed (google/sanitizers#1322). That crashed CI twice and made a
#    good change reverted. Without the interceptor no dynamic TLS is recorded, so the exit scan
#    cannot crash this way. What it no longer scans: the TLS of dlopen()ed modules (PoCL, LLVM,
#    Mesa). prt's own thread_locals are in the static TLS of libprt or of the test binary
#    (loaded at start, not dlopen()ed), which LeakSanitizer still scans; so leaks of prt's code
#    are still found (tests/test_misuse.cpp's deliberate leak check says so).
#  * detect_leaks=1 with scripts/lsan.supp: when PoCL compiles a kernel (a cold POCL_CACHE_DIR,
#    as in CI), PoCL and its LLVM leave allocations they never free (a direct leak from libpocl,
#    indirect ones from libLLVM-15); the file suppresses leaks whose stacks reach those
#    libraries only. With a warm cache nothing needs suppressing.
#  * allocator_may_return_null=1: a request for terabytes (a test of an absurd size) must come
#    back as std::bad_alloc -> PRT_ERROR_OUT_OF_MEMORY, as it does without ASan.
#  * protect_shadow_gap=0: PoCL's pthread device maps memory where ASan's shadow gap is.
#  * What runs apart or not at all, each for a stated reason:
#    - The Python suites (python_bindings, python_bindings_host, python_distributed) are not run
#      here: python3 is not instrumented, so the library would need clang's shared ASan runtime
#      preloaded, and the CLI processes the tests start (linked with clang's static runtime)
#      then refuse to run ("linked against incompatible ASan runtimes"). The bindings call the
#      same C entry points the C++ suite calls here; `make test` runs them. install_consumer
#      (a C program built against the installed library by the system compiler) tests
#      packaging, and `make test` runs it.
#    - the renderers' tests (prt-render, prt-view: OpenGL through Mesa, under Xvfb) run with leak
#      checking off: Mesa's drivers, dlopen()ed and unloaded at exit, keep allocations LSan can
#      only show as "<unknown module>", so no suppression can name them. ASan and UBSan stay on.
#    - NOT_AGAIN: entries that run code paths the rest of this subset already runs, on more
#      data (docs/reliability.md lists what each covers): the numerical oracles that bake
#      2^16-2^18 samples per vertex (35-45 s each under ASan; the smaller [accuracy] and
#      [interreflect] tests run the same code), 10^7 samples on one triangle (the same bake
#      loop as every shadowed test), the host-engine suite (the whole suite again on the host
#      engine: its kernels' host twins are run by the [opencl] tests that compare the two),
#      the denoise filter's 40 draws on a synthetic grid for each of its 9 settings (73 s under
#      ASan; the [denoise] bakes run the same filter, with linear and ranged candidates chosen),
#      the golden tables under forced ISAs (the golden cases run once here) and the Python
#      suite on the host engine (python_bindings runs the same bindings).
#      `make test` runs them all.
# `sanitize.sh build` only configures and builds the tree (CI starts it beside `make test`).
set -eu
MODE=${1:-all}
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD=${BUILD:-build-asan}
JOBS=${JOBS:-$(nproc)}
CC=${CC:-clang}
CXX=${CXX:-clang++}
command -v "$CXX" >/dev/null 2>&1 || { echo "sanitize: $CXX not found (scripts/install-deps.sh test installs clang)" >&2; exit 1; }
mkdir -p "$BUILD"
echo '*' > "$BUILD/.gitignore"  # a build folder that git (and copies of the tree) ignore
# -O1 (ASan's own advice) with line tables only: stack traces keep file:line, and the tree
# builds in about half the time of -O2 -g.
CC=$CC CXX=$CXX cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPRT_SANITIZE=ON -DPRT_FUZZ=ON \
  -DPRT_BUILD_BENCH=OFF "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only -DNDEBUG" \
  "-DPRT_POCL_CACHE_DIR=${POCL_CACHE_DIR:-$(cd "$BUILD" && pwd)/pocl-cache}" >/dev/null
cmake --build "$BUILD" -j "$JOBS"
[ "$MODE" = build ] && exit 0
BUILD=$(cd "$BUILD" && pwd)

# PoCL's kernel cache: POCL_CACHE_DIR when set (CI: the Release tree's, warm), else the tree's own.
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$BUILD/pocl-cache}"
mkdir -p "$POCL_CACHE_DIR"
export ASAN_OPTIONS="detect_leaks=1:intercept_tls_get_addr=0:allocator_may_return_null=1:protect_shadow_gap=0:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$ROOT/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export PRT_SANITIZE=1  # tests/python/test_distributed.py skips itself

SEPARATE='^(python_bindings|python_bindings_host|python_distributed|install_consumer|prt-render.*|prt-view.*|render .*|webgl_.*)$'
NOT_AGAIN='^(The error estimate is honest.*|denoise: the cross-validated error of the full estimate.*|separate budgets: the estimated error is honest.*|A target-error bake meets its target on an unseen mesh|Bounces chosen for a spherical cavity reach the infinite sum|extremes: 10\^7 samples.*|host_engine_suite|golden_isa_.*)$'
status=0
# The leak checker is on and sees prt's leaks under these options: the canary test leaks a
# scene on purpose, and its run must fail with LeakSanitizer's report naming prt_scene_create.
if (cd "$BUILD" && bin/prt_tests "[lsan-canary]" >"$BUILD/lsan-canary.log" 2>&1); then
  echo "sanitize: the canary leak was not reported: LeakSanitizer is not checking" >&2
  status=1
elif grep -q 'ERROR: LeakSanitizer: detected memory leaks' "$BUILD/lsan-canary.log" &&
     grep -q 'prt_scene_create' "$BUILD/lsan-canary.log"; then
  echo "sanitize: LeakSanitizer reports the canary leak (prt_scene_create), as it must"
else
  echo "sanitize: the canary run failed without LeakSanitizer's report of it:" >&2
  tail -n 30 "$BUILD/lsan-canary.log" >&2
  status=1
fi
(cd "$BUILD" && ctest --output-on-failure -j "$JOBS" -E "$SEPARATE|$NOT_AGAIN") || status=1

# The renderers' tests, leak checking off (Mesa); the WebGL page's interaction test with them
# (prt-render --html and -o under the sanitizers; webgl_page, the pixel comparison of the same
# code in a browser, 31 s under ASan, only in the Release run).
if (cd "$BUILD" && ctest -N -R '^(prt-render.*|prt-view.*|render .*|webgl_interaction)$' | grep -q 'Total Tests: [1-9]'); then
  (cd "$BUILD" && ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0" \
     ctest --output-on-failure -j "$JOBS" -R '^(prt-render.*|prt-view.*|render .*|webgl_interaction)$') || status=1
fi

exit $status
