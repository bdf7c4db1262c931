cmake_minimum_required(VERSION 3.20)
project(prt VERSION 0.3.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_C_STANDARD 99)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(PRT_BUILD_TESTS "Build the tests (needs Catch2 2: Debian's catch2)" ON)
option(PRT_BUILD_BENCH "Build the benchmarks" ON)

# AddressSanitizer + UndefinedBehaviorSanitizer over everything (library, CLI, tests, bench);
# scripts/sanitize.sh builds and runs the suite this way in build-asan/.
option(PRT_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(PRT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

set(CL_TARGET_OPENCL_VERSION 120)
find_package(OpenCL REQUIRED)
find_package(embree 3 REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(pugixml REQUIRED)
find_package(Threads REQUIRED)
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)
find_library(STB_LIBRARY stb REQUIRED)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
# glTF: Debian's tinygltf header (libtinygltf-dev), its implementation compiled into prt_core
# (lib/mesh/tinygltf_impl.cpp) with nlohmann-json3-dev's JSON and the stb_image above.
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# SLEEF's pure-C scalar functions (libsleef-dev): elementary functions with the same bits on every
# x86-64 CPU, where glibc's libm picks an FMA or an SSE2 implementation at load time (lib/core/pmath.hpp).
find_path(SLEEF_INCLUDE_DIR sleef.h REQUIRED)
find_library(SLEEF_LIBRARY sleef REQUIRED)

# The version macros of the public header, from project(): generated/prt_version.h, which prt.h
# includes and which is installed beside it.
configure_file(${CMAKE_SOURCE_DIR}/include/prt_version.h.in ${CMAKE_BINARY_DIR}/generated/prt_version.h @ONLY)

# Kernel sources are embedded into the library, so an installed libprt needs no .cl files.
file(GLOB PRT_KERNELS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/kernels/*.cl)
set(PRT_KERNELS_CPP ${CMAKE_BINARY_DIR}/generated/kernels_embedded.cpp)
add_custom_command(
  OUTPUT ${PRT_KERNELS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${PRT_KERNELS_CPP} "-DSOURCES=${PRT_KERNELS}"
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  VERBATIM
  DEPENDS ${PRT_KERNELS} ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding OpenCL kernels")

# Everything but the C boundary, as a static library the tests can also reach.
add_library(prt_core STATIC
  lib/compute/engine.cpp
  lib/compute/host/engine.cpp
  lib/compute/opencl/device.cpp
  lib/compute/opencl/runtime.cpp
  lib/compute/opencl/engine.cpp
  lib/trace/trace.cpp
  lib/trace/origin.cpp
  lib/context/context.cpp
  lib/sh/sh.cpp
  lib/sh/window.cpp
  lib/sh/rotate.cpp
  lib/env/project.cpp
  lib/env/cube.cpp
  lib/image/image.cpp
  lib/image/exr.cpp
  lib/image/hdr.cpp
  lib/image/ldr.cpp
  lib/mesh/load.cpp
  lib/mesh/obj.cpp
  lib/mesh/layout_check.cpp
  lib/mesh/ply_off_stl.cpp
  lib/mesh/openmesh_import.cpp
  lib/mesh/identity.cpp
  lib/mesh/geometry.cpp
  lib/mesh/from_desc.cpp
  lib/mesh/gltf.cpp
  lib/mesh/gltf_access.cpp
  lib/mesh/texture.cpp
  lib/mesh/gltf_files.cpp
  lib/mesh/tinygltf_impl.cpp
  lib/transport/transport.cpp
  lib/transport/join.cpp
  lib/io/light_txt.cpp
  lib/io/prtt.cpp
  lib/io/gltf_write.cpp
  lib/io/texel_exr.cpp
  lib/io/file.cpp
  lib/common/asset_path.cpp
  lib/common/exr_header.cpp
  lib/common/read_file.cpp
  lib/common/text.cpp
  lib/scene/scene.cpp
  lib/bake/sampler.cpp
  lib/bake/options.cpp
  lib/bake/samples.cpp
  lib/bake/albedo.cpp
  lib/bake/neighbours.cpp
  lib/bake/bake.cpp
  lib/bake/baker.cpp
  lib/bake/denoise.cpp
  lib/bake/budgets.cpp
  lib/bake/atlas.cpp
  lib/bake/texels.cpp
  lib/bake/unocclude.cpp
  lib/bake/seams.cpp
  lib/bake/open_hemisphere.cpp
  ${PRT_KERNELS_CPP})
target_include_directories(prt_core PUBLIC include ${CMAKE_BINARY_DIR}/generated lib PRIVATE ${STB_INCLUDE_DIR} ${TINYGLTF_INCLUDE_DIR})
target_compile_definitions(prt_core PUBLIC CL_TARGET_OPENCL_VERSION=120 PRIVATE PRT_BUILDING_LIBRARY)
target_compile_options(prt_core PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
# open_hemisphere.cpp's pruning bound is rounding-safe only without fused multiply-adds (see the file).
# trace.cpp's hit barycentrics are the same bits on every x86-64 CPU only without them too
# (a build with -march=native would otherwise fuse where the CPU has FMA), and so are denoise.cpp's and
# neighbours.cpp's filter weights and sums.
set_source_files_properties(lib/bake/open_hemisphere.cpp lib/trace/trace.cpp lib/trace/origin.cpp lib/bake/denoise.cpp lib/bake/neighbours.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# tinygltf's implementation is Debian's code, not prt's: its warnings are not ours to fix.
set_source_files_properties(lib/mesh/tinygltf_impl.cpp PROPERTIES COMPILE_OPTIONS -w)
target_link_libraries(prt_core PUBLIC OpenCL::OpenCL embree OpenEXR::OpenEXR OpenEXR::OpenEXRCore OpenMeshCore pugixml::pugixml ${STB_LIBRARY} Threads::Threads
                      PRIVATE nlohmann_json::nlohmann_json ${SLEEF_LIBRARY})

# The C boundary, compiled once: the shared library, the tests and the benchmarks link these
# objects (each used to compile them again, 9 times a build).
# The homework (lib/homework): a client of prt.h inside the library, compiled with the C boundary.
add_library(prt_api OBJECT lib/api/api.cpp lib/api/api_bake.cpp lib/api/api_output.cpp lib/api/homework.cpp
            lib/homework/bake.cpp lib/homework/desc.cpp lib/homework/order.cpp lib/homework/plan.cpp
            lib/homework/report.cpp lib/homework/settings.cpp lib/homework/text.cpp lib/homework/transport_txt.cpp
            lib/homework/xml.cpp)
target_link_libraries(prt_api PUBLIC prt_core)
target_compile_definitions(prt_api PRIVATE PRT_BUILDING_LIBRARY)
target_compile_options(prt_api PRIVATE -Wall -Wextra -Wno-missing-field-initializers)

add_library(prt SHARED $<TARGET_OBJECTS:prt_api>)
target_link_libraries(prt PRIVATE prt_core)
target_include_directories(prt PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/include>
                           $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated> $<INSTALL_INTERFACE:include>)
target_compile_definitions(prt PRIVATE PRT_BUILDING_LIBRARY)
target_compile_options(prt PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
set_target_properties(prt PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

# What prt, prt-render and prt-view share: option values and the one-line error contract.
add_library(prt_apps_common STATIC apps/common/args.cpp)
target_include_directories(prt_apps_common PUBLIC apps/common ${CLI11_INCLUDE_DIR})
target_link_libraries(prt_apps_common PUBLIC prt)
target_compile_options(prt_apps_common PRIVATE -Wall -Wextra -Wno-missing-field-initializers)

add_executable(prt_cli cli/main.cpp cli/light.cpp cli/bake.cpp cli/rotate.cpp)
target_include_directories(prt_cli PRIVATE cli)
target_link_libraries(prt_cli PRIVATE prt prt_apps_common)
target_compile_options(prt_cli PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
# One translation unit: CLI11 is header-only and its templates were compiled four times (a
# fifth of a build's time); the files keep their own names apart (cli/common.hpp).
set_target_properties(prt_cli PROPERTIES OUTPUT_NAME prt UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)

include(GNUInstallDirs)
install(TARGETS prt EXPORT prtTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS prt_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES include/prt.h include/prt_homework.h include/prt.hpp ${CMAKE_BINARY_DIR}/generated/prt_version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/prt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})  # prt.h's parts, one per object
install(EXPORT prtTargets NAMESPACE prt:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/prt)
include(CMakePackageConfigHelpers)
file(WRITE ${CMAKE_BINARY_DIR}/prtConfig.cmake "include(\${CMAKE_CURRENT_LIST_DIR}/prtTargets.cmake)\n")
write_basic_package_version_file(${CMAKE_BINARY_DIR}/prtConfigVersion.cmake COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_BINARY_DIR}/prtConfig.cmake ${CMAKE_BINARY_DIR}/prtConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/prt)

# Without Catch2 the library, the tools and the renderers still configure and build: `make demo`
# installs only what they need (scripts/install-deps.sh demo). `make test` installs Catch2 and
# configures again; its ctest fails (--no-tests=error) rather than pass with no test built.
if(PRT_BUILD_TESTS)
  find_package(Catch2 2 QUIET)
  if(Catch2_FOUND)
    enable_testing()
    add_subdirectory(tests)
  else()
    message(WARNING "Catch2 2 not found (Debian: catch2, which `make test` installs): the tests are not built")
  endif()
endif()
if(PRT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
add_subdirectory(examples/render)

# Under the sanitizers the front ends and Debian's tinygltf compile unoptimised: their work is
# parsing arguments and JSON, the library's hot paths keep the tree's -O1, and CLI11's and
# tinygltf's templates at -O1 under ASan were a quarter of the sanitized tree's build.
if(PRT_SANITIZE)
  foreach(t prt_cli prt_apps_common prt_render_common prt_render_image prt_render prt_view)
    if(TARGET ${t})
      target_compile_options(${t} PRIVATE -O0)
    endif()
  endforeach()
  set_property(SOURCE lib/mesh/tinygltf_impl.cpp APPEND PROPERTY COMPILE_OPTIONS -O0)
endif()

# What `make demo` builds: the two programs scripts/demo.sh runs, as one target, so that make
# compiles their sources side by side (`--target a b` builds one target after the other).
add_custom_target(prt_demo)
add_dependencies(prt_demo prt_cli)
if(TARGET prt_render)
  add_dependencies(prt_demo prt_render)
endif()

# libFuzzer targets for the parsers (clang only; fuzz/CMakeLists.txt instruments prt_core).
option(PRT_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)
if(PRT_FUZZ)
  add_subdirectory(fuzz)
endif()
