find_package(Catch2 2 REQUIRED)
include(Catch)

# One test binary; each tests/test_*.cpp is a subject (SH math, projection, images, CLI...).
file(GLOB PRT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(prt_tests main.cpp support.cpp ${PRT_TEST_SOURCES})
target_link_libraries(prt_tests PRIVATE prt_core Catch2::Catch2)
target_include_directories(prt_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${STB_INCLUDE_DIR})
target_compile_definitions(prt_tests PRIVATE
  PRT_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  PRT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  PRT_CLI="$<TARGET_FILE:prt_cli>")
# The public API is tested through the shared library's symbols, compiled in statically here
# so that internal units can be tested from the same binary.
target_sources(prt_tests PRIVATE $<TARGET_OBJECTS:prt_api>)
# The tests' own code is compiled unoptimised: it calls the library, whose code (prt_core,
# prt_api) keeps the build's optimisation, and -O0 compiles a test file 6x faster than -O3
# (test_misuse.cpp: 3.3 s against 19.4 s), a third of a build. Under the sanitizers it is not
# instrumented either: ASan and UBSan check the library's code, which is what the suite tests
# (the allocator is ASan's all the same, so leaks and bad frees of prt's memory are found).
# Catch2's header is precompiled once for every file but main.cpp, Catch's runner, which
# defines CATCH_CONFIG_RUNNER before including it (and, all of Catch's implementation, was the
# slowest file of a build: 129 s under clang's sanitizers at -O2).
target_compile_options(prt_tests PRIVATE -O0 -g0)
if(PRT_SANITIZE)
  target_compile_options(prt_tests PRIVATE -fno-sanitize=all)
endif()
target_precompile_headers(prt_tests PRIVATE <catch2/catch.hpp> <string> <vector>)
set_source_files_properties(main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
add_dependencies(prt_tests prt_cli)

# PoCL's kernel cache for the tests: the build's own by default. scripts/sanitize.sh in CI points
# it at the Release tree's, which `make test` has just filled (the same PoCL, device, kernels
# and options give the same binaries), so the sanitized run compiles no kernel again.
set(PRT_POCL_CACHE_DIR "${CMAKE_BINARY_DIR}/pocl-cache" CACHE PATH "PoCL's kernel cache for the tests")
set(PRT_TEST_ENV "POCL_CACHE_DIR=${PRT_POCL_CACHE_DIR}")
# Test names must not contain ';' (CTest splits on it); -w NoTests fails a name that matches
# nothing instead of passing it silently.
catch_discover_tests(prt_tests
  EXTRA_ARGS -w NoTests
  WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
  PROPERTIES ENVIRONMENT "${PRT_TEST_ENV}")

# The whole suite but the tests about OpenCL itself ([opencl]: kernels against the host engine,
# PoCL failures, device listing, golden hashes of PoCL's float bits) on the host reference
# engine: PRT_DEVICE=host must pass everything else. Left out as well, because they would run
# exactly what the default run does (no engine in them, or one the default run already checks
# on the same data): [sh] and [rotate] (SH math on the host, no engine), [render] (the
# renderers: their bakes are the [bake] tests'), the [oracle]s and the 10^7-sample extreme
# (the estimators' statistics, engine-independent; 17 s and 13 s here), and the browser's
# [.webgl] cases (webgl_page below: a filter of exclusions alone selects hidden cases too).
# 230 of 273 cases.
add_test(NAME host_engine_suite COMMAND prt_tests "~[opencl]~[sh]~[rotate]~[oracle]~[render]~[webgl]~\"extremes: 10^7*\""
         WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
# COST: the longest entries start first (ctest orders by it when it has no timings of its own, as
# in a clean clone), beside the many short ones rather than after them on one core: measured in
# CI, this one and the Python suites were the run's last 85, 27, 20 and 15 s.
set_tests_properties(host_engine_suite PROPERTIES COST 90 ENVIRONMENT "${PRT_TEST_ENV};PRT_DEVICE=host")

# The golden table under every ISA (issue 22 §1): Embree's intersectors forced to SSE4.2, AVX2 or
# AVX-512 (PRT_EMBREE_ISA, read in lib/trace only). Under SSE4.2 PoCL's kernel compiler is forced
# down too (its SSE4.1 kernel library and LLVM CPU nehalem: no FMA, which is what FP contraction
# changed), with a kernel cache of its own, and glibc's libm to its SSE2 functions; above it PoCL compiles for this CPU as in every other
# test (the default run is PoCL's best ISA here). The table is one for all
# (tests/test_golden.cpp); an ISA this CPU lacks makes prt_tests exit 77, which CTest reports as
# skipped.
foreach(isa sse4.2 avx2 avx512)
  set(env "${PRT_TEST_ENV};PRT_EMBREE_ISA=${isa}")
  if(isa STREQUAL "sse4.2")
    # ... and glibc's libm too (its ifuncs pick __sin_sse2, __atan2_sse2, ... instead of the FMA
    # variants, whose last bits differ): lib/core/pmath.hpp's SLEEF functions keep the table the same.
    set(env "POCL_CACHE_DIR=${CMAKE_BINARY_DIR}/pocl-cache-${isa};PRT_EMBREE_ISA=${isa};POCL_KERNELLIB_NAME=sse41;POCL_LLVM_CPU_NAME=nehalem;GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F")
  endif()
  add_test(NAME golden_isa_${isa} COMMAND prt_tests "[golden]" WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(golden_isa_${isa} PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT "${env}")
  if(isa STREQUAL "sse4.2")
    set_tests_properties(golden_isa_${isa} PROPERTIES COST 20)
  endif()
endforeach()

# The WebGL page of prt-render --html drawn by a real browser (issue 26): headless chromium
# (WebGL2 through ANGLE on SwiftShader) against prt-render's PNGs, the test cases tagged [.webgl]
# in tests/test_render.cpp (hidden: the entries above do not list them). Without chromium they
# exit 77: skipped (scripts/install-deps.sh test installs it).
add_test(NAME webgl_page COMMAND prt_tests "[webgl]" WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
set_tests_properties(webgl_page PROPERTIES COST 25 SKIP_RETURN_CODE 77 TIMEOUT 180 ENVIRONMENT "${PRT_TEST_ENV}")

# A C99 compile test of the public header, as a C program linked against the shared library.
add_executable(header_c99 header_c99.c)
target_link_libraries(header_c99 PRIVATE prt)
# Compiled as C99, linked by the C++ driver: under clang's sanitizers the instrumented C++
# library needs UBSan's C++ runtime (vptr and function-type checks) and libstdc++'s type
# info, which the C driver does not link.
set_target_properties(header_c99 PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF LINKER_LANGUAGE CXX)
target_compile_options(header_c99 PRIVATE -Wall -Wextra -pedantic -Werror -Wno-missing-field-initializers)
add_test(NAME header_c99 COMMAND header_c99)
set_tests_properties(header_c99 PROPERTIES ENVIRONMENT "${PRT_TEST_ENV}")

# Install the package into the build tree and build a C consumer against it with find_package.
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/install
          -P ${CMAKE_CURRENT_SOURCE_DIR}/install/run.cmake)
set_tests_properties(install_consumer PROPERTIES ENVIRONMENT "${PRT_TEST_ENV}")

# CTest splits test names on ';': refuse such names at configure time rather than run nothing.
foreach(src ${PRT_TEST_SOURCES})
  file(STRINGS ${src} bad REGEX "TEST_CASE\\(\"[^\"]*;")
  if(bad)
    message(FATAL_ERROR "${src}: a TEST_CASE name contains ';' (CTest would split it): ${bad}")
  endif()
  # A name starting with '-' is read by Catch as an option ("-o ..." = write the report to a file
  # and run every test): refuse it too.
  file(STRINGS ${src} dash REGEX "TEST_CASE\\(\"-")
  if(dash)
    message(FATAL_ERROR "${src}: a TEST_CASE name starts with '-' (Catch would take it for an option): ${dash}")
  endif()
endforeach()

# The Python bindings (bindings/python), through the library just built.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  # The architecture (docs/architecture.md): every #include of lib/, include/, cli/, apps/ and
  # examples/ against the floors of tests/tools/check_architecture.py's rule table, and no cycle
  # among the folders of lib/. No build needed: it reads the sources.
  add_test(NAME architecture
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_architecture.py ${CMAKE_SOURCE_DIR})
  # The WebGL page's input in headless chromium over the DevTools pipe: drags, wheel and keys do
  # what prt-view's do, and land bit for bit on the frames the page's URL opens (skipped, 77,
  # without chromium).
  add_test(NAME webgl_interaction
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/webgl/interaction.py $<TARGET_FILE_DIR:prt_cli> ${CMAKE_SOURCE_DIR})
  set_tests_properties(webgl_interaction PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180 ENVIRONMENT "${PRT_TEST_ENV}")
  add_test(NAME python_bindings
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider -m "not dask" ${CMAKE_SOURCE_DIR}/tests/python)
  set_tests_properties(python_bindings PROPERTIES COST 30
    ENVIRONMENT "POCL_CACHE_DIR=${PRT_POCL_CACHE_DIR};PRT_LIBRARY=$<TARGET_FILE:prt>;PRT_INCLUDE=${CMAKE_SOURCE_DIR}/include;PRT_CLI=$<TARGET_FILE:prt_cli>;PRT_BUILD_DIR=${CMAKE_BINARY_DIR}")
  # The same on the host engine, but the tests marked opencl.
  add_test(NAME python_bindings_host
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider -m "not opencl and not dask" ${CMAKE_SOURCE_DIR}/tests/python)
  set_tests_properties(python_bindings_host PROPERTIES COST 25
    ENVIRONMENT "PRT_DEVICE=host;POCL_CACHE_DIR=${PRT_POCL_CACHE_DIR};PRT_LIBRARY=$<TARGET_FILE:prt>;PRT_INCLUDE=${CMAKE_SOURCE_DIR}/include;PRT_CLI=$<TARGET_FILE:prt_cli>;PRT_BUILD_DIR=${CMAKE_BINARY_DIR}")
  # prt.distributed on a real Dask cluster of local processes (skipped without dask.distributed,
  # which scripts/install-deps.sh installs).
  add_test(NAME python_distributed
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider -m dask ${CMAKE_SOURCE_DIR}/tests/python/test_distributed.py)
  set_tests_properties(python_distributed PROPERTIES COST 20
    ENVIRONMENT "POCL_CACHE_DIR=${PRT_POCL_CACHE_DIR};PRT_LIBRARY=$<TARGET_FILE:prt>;PRT_INCLUDE=${CMAKE_SOURCE_DIR}/include;PRT_CLI=$<TARGET_FILE:prt_cli>;PRT_BUILD_DIR=${CMAKE_BINARY_DIR}"
    TIMEOUT 300)
endif()

