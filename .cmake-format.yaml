# cmake-format (cmakelang, PyPI) settings; run by pre-commit.
format:
  line_width: 100
  tab_size: 2
  max_subgroups_hwrap: 3
  max_pargs_hwrap: 8
  dangle_parens: false
markup:
  enable_markup: false
