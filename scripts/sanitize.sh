#!/bin/sh
# Builds the whole test suite with AddressSanitizer + UndefinedBehaviorSanitizer
# (-DPRT_SANITIZE=ON: -fsanitize=address,undefined -fno-omit-frame-pointer
# -fno-sanitize-recover=undefined) in build-asan/ and runs ctest there. Any ASan report, any UB,
# or a leak outside scripts/lsan.supp fails the run. BUILD=dir overrides the folder.
#
# What the sanitizers are told, and why (docs/reliability.md):
#  * detect_leaks=1 with scripts/lsan.supp: when PoCL compiles a kernel (a cold POCL_CACHE_DIR,
#    as in CI), PoCL and its LLVM leave allocations they never free (LSan: a direct leak from
#    libpocl, indirect ones from libLLVM-15); the file suppresses leaks whose stacks reach those
#    libraries only. With a warm cache nothing needs suppressing.
#  * allocator_may_return_null=1: a request for terabytes (a test of an absurd size) must come
#    back as std::bad_alloc -> PRT_ERROR_OUT_OF_MEMORY, as it does without ASan.
#  * protect_shadow_gap=0: PoCL's pthread device maps memory where ASan's shadow gap is; with the
#    gap protected, LeakSanitizer's exit-time thread scan can crash ("Tracer caught signal 11").
#  * Three groups run apart, each for a stated reason:
#    - python_bindings loads the instrumented libprt into python3, which is not instrumented: it
#      runs with the ASan runtime preloaded and leak checking off (CPython keeps its memory at
#      exit). install_consumer is not run here: it builds a C program against the installed
#      library with the system compiler, which a preloaded ASan runtime breaks (it reports the
#      compiler's own allocations); it tests packaging, and `make test` runs it.
#      python_distributed (prt.distributed on real `dask scheduler`/`dask worker` processes) is
#      not run here: Dask's worker processes with a preloaded ASan runtime are not what it tests
#      (its module skips itself where PRT_SANITIZE is set or LD_PRELOAD names an ASan runtime).
#    - the renderers' tests (prt-render, prt-view: OpenGL through Mesa, under Xvfb) run with leak
#      checking off: Mesa's drivers, dlopen()ed and unloaded at exit, keep allocations LSan can
#      only show as "<unknown module>", so no suppression can name them. ASan and UBSan stay on.
set -eu
cd "$(dirname "$0")/.."
ROOT=$(pwd)
BUILD=${BUILD:-build-asan}
JOBS=${JOBS:-$(nproc)}
mkdir -p "$BUILD"
echo '*' > "$BUILD/.gitignore"  # a build folder that git (and copies of the tree) ignore
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DPRT_SANITIZE=ON -DPRT_BUILD_BENCH=OFF >/dev/null
cmake --build "$BUILD" -j "$JOBS"
BUILD=$(cd "$BUILD" && pwd)

export POCL_CACHE_DIR="$BUILD/pocl-cache"
mkdir -p "$POCL_CACHE_DIR"
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=1:protect_shadow_gap=0:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$ROOT/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

status=0
# LSAN_DTLS: a test whose process LeakSanitizer cannot scan. GCC 12's LSan crashes at exit
# ("Tracer caught signal 11" after "DTLS 10 at 0x...1839-0x...293b", a garbage range) on a
# dlopen()ed module's dynamic TLS in glibc 2.36 when this process reads an OpenEXR file before
# PoCL starts (the OpenCL runtime is made on first use). A crash of the leak checker itself, not
# of prt: it runs with ASan and UBSan on and leak checking off.
LSAN_DTLS="^prt light writes light.txt equal to the C API's projection\$"
export PRT_SANITIZE=1  # tests/python/test_distributed.py skips itself
SEPARATE='^(python_bindings|python_bindings_host|python_distributed|install_consumer|prt-render.*|prt-view.*|render .*)$'
# HEAVY: the numerical oracles that bake 2^16-2^18 samples per vertex (docs/accuracy.md). They
# run the code paths of the smaller [accuracy] and [interreflect] tests that stay here, and took
# 35-45 s each under ASan (a third of this script); `make test` runs them.
HEAVY='^(The error estimate is honest.*|A target-error bake meets its target on an unseen mesh|Bounces chosen for a spherical cavity reach the infinite sum)$'
(cd "$BUILD" && ctest --output-on-failure -j "$JOBS" -E "$SEPARATE|$LSAN_DTLS|$HEAVY") || status=1
(cd "$BUILD" && ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0" ctest --output-on-failure -R "$LSAN_DTLS") || status=1

# The renderers' tests, leak checking off (Mesa).
if (cd "$BUILD" && ctest -N -R '^(prt-render.*|prt-view.*|render .*)$' | grep -q 'Total Tests: [1-9]'); then
  (cd "$BUILD" && ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0" \
     ctest --output-on-failure -j "$JOBS" -R '^(prt-render.*|prt-view.*|render .*)$') || status=1
fi

# python3 hosting the instrumented library, with the runtime preloaded.
ASAN_LIB=$(${CC:-cc} -print-file-name=libasan.so)
UBSAN_LIB=$(${CC:-cc} -print-file-name=libubsan.so)
(cd "$BUILD" && LD_PRELOAD="$ASAN_LIB $UBSAN_LIB" ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0" \
   ctest --output-on-failure -R '^(python_bindings|python_bindings_host)$') || status=1
exit $status
