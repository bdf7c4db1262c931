# A consumer of the *installed* prt package: find_package(prt), link prt::prt from C.
cmake_minimum_required(VERSION 3.20)
project(prt_consumer C)
find_package(prt 0.1 REQUIRED)
add_executable(consumer main.c)
target_link_libraries(consumer PRIVATE prt::prt)
