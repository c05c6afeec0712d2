#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, then runs the C++ unit tests
# (ctest) and the Python regression suite that drives the binary (pytest).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
status=0
(cd build && ctest --output-on-failure -j"$(nproc)") || status=1
.venv/bin/python -m pytest python_tests -q -p no:cacheprovider || status=1
exit $status
