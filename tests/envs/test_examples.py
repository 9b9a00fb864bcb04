"""The example script, every python snippet of docs/envs.md (run as written) and the
throughput benchmark run (tiny settings, no timing asserted)."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import numpy as np
import pytest

from baitball.envs import parallel_env

ROOT = Path(__file__).resolve().parents[2]


def _load(rel: str):
    spec = importlib.util.spec_from_file_location(Path(rel).stem, ROOT / rel)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_example_plays_three_policies(capsys):
    ex = _load("examples/random_and_scripted.py")
    assert ex.main(["--side", "prey", "--seeds", "1", "--t-max", "3"]) == 0
    out = capsys.readouterr().out
    rows = [line.split()[0] for line in out.splitlines()[2:]]
    assert rows == ["random", "scripted", "paper"]


def test_scripted_pursuit_heads_for_the_nearest_prey():
    ex = _load("examples/random_and_scripted.py")
    env = parallel_env(learners="predator_0", sim__mode="point-mass")
    obs, _ = env.reset(seed=0)
    a = ex.scripted_action(env, "predator_0", obs["predator_0"])
    st = env.core.st
    N = env.cfg.prey.count
    x, xp = st.pos[0, :N], st.pos[0, N]
    nearest = x[np.argmin(np.hypot(*(x - xp).T))]
    expected = env.cfg.predators.v_max * (nearest - xp) / np.hypot(*(nearest - xp))
    np.testing.assert_allclose(a, expected, atol=1e-5)


def _doc_snippets(rel: str) -> list[str]:
    """The ```python blocks of a Markdown file, in order."""
    text = (ROOT / rel).read_text()
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.M | re.S)


ENVS_SNIPPETS = _doc_snippets("docs/envs.md")


def test_docs_snippets_are_found():
    assert len(ENVS_SNIPPETS) >= 2
    first = ENVS_SNIPPETS[0]
    assert "policy" in first and "while env.agents" in first


@pytest.mark.parametrize("i", range(len(ENVS_SNIPPETS)))
def test_docs_snippet_runs_as_written(i):
    scope: dict = {"__name__": "__docs__"}
    exec(compile(ENVS_SNIPPETS[i], f"docs/envs.md, python block {i + 1}", "exec"), scope)
    if i == 0:
        assert not scope["env"].agents              # the episode was played to its end


def test_benchmark_cases_run():
    bench = _load("benchmarks/env_throughput.py")
    agent_rate, step_rate = bench.baitball_parallel("point-mass", 0.05)
    assert agent_rate > 0 and step_rate > 0
    agent_rate, step_rate = bench.baitball_vector("point-mass", 2, 0.05)
    assert agent_rate > 0


def test_benchmark_mpe2_case_names_its_simple_tag():
    pytest.importorskip("mpe2")
    bench = _load("benchmarks/env_throughput.py")
    tag, note, broken = bench.mpe2_found()
    assert re.fullmatch(r"simple_tag_v\d+", tag) and note.endswith(f"mpe2.{tag}")
    assert not broken
    agent_rate, step_rate = bench.mpe2_simple_tag(2, 3, 0.05)
    assert agent_rate > 0 and step_rate > 0


def test_benchmark_tells_not_installed_from_no_simple_tag(monkeypatch):
    import baitball.bench as peers
    bench = _load("benchmarks/env_throughput.py")

    def absent():
        raise ModuleNotFoundError("MPE2 is not installed", name="mpe2")

    def without():
        raise peers.PeerScenarioMissing("mpe2 9.9.0 is installed but ships no simple_tag")

    monkeypatch.setattr(peers, "simple_tag_source", absent)
    assert bench.mpe2_found() == (None, "mpe2 not installed: pip install mpe2", False)
    monkeypatch.setattr(peers, "simple_tag_source", without)
    assert bench.mpe2_found() == (None, "mpe2 9.9.0 is installed but ships no simple_tag",
                                  True)
