#!/usr/bin/env bash
# Installs what usvs needs on Debian 12 (as root): the C++ toolchain and libraries from
# Debian, and a Python virtual environment (.venv) with the pinned packages of
# python/requirements.txt (tests, sweeps, figures) and python/requirements-dev.txt (format,
# lint, type check, pre-commit) plus the project's own Python package (pyproject.toml).
# Idempotent: skips what is already there.
set -euo pipefail
cd "$(dirname "$0")/.."

# libgdcm-tools: GDCM's CMake package checks that its programs are installed.
DEBIAN_PACKAGES=(build-essential cmake pkg-config libvisp-dev libopencv-dev libeigen3-dev libyaml-cpp-dev
  libgtest-dev libcli11-dev nlohmann-json3-dev zlib1g-dev libgdcm-dev libgdcm-tools libinsighttoolkit5-dev
  libopenigtlink-dev libspng-dev libturbojpeg0-dev python3-venv python3-dev)

missing=()
for p in "${DEBIAN_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "usvs: installing Debian packages: ${missing[*]}"
  apt-get update
  DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
fi

if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
# Each requirements file is installed again only when it differs from the copy (stamp) kept
# in .venv after its last install.
for req in python/requirements.txt python/requirements-dev.txt; do
  stamp=.venv/.usvs-$(basename "$req" .txt)
  if ! cmp -s "$req" "$stamp" 2>/dev/null; then
    .venv/bin/pip install --quiet --disable-pip-version-check -r "$req"
    cp "$req" "$stamp"
  fi
done
.venv/bin/pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
