#!/usr/bin/env bash
# Configures and builds usvs (Release, with its unit tests) in build/: the release preset of
# CMakePresets.json. --build-preset NAME builds that build preset's targets instead (accuracy:
# usvs and the accuracy tests, for scripts/test.sh). Extra arguments go to the configure step
# (e.g. -DUSVS_BUILD_TESTS=OFF).
set -euo pipefail
cd "$(dirname "$0")/.."
build_preset=release
if [ "${1:-}" = --build-preset ]; then
  build_preset=$2
  shift 2
fi
cmake --preset release "$@" > build.log 2>&1 || { cat build.log; exit 1; }
cmake --build --preset "$build_preset" -j"$(nproc)" >> build.log 2>&1 || { tail -50 build.log; exit 1; }
echo "usvs: built build/usvs"
