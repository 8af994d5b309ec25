# pre-commit hooks: `pip install pre-commit && pre-commit install`, then every commit
# runs them on the staged files (`pre-commit run --all-files` runs them on everything).
# The ruff rules are those of pyproject.toml; rev is the ruff release in use when this
# was written (`ruff --version`: 0.17.7), to be bumped with it.
repos:
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.7
    hooks:
      - id: ruff-check
