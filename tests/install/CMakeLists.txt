# Consumers of the *installed* prt package: find_package(prt), link prt::prt from C (prt.h) and
# from C++17 (prt.hpp, the header-only wrapper; prt_homework.h through prt.h).
cmake_minimum_required(VERSION 3.20)
project(prt_consumer C CXX)
find_package(prt 0.1 REQUIRED)
add_executable(consumer main.c)
target_link_libraries(consumer PRIVATE prt::prt)
add_executable(consumer_cpp main.cpp)
set_target_properties(consumer_cpp PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
target_link_libraries(consumer_cpp PRIVATE prt::prt)
