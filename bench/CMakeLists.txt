# Speed benchmark of the polar contour, built apart from the project so that the
# project's build stays free of benchmarks:
#   cmake -S bench -B build-bench -DCMAKE_BUILD_TYPE=Release && cmake --build build-bench -j2
#   taskset -c 0 build-bench/bench_contour [CONFIG.yaml ...]
cmake_minimum_required(VERSION 3.16)
project(usvs_bench LANGUAGES CXX)
set(USVS_BUILD_TESTS OFF CACHE BOOL "" FORCE)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/.. usvs EXCLUDE_FROM_ALL)
add_executable(bench_contour bench_contour.cpp)
target_link_libraries(bench_contour PRIVATE usvs::usvs)
target_compile_options(bench_contour PRIVATE -Wall -Wextra -Wpedantic)
