#!/usr/bin/env bash
# Configures and builds usvs (Release, with its unit tests) in build/: the release preset of
# CMakePresets.json. Extra arguments go to the configure step (e.g. -DUSVS_BUILD_TESTS=OFF).
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset release "$@" > build.log 2>&1 || { cat build.log; exit 1; }
cmake --build --preset release -j"$(nproc)" >> build.log 2>&1 || { tail -50 build.log; exit 1; }
echo "usvs: built build/usvs"
