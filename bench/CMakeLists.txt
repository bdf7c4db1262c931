foreach(b bench_project bench_bake bench_interreflect bench_memory bench_adaptive bench_exact bench_passes)
  add_executable(${b} ${b}.cpp $<TARGET_OBJECTS:prt_api>)
  target_link_libraries(${b} PRIVATE prt_core)
  target_compile_definitions(${b} PRIVATE PRT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endforeach()

# bench_rotate: prt_sh_rotate, and google/spherical-harmonics' Rotation as the baseline of the
# same run when PRT_GOOGLE_SH_DIR names a checkout of it (it needs Eigen 3: libeigen3-dev).
add_executable(bench_rotate bench_rotate.cpp $<TARGET_OBJECTS:prt_api>)
target_link_libraries(bench_rotate PRIVATE prt_core)
set(PRT_GOOGLE_SH_DIR "" CACHE PATH "A checkout of google/spherical-harmonics for bench_rotate's baseline")
if(PRT_GOOGLE_SH_DIR)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  target_sources(bench_rotate PRIVATE ${PRT_GOOGLE_SH_DIR}/sh/spherical_harmonics.cc ${PRT_GOOGLE_SH_DIR}/sh/default_image.cc)
  target_include_directories(bench_rotate PRIVATE ${PRT_GOOGLE_SH_DIR})
  target_link_libraries(bench_rotate PRIVATE Eigen3::Eigen)
  target_compile_definitions(bench_rotate PRIVATE PRT_HAVE_GOOGLE_SH)
endif()

# bench_enclosure: prt.h's calls only (linked to libprt), so it also builds against an older
# library for a before/after table in one run.
add_executable(bench_enclosure bench_enclosure.cpp)
target_link_libraries(bench_enclosure PRIVATE prt)
