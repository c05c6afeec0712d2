// The data folder rule of DataPaths.h: USVS_DATA_DIR, then <exe>/../share/usvs, then the source tree.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "scratch.h"
#include "usvs/Config.h"
#include "usvs/DataPaths.h"
#include "usvs/Error.h"

using namespace usvs;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) { return test::scratch("data_paths", name); }

/** A prefix laid out as `cmake --install` lays it out: bin/usvs and share/usvs/config/. */
fs::path installedPrefix(const std::string& name) {
  const fs::path prefix = scratch(name);
  fs::create_directories(prefix / "bin");
  fs::create_directories(prefix / "share" / "usvs" / "config");
  return prefix;
}

}  // namespace

TEST(DataPaths, InstalledExecutableReadsItsPrefixShareFolder) {
  const fs::path prefix = installedPrefix("installed");
  EXPECT_EQ(resolveDataDir(nullptr, prefix / "bin" / "usvs", USVS_SOURCE_DIR), prefix / "share" / "usvs");
}

TEST(DataPaths, BuildTreeExecutableReadsTheSourceTree) {
  const fs::path build = scratch("build");
  EXPECT_EQ(resolveDataDir(nullptr, build / "usvs", USVS_SOURCE_DIR), fs::path(USVS_SOURCE_DIR));
  EXPECT_EQ(resolveDataDir("", fs::path(), USVS_SOURCE_DIR), fs::path(USVS_SOURCE_DIR));
}

TEST(DataPaths, EnvironmentVariableComesFirst) {
  const fs::path prefix = installedPrefix("env");
  const std::string data = (prefix / "share" / "usvs").string();
  EXPECT_EQ(resolveDataDir(data.c_str(), fs::path("/elsewhere/bin/usvs"), USVS_SOURCE_DIR), fs::path(data));
}

TEST(DataPaths, EnvironmentVariableWithoutConfigIsAnErrorNotAFallback) {
  const std::string empty = scratch("no_config").string();
  try {
    resolveDataDir(empty.c_str(), fs::path(), USVS_SOURCE_DIR);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("USVS_DATA_DIR=" + empty), std::string::npos) << e.what();
  }
}

TEST(DataPaths, NoDataFolderIsAnInputError) {
  const fs::path nowhere = scratch("nowhere");
  EXPECT_THROW(resolveDataDir(nullptr, nowhere / "bin" / "usvs", nowhere / "source"), InputError);
}

TEST(DataPaths, DefaultConfigOfTheTestsIsTheSourceTreeOne) {
  if (std::getenv("USVS_DATA_DIR")) GTEST_SKIP() << "USVS_DATA_DIR is set";
  EXPECT_EQ(fs::path(defaultConfigPath()), fs::path(USVS_SOURCE_DIR) / "config" / "egg_simulation.yaml");
}
