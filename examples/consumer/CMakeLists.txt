# A program of another project that uses the installed usvs library:
#   cmake --install build --prefix /opt/usvs
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=/opt/usvs
#   cmake --build build-consumer && build-consumer/usvs_consumer
cmake_minimum_required(VERSION 3.16)
project(usvs_consumer LANGUAGES CXX)

find_package(usvs 0.1 REQUIRED)
message(STATUS "usvs ${usvs_VERSION} from ${usvs_DIR}, data in ${usvs_DATA_DIR}")

add_executable(usvs_consumer main.cpp)
target_link_libraries(usvs_consumer PRIVATE usvs::usvs)
# The installed configs: the package's data folder (usvs_DATA_DIR, include/usvs/DataPaths.h).
target_compile_definitions(usvs_consumer PRIVATE USVS_CONSUMER_CONFIG="${usvs_DATA_DIR}/config/egg_simulation.yaml")
