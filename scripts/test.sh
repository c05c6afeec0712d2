#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, then runs the C++ unit tests
# (ctest), the Python regression suite that drives the binary (pytest), and the unit
# tests again built with AddressSanitizer and UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
status=0
(cd build && ctest --output-on-failure -j"$(nproc)") || status=1
.venv/bin/python -m pytest python_tests -q -p no:cacheprovider -n "$(nproc)" --dist load || status=1

echo "usvs: unit tests under AddressSanitizer and UndefinedBehaviorSanitizer"
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DUSVS_SANITIZE=ON \
  -DUSVS_TEST_VOLUMES="$PWD/build/test_volume_cache" > build-sanitize.log 2>&1 &&
  cmake --build build-sanitize -j"$(nproc)" >> build-sanitize.log 2>&1 || { tail -50 build-sanitize.log; exit 1; }
(cd build-sanitize && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
  ctest --output-on-failure -j"$(nproc)") || status=1
exit $status
