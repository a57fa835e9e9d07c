# Every hook is local: pre-commit installs each tool from PyPI into its own environment (no hook
# repository is cloned). CI runs `pre-commit run --all-files` (.ci/run).
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        language: python
        additional_dependencies: ["ruff==0.17.7"]
        entry: ruff check --force-exclude
        types_or: [python, pyi]
        require_serial: true
      - id: ruff-format
        name: ruff format
        language: python
        additional_dependencies: ["ruff==0.17.7"]
        entry: ruff format --force-exclude --check
        types_or: [python, pyi]
        require_serial: true
      - id: clang-format
        name: clang-format
        language: python
        additional_dependencies: ["clang-format==19.1.4"]
        entry: clang-format --dry-run --Werror
        types_or: [c++, c]
      - id: cmake-format
        name: cmake-format
        language: python
        additional_dependencies: ["cmakelang==0.6.13", "pyyaml"]
        entry: cmake-format --check
        files: (CMakeLists\.txt|\.cmake|\.cmake\.in)$
      - id: codespell
        name: codespell
        language: python
        additional_dependencies: ["codespell==2.3.0"]
        entry: codespell
        types_or: [text]
        exclude: ^(tables/.*\.sptable|docs/figures/.*)$
      - id: check-added-large-files
        name: check for added large files (guards tables/)
        language: python
        additional_dependencies: ["pre-commit-hooks==5.0.0"]
        entry: check-added-large-files
        args: ["--maxkb=256"]
