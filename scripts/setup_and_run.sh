#!/usr/bin/env bash
# From a fresh Debian 12 machine, as root: installs the dependencies, builds usvs and runs
# the main job on the default config (the paper's egg simulation).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
out=out/egg_simulation
build/usvs run config/egg_simulation.yaml --out "$out" || status=$?
echo "usvs: figures in $out/figures/ (run.png first), log in $out/log.csv, summary in $out/summary.json"
exit "${status:-0}"
