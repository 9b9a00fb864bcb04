"""Every python block of docs/learning.md, run as written (in a scratch directory)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "learning.md"
SNIPPETS = re.findall(r"^```python\n(.*?)^```", DOC.read_text(), flags=re.M | re.S)


def test_the_snippets_are_found():
    assert len(SNIPPETS) >= 2
    assert any("env_options" in s for s in SNIPPETS)
    assert any("BaitballTask" in s for s in SNIPPETS)


@pytest.mark.slow
@pytest.mark.parametrize("i", range(len(SNIPPETS)))
def test_docs_snippet_runs_as_written(i, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scope: dict = {"__name__": "__docs__"}
    exec(compile(SNIPPETS[i], f"docs/learning.md, python block {i + 1}", "exec"), scope)
    if "env_options" in SNIPPETS[i]:
        assert not scope["env"].agents              # the episode was flown to its end
    if "BaitballTask" in SNIPPETS[i]:
        assert scope["exp"].total_frames == 4096
