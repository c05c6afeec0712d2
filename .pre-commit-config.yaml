# pre-commit hooks of usvs: the pinned tools of python/requirements-dev.txt from .venv (installed by
# scripts/install_deps.sh), no hook fetched from a git host. Set up once: .venv/bin/pre-commit install.
# Applies the formats and the safe lint fixes; scripts/lint.sh runs the same tools as checks only.
repos:
  - repo: local
    hooks:
      - id: clang-format
        name: clang-format (C++, .clang-format)
        entry: .venv/bin/clang-format -i
        language: system
        files: \.(cpp|h)$
      - id: ruff-check
        name: ruff check --fix (pyproject.toml)
        entry: .venv/bin/ruff check --fix --force-exclude
        language: system
        types: [python]
        files: ^(python|bench|python_tests)/
      - id: ruff-format
        name: ruff format (pyproject.toml)
        entry: .venv/bin/ruff format --force-exclude
        language: system
        types: [python]
        files: ^(python|bench|python_tests)/
      - id: mypy
        name: mypy (pyproject.toml's files)
        entry: .venv/bin/mypy
        language: system
        types: [python]
        files: ^(python|bench|python_tests)/
        pass_filenames: false
        require_serial: true
      - id: cmake-format
        name: cmake-format (.cmake-format.yaml)
        entry: .venv/bin/cmake-format -i
        language: system
        files: (^|/)CMakeLists\.txt$|^cmake/.*\.cmake
