# libFuzzer targets, one per parser (configured by -DPRT_FUZZ=ON in the top-level CMakeLists.txt).
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DPRT_FUZZ=ON -DPRT_BUILD_TESTS=OFF \
#     -DPRT_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
#   cmake --build build-fuzz --target prt_fuzz_all
#   build-fuzz/bin/fuzz_mesh fuzz/corpus/mesh -max_total_time=600
# The targets call the parsers directly (no prt_context: no OpenCL, no Embree). prt_core is
# instrumented for coverage and checked by ASan and UBSan in this configuration; the
# libraries it calls (OpenMesh, OpenEXR, stb_image, pugixml) are Debian's, not instrumented
# (tinygltf is: its implementation is compiled into prt_core, lib/mesh/tinygltf_impl.cpp),
# but ASan still checks every access prt's code makes to what they return. fuzz/RESULTS.md
# holds the figures of the runs; scripts/fuzz-smoke.sh runs each target briefly.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PRT_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

set(PRT_FUZZ_SANITIZERS address,undefined)
target_compile_options(prt_core PRIVATE -fsanitize=fuzzer-no-link,${PRT_FUZZ_SANITIZERS}
                       -fno-omit-frame-pointer -fno-sanitize-recover=undefined -gline-tables-only)
target_link_options(prt_core INTERFACE -fsanitize=${PRT_FUZZ_SANITIZERS})

# Every executable that links prt_core's instrumented objects, directly or through the shared
# libprt, needs the sanitizer runtimes at its link too.
function(prt_fuzz_link_runtimes dir)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t ${targets})
    get_target_property(type ${t} TYPE)
    if(type STREQUAL "EXECUTABLE" OR type STREQUAL "SHARED_LIBRARY")
      target_link_options(${t} PRIVATE -fsanitize=${PRT_FUZZ_SANITIZERS})
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(d ${subdirs})
    prt_fuzz_link_runtimes(${d})
  endforeach()
endfunction()
prt_fuzz_link_runtimes(${CMAKE_SOURCE_DIR})

set(PRT_FUZZ_TARGETS fuzz_mesh fuzz_gltf fuzz_exr fuzz_hdr fuzz_ldr fuzz_xml fuzz_light fuzz_transport fuzz_texel_exr)
foreach(t ${PRT_FUZZ_TARGETS})
  add_executable(${t} ${t}.cpp)
  target_link_libraries(${t} PRIVATE prt_core)
  target_compile_options(${t} PRIVATE -fsanitize=fuzzer,${PRT_FUZZ_SANITIZERS} -gline-tables-only)
  target_link_options(${t} PRIVATE -fsanitize=fuzzer,${PRT_FUZZ_SANITIZERS})
endforeach()
# prt.xml is lib/homework's (a client of prt.h, compiled with the C boundary): its parser and the
# text helpers it uses are compiled into the target itself, instrumented as the target is.
target_sources(fuzz_xml PRIVATE ${CMAKE_SOURCE_DIR}/lib/homework/xml.cpp ${CMAKE_SOURCE_DIR}/lib/homework/text.cpp)
add_custom_target(prt_fuzz_all DEPENDS ${PRT_FUZZ_TARGETS})
