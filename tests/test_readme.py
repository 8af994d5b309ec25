"""README.md stays true: its Python examples run, and CI runs its test command."""

import re

import pytest
from conftest import ROOT

README = (ROOT / "README.md").read_text(encoding="utf-8")


@pytest.mark.slow
def test_readme_python_examples_run():
    blocks = re.findall(r"```python\n(.*?)```", README, flags=re.S)
    assert len(blocks) >= 2
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})


def test_ci_runs_the_readme_test_command():
    # .ci/run extracts the block after <!-- test-command -->; it must exist and run pytest.
    match = re.search(r"<!-- test-command -->\s*```bash\n(.*?)```", README, flags=re.S)
    assert match and "pytest" in match.group(1)
    assert "<!-- test-command -->" in (ROOT / ".ci" / "run").read_text(encoding="utf-8")
