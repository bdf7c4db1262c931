#!/bin/sh
# Builds the whole test suite with AddressSanitizer + UndefinedBehaviorSanitizer
# (-DPRT_SANITIZE=ON: -fsanitize=address,undefined -fno-omit-frame-pointer
# -fno-sanitize-recover=undefined) in build-asan/ and runs ctest there. Any ASan report, any UB,
# or a leak outside scripts/lsan.supp fails the run. BUILD=dir overrides the folder.
#
# What the sanitizers are told, and why (docs/reliability.md):
#  * detect_leaks=1 with scripts/lsan.supp: PoCL, its LLVM, the OpenCL ICD loader and Embree/TBB
#    keep process-lifetime allocations (device lists, compiled-kernel caches, thread pools) that
#    they never free; the file suppresses leaks whose stacks go through those libraries only.
#  * detect_odr_violation=0: libOpenCL and PoCL/LLVM export the same symbols twice (a known
#    PoCL-under-ASan false positive); prt's own objects are not affected.
#  * allocator_may_return_null=1: a request for terabytes (a test of an absurd size) must come
#    back as std::bad_alloc -> PRT_ERROR_OUT_OF_MEMORY, as it does without ASan.
#  * The Python bindings' test loads libprt into an uninstrumented python3: it runs with the
#    ASan runtime preloaded and leak checking off (CPython itself keeps its memory at exit).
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
export ASAN_OPTIONS="detect_leaks=1:detect_odr_violation=0:allocator_may_return_null=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=0"
export LSAN_OPTIONS="suppressions=$ROOT/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"

status=0
(cd "$BUILD" && ctest --output-on-failure -j "$JOBS" -E '^python_bindings$') || status=1

# The Python test (when CTest has it) with the runtime preloaded.
if (cd "$BUILD" && ctest -N -R '^python_bindings$' | grep -q 'Total Tests: 1'); then
  ASAN_LIB=$(${CC:-cc} -print-file-name=libasan.so)
  UBSAN_LIB=$(${CC:-cc} -print-file-name=libubsan.so)
  (cd "$BUILD" && LD_PRELOAD="$ASAN_LIB $UBSAN_LIB" ASAN_OPTIONS="$ASAN_OPTIONS:detect_leaks=0" \
     ctest --output-on-failure -R '^python_bindings$') || status=1
fi
exit $status
