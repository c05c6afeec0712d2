#include "usvs/DataPaths.h"

#include <cstdlib>
#include <system_error>

#include "usvs/Error.h"

namespace fs = std::filesystem;

namespace usvs {
namespace {

bool holdsConfig(const fs::path& dir) {
  std::error_code ec;
  return fs::is_directory(dir / "config", ec);
}

/** The running program's path from /proc/self/exe (Linux); empty when unreadable. */
fs::path runningExecutable() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : exe;
}

}  // namespace

fs::path resolveDataDir(const char* env_data_dir, const fs::path& executable, const fs::path& source_dir) {
  if (env_data_dir != nullptr && *env_data_dir != '\0') {
    if (!holdsConfig(env_data_dir))
      throw InputError(std::string("USVS_DATA_DIR=") + env_data_dir, "a usvs data folder holding config/");
    return fs::path(env_data_dir);
  }
  if (!executable.empty()) {
    const fs::path installed = executable.parent_path().parent_path() / "share" / "usvs";
    if (holdsConfig(installed)) return installed.lexically_normal();
  }
  if (holdsConfig(source_dir)) return source_dir;
  throw InputError(
      "the usvs data folder",
      "$USVS_DATA_DIR, <executable>/../share/usvs or the source tree " + source_dir.string() + " holding config/",
      "none found");
}

fs::path dataDir() { return resolveDataDir(std::getenv("USVS_DATA_DIR"), runningExecutable(), USVS_SOURCE_DIR); }

}  // namespace usvs
