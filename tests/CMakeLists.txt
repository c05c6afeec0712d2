find_package(GTest REQUIRED)
include(GoogleTest)
# Where the tests cache the B-mode volumes of the shipped configs (keyed by their
# parameters): the sanitizer build of scripts/test.sh points it at the Release build's, so
# that the volumes are not built again under the sanitizers.
set(USVS_TEST_VOLUMES "${CMAKE_BINARY_DIR}/test_volume_cache" CACHE PATH "volume cache of the unit tests")
# One executable per test file; each test case is a ctest test. USVS_SOURCE_DIR: the source
# tree's config/ (tests/scenes.h).
# The target usvs_unit_tests builds them all (the sanitize preset builds only it). They share
# one set of precompiled headers, the library's and GoogleTest's, built with the first of them.
file(GLOB USVS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_custom_target(usvs_unit_tests)
foreach(test_source ${USVS_TEST_SOURCES})
  get_filename_component(test_name ${test_source} NAME_WE)
  add_executable(${test_name} ${test_source})
  add_dependencies(usvs_unit_tests ${test_name})
  target_link_libraries(${test_name} PRIVATE usvs::usvs opencv_imgproc GTest::gtest GTest::gtest_main)
  target_compile_definitions(${test_name} PRIVATE USVS_TEST_VOLUMES="${USVS_TEST_VOLUMES}"
                                                  USVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(USVS_SANITIZE)
    # UndefinedBehaviorSanitizer checks the library's code, not the tests' own: it takes their
    # compile time to 1.6 times (docs/development.md). AddressSanitizer checks both.
    target_compile_options(${test_name} PRIVATE -fno-sanitize=undefined)
  endif()
  if(NOT DEFINED usvs_pch_owner)
    set(usvs_pch_owner ${test_name})
    target_precompile_headers(${test_name} PRIVATE ${USVS_PRECOMPILED_HEADERS} <gtest/gtest.h> <random>)
  else()
    target_precompile_headers(${test_name} REUSE_FROM ${usvs_pch_owner})
  endif()
  gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT
                                                                    "USVS_TEST_DATA=${CMAKE_CURRENT_BINARY_DIR}")
endforeach()
# The independent decoder and encoder of the PNG and video tests.
target_link_libraries(test_mjpeg_avi PRIVATE PkgConfig::TURBOJPEG)
target_link_libraries(test_png_file PRIVATE ZLIB::ZLIB)
