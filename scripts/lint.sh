#!/usr/bin/env bash
# Checks format and lint without changing any file, with the pinned tools of
# python/requirements-dev.txt in .venv (scripts/install_deps.sh installs them):
#   clang-format  every git-tracked *.cpp and *.h against .clang-format
#   ruff check    python/, bench/, python_tests/ (rules in pyproject.toml)
#   ruff format   the same files against pyproject.toml's format
#   mypy          the same files (settings in pyproject.toml)
#   cmake-format  every git-tracked CMakeLists.txt and cmake/*.cmake* against .cmake-format.yaml
# Runs every check, prints what each one found, exits 1 if any found something.
# To apply the formats instead: .venv/bin/pre-commit run --all-files
set -uo pipefail
cd "$(dirname "$0")/.."

bin=.venv/bin
for tool in clang-format ruff mypy cmake-format; do
  if [ ! -x "$bin/$tool" ]; then
    echo "lint: $bin/$tool is missing: run scripts/install_deps.sh" >&2
    exit 2
  fi
done

failed=()
check() {  # check NAME COMMAND...: runs the command, records NAME when it fails
  local name=$1
  shift
  echo "lint: $name"
  "$@" </dev/null || failed+=("$name")
}

cmake_format_check() {  # the diff cmake-format would make to each file given
  local status=0 f
  for f in "$@"; do
    if ! "$bin/cmake-format" --check "$f" 2>/dev/null; then
      "$bin/cmake-format" "$f" | diff -u --label "$f" --label "$f (cmake-format)" "$f" - || true
      status=1
    fi
  done
  return $status
}

mapfile -d '' cxx < <(git ls-files -z -- '*.cpp' '*.h')
mapfile -d '' cmake < <(git ls-files -z -- 'CMakeLists.txt' '**/CMakeLists.txt' 'cmake/*.cmake*')

check clang-format "$bin/clang-format" --dry-run --Werror "${cxx[@]}"
check "ruff check" "$bin/ruff" check --no-fix
check "ruff format" "$bin/ruff" format --diff
check mypy "$bin/mypy"
check cmake-format cmake_format_check "${cmake[@]}"

if [ ${#failed[@]} -gt 0 ]; then
  echo "lint: FAILED: ${failed[*]}" >&2
  exit 1
fi
echo "lint: all checks passed"
