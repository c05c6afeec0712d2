cmake_minimum_required(VERSION 3.16)
project(usvs VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(USVS_BUILD_TESTS "Build the GoogleTest unit tests" ON)
option(USVS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

find_package(VISP 3.5 REQUIRED COMPONENTS visp_core visp_vs visp_visual_features visp_robot)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)

if(USVS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# One library: every concept of the method lives in src/, its interface in include/usvs/.
file(GLOB USVS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(usvs_lib ${USVS_SOURCES})
set_target_properties(usvs_lib PROPERTIES OUTPUT_NAME usvs POSITION_INDEPENDENT_CODE ON)
target_include_directories(usvs_lib PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>
  ${VISP_INCLUDE_DIRS})
target_link_libraries(usvs_lib PUBLIC ${VISP_LIBRARIES} ${OpenCV_LIBS} Eigen3::Eigen yaml-cpp
  nlohmann_json::nlohmann_json Threads::Threads ZLIB::ZLIB)
target_compile_options(usvs_lib PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(usvs_lib PUBLIC USVS_VERSION="${PROJECT_VERSION}"
  USVS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# Thin command-line program: parse, wire, run.
file(GLOB USVS_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.cpp)
add_executable(usvs ${USVS_APP_SOURCES})
target_link_libraries(usvs PRIVATE usvs_lib CLI11::CLI11)
target_compile_options(usvs PRIVATE -Wall -Wextra -Wpedantic)

if(USVS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(GNUInstallDirs)
install(TARGETS usvs usvs_lib RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/usvs DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/usvs/config)
