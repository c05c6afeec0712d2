#!/usr/bin/env bash
# From a fresh Debian 12 machine, as root: installs the dependencies, builds usvs and runs
# the main job on the default config (the paper's egg simulation).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
out=out/egg_simulation
mkdir -p "$out"
build/usvs slice config/egg_simulation.yaml --out "$out/desired.png"
build/usvs slice config/egg_simulation.yaml --pose initial --out "$out/initial.png"
echo "usvs: B-scans at the desired and initial poses in $out/"
