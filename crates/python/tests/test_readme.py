"""The Python blocks of README.md ("From Python") and crates/python/README.md run as written."""

import re

import pytest

from conftest import ROOT


def python_blocks(path, section=None):
    text = path.read_text(encoding="utf-8")
    if section is not None:
        text = text.split(section, 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", text, re.S)


@pytest.mark.parametrize(
    "path, section",
    [(ROOT / "README.md", "### From Python"), (ROOT / "crates" / "python" / "README.md", None)],
    ids=["README.md", "crates/python/README.md"],
)
def test_readme_python_runs_as_written(path, section):
    pytest.importorskip("pandas")
    blocks = python_blocks(path, section)
    assert blocks, f"no python block in {path}"
    for code in blocks:
        exec(compile(code, str(path), "exec"), {})
