#pragma once
/** \file DataPaths.h
 *  Where usvs finds its data files: the shipped configs and the Python tools that draw the
 *  figures of a run. The data folder is laid out as the source tree is, so that one rule
 *  serves a build tree and an installed tree:
 *
 *      <data>/config/<name>.yaml     (<prefix>/share/usvs/config when installed)
 *      <data>/python/usvs_tools/     (<prefix>/share/usvs/python/usvs_tools when installed)
 *
 *  The data folder is the first of these that applies:
 *   1. $USVS_DATA_DIR, when set and not empty (no fallback: a wrong value is an error);
 *   2. <folder of the running executable>/../share/usvs, when it holds config/: an installed
 *      `<prefix>/bin/usvs` reads `<prefix>/share/usvs`;
 *   3. the source tree the library was built from, when it still holds config/: `build/usvs`,
 *      the unit tests and the benchmarks of a checkout.
 *  A program of another project that links the installed library and lives outside
 *  `<prefix>/bin` sets USVS_DATA_DIR or passes its config paths explicitly (the CMake package
 *  gives the folder as `usvs_DATA_DIR`). */
#include <filesystem>

namespace usvs {

/** The data folder by rules 1-3 above, from the process's environment and executable.
 *  \throws InputError when USVS_DATA_DIR does not hold config/, or when no rule applies. */
std::filesystem::path dataDir();

/** dataDir()'s rule on explicit inputs, for tests: \p env_data_dir stands for
 *  $USVS_DATA_DIR (nullptr or "" when unset), \p executable for the running program's path
 *  (empty when unknown), \p source_dir for the source tree the library was built from. */
std::filesystem::path resolveDataDir(const char* env_data_dir, const std::filesystem::path& executable,
                                     const std::filesystem::path& source_dir);

}  // namespace usvs
