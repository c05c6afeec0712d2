cmake_minimum_required(VERSION 3.16)
# C: ITK 5.2's package config looks for HDF5 (for modules usvs does not use) with a C test.
project(usvs VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(USVS_BUILD_TESTS "Build the GoogleTest unit tests" ON)
option(USVS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# The data folder of an installed tree (DataPaths.h): config/ and python/usvs_tools/.
set(USVS_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/usvs)
set(USVS_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/usvs)
if(BUILD_SHARED_LIBS)
  # The installed usvs finds a shared libusvs in <prefix>/lib wherever the prefix is.
  set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()

# Not visp_robot, OpenCV's imgcodecs or videoio: with their dependencies they load 270 shared
# libraries into every process, 0.25 s of each start (docs/development.md). The free-flying probe
# is integrated in SimulatedProbe.cpp, PNG files go through libspng, the video through libjpeg-turbo.
find_package(VISP 3.5 REQUIRED COMPONENTS visp_core visp_vs visp_visual_features)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SPNG REQUIRED IMPORTED_TARGET spng)
pkg_check_modules(TURBOJPEG REQUIRED IMPORTED_TARGET libturbojpeg)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
# DICOM B-mode files (BModeImage.cpp): Debian's libgdcm-dev.
find_package(GDCM 3 REQUIRED)
# Volume files (ImageFile.cpp): MetaImage, NRRD and NIfTI through ITK (Debian's
# libinsighttoolkit5-dev), its IO modules only; ITK stays out of include/usvs/.
find_package(ITK 5 REQUIRED COMPONENTS ITKIOImageBase ITKIOMeta ITKIONRRD ITKIONIFTI)
# OpenIGTLink (IgtlConnection.cpp): Debian's libopenigtlink-dev 1.11, whose CMake package gives
# variables, not targets; private to the library, so that usvs::usvs does not export it.
find_package(OpenIGTLink REQUIRED NO_MODULE) # 1.11: no version file
find_library(USVS_OPENIGTLINK_LIBRARY NAMES ${OpenIGTLink_LIBRARIES} HINTS ${OpenIGTLink_LIBRARY_DIRS} REQUIRED)

if(USVS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# One library: every concept of the method lives in src/, its interface in include/usvs/.
file(GLOB USVS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(usvs_lib ${USVS_SOURCES})
add_library(usvs::usvs ALIAS usvs_lib)
set_target_properties(usvs_lib PROPERTIES OUTPUT_NAME usvs EXPORT_NAME usvs POSITION_INDEPENDENT_CODE ON)
target_compile_features(usvs_lib PUBLIC cxx_std_17)
target_include_directories(usvs_lib PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# What the headers of include/usvs/ include.
target_link_libraries(usvs_lib PUBLIC visp_core visp_vs visp_visual_features opencv_core Eigen3::Eigen
                                      nlohmann_json::nlohmann_json)
# What only src/ uses.
target_link_libraries(usvs_lib PRIVATE opencv_imgproc PkgConfig::SPNG PkgConfig::TURBOJPEG yaml-cpp ZLIB::ZLIB
                                       Threads::Threads gdcmMSFF ${ITK_LIBRARIES} ${USVS_OPENIGTLINK_LIBRARY})
target_include_directories(usvs_lib SYSTEM PRIVATE ${ITK_INCLUDE_DIRS} ${OpenIGTLink_INCLUDE_DIRS})
target_compile_options(usvs_lib PRIVATE -Wall -Wextra -Wpedantic)
# Precompiled headers: most of the 150 000 lines each translation unit reads are ViSP, Eigen,
# OpenCV and nlohmann/json; they are parsed once per target instead (docs/development.md).
set(USVS_PRECOMPILED_HEADERS
    <algorithm>
    <cmath>
    <filesystem>
    <memory>
    <optional>
    <string>
    <vector>
    <Eigen/Core>
    <Eigen/Geometry>
    <opencv2/core.hpp>
    <opencv2/imgproc.hpp>
    <nlohmann/json.hpp>
    <visp3/core/vpColVector.h>
    <visp3/core/vpExponentialMap.h>
    <visp3/core/vpHomogeneousMatrix.h>
    <visp3/core/vpMatrix.h>)
target_precompile_headers(usvs_lib PRIVATE ${USVS_PRECOMPILED_HEADERS})
# ITK bundles its own Eigen, whose headers clash with the system Eigen of the precompiled ones.
set_source_files_properties(src/ImageFile.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
# Rule 3 of DataPaths.h: the source tree holds the data of a build tree.
target_compile_definitions(usvs_lib PRIVATE USVS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

# Thin command-line program: parse, wire, run.
file(GLOB USVS_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.cpp)
add_executable(usvs ${USVS_APP_SOURCES})
target_link_libraries(usvs PRIVATE usvs::usvs CLI11::CLI11 opencv_imgproc)
target_compile_options(usvs PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(usvs PRIVATE USVS_VERSION="${PROJECT_VERSION}")
# One translation unit, so that CLI11's header-only code compiles once, not once for each file
# of apps/ (docs/development.md, where the CI's time goes). Names in their anonymous namespaces
# must differ.
set_target_properties(usvs PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)

if(USVS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# The installed tree: bin/usvs, lib/libusvs, include/usvs/, the CMake package (find_package(usvs),
# target usvs::usvs) and the data folder share/usvs.
install(TARGETS usvs RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(
  TARGETS usvs_lib
  EXPORT usvsTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/usvs DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY config/ DESTINATION ${USVS_INSTALL_DATADIR}/config)
install(DIRECTORY python/usvs_tools DESTINATION ${USVS_INSTALL_DATADIR}/python PATTERN __pycache__ EXCLUDE)
install(EXPORT usvsTargets NAMESPACE usvs:: DESTINATION ${USVS_INSTALL_CMAKEDIR})
get_target_property(USVS_LIBRARY_TYPE usvs_lib TYPE)
configure_package_config_file(cmake/usvsConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/usvsConfig.cmake
                              INSTALL_DESTINATION ${USVS_INSTALL_CMAKEDIR} PATH_VARS USVS_INSTALL_DATADIR)
# 0.x: a minor version may break the interface.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/usvsConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/usvsConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/usvsConfigVersion.cmake
        DESTINATION ${USVS_INSTALL_CMAKEDIR})
