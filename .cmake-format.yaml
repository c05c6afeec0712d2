# The CMake style of usvs, for cmake-format of cmakelang 0.6.13 (python/requirements-dev.txt):
# 120 columns and 2-space indents as the C++ (.clang-format), commands in lower case.
# Applied by pre-commit, checked by scripts/lint.sh.
format:
  line_width: 120
  tab_size: 2
  # Keep short calls on one line, as they were written; long ones wrap one argument group per line.
  max_subgroups_hwrap: 3
  max_pargs_hwrap: 10
  dangle_parens: false
  command_case: canonical
  keyword_case: upper
markup:
  enable_markup: false
