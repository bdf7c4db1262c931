add_executable(bench_project bench_project.cpp)
target_link_libraries(bench_project PRIVATE prt_core)
target_sources(bench_project PRIVATE ${CMAKE_SOURCE_DIR}/lib/api/api.cpp)
