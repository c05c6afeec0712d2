#pragma once
// The unit tests' scratch folders, one per test case (ctest runs the cases in parallel processes).
#include <cstdlib>
#include <filesystem>
#include <string>

namespace usvs::test {

/** An empty folder \p suite / \p name under USVS_TEST_DATA (tests/CMakeLists.txt), else under the
 *  system's temporary folder; emptied if it exists. */
inline std::filesystem::path scratch(const std::string& suite, const std::string& name) {
  const char* dir = std::getenv("USVS_TEST_DATA");
  const std::filesystem::path p =
      std::filesystem::path(dir ? dir : std::filesystem::temp_directory_path().string()) / suite / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

}  // namespace usvs::test
