#!/usr/bin/env bash
# The whole test suite: installs what is missing, checks format and lint (scripts/lint.sh),
# builds usvs (release preset), then runs the accuracy sweeps among the C++ unit tests (ctest,
# accuracy preset: they run the code of the others hundreds of times), the Python regression
# suite that drives the binary (pytest, which lists its 25 longest cases), the installed package
# (a consumer project built against `cmake --install`, and the installed usvs run outside the
# source tree), and every other unit test built with AddressSanitizer and
# UndefinedBehaviorSanitizer (sanitize preset, built beside the other stages). So each unit
# test runs once; `ctest --preset release` after scripts/build.sh runs them all in Release.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
# Each stage's start, in seconds since this script's (docs/development.md, where the CI's time goes).
stage() { echo "usvs: [${SECONDS} s] $*"; }
scripts/install_deps.sh
# The sanitizer build runs beside the other stages at the lowest priority, so that it takes only
# the cores they leave idle (lint, the tails of the builds and of the test runs); in a session
# of its own, so that an early exit stops the whole build. A new session is a new scheduling
# autogroup, whose own nice value is what the kernel weighs against the other sessions.
setsid -w nice -n 19 bash -c '{ echo 19 > /proc/self/autogroup; } 2> /dev/null || true
  cmake --preset sanitize && cmake --build --preset sanitize -j"$(nproc)"' > build-sanitize.log 2>&1 &
sanitize_build=$!
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"; kill -- -"$sanitize_build" 2> /dev/null || true' EXIT
status=0
stage lint
scripts/lint.sh || status=1
stage build
scripts/build.sh --build-preset accuracy
stage "ctest: the accuracy sweeps"
ctest --preset accuracy -j"$(nproc)" || status=1
stage pytest
.venv/bin/python -m pytest python_tests -q -p no:cacheprovider -n "$(nproc)" --dist worksteal --durations=25 || status=1

stage "the installed package (examples/consumer, installed usvs)"
prefix=$scratch/prefix
{
  cmake --install build --prefix "$prefix" &&
    cmake -S examples/consumer -B "$scratch/consumer" -DCMAKE_PREFIX_PATH="$prefix" &&
    cmake --build "$scratch/consumer" -j"$(nproc)"
} > build-install.log 2>&1 || { tail -50 build-install.log; exit 1; }
# From outside the source tree, so that the default config and the figures' Python tools must
# come from <prefix>/share/usvs; the volume is the one the tests cached.
volumes=volume.cache_dir=$root/build/test_volume_cache
(cd "$scratch" && "$scratch/consumer/usvs_consumer" && "$prefix/bin/usvs" --version &&
  "$prefix/bin/usvs" features --set "$volumes" > features.json &&
  "$root/.venv/bin/python" -c "import json, sys; json.load(open(sys.argv[1]))['s_true']" features.json &&
  USVS_PYTHON="$root/.venv/bin/python" "$prefix/bin/usvs" run --out run --set "$volumes" > /dev/null &&
  test -s run/figures/run.png &&
  PYTHONPATH="$prefix/share/usvs/python" "$root/.venv/bin/python" -c \
    "import sys; from usvs_tools.cli import binary; sys.exit(binary().samefile(sys.argv[1]) is False)" \
    "$prefix/bin/usvs") || status=1

stage "unit tests under AddressSanitizer and UndefinedBehaviorSanitizer: waiting for their build"
wait "$sanitize_build" || { tail -50 build-sanitize.log; exit 1; }
stage "unit tests under AddressSanitizer and UndefinedBehaviorSanitizer"
ctest --preset sanitize -j"$(nproc)" || status=1
stage done
exit $status
