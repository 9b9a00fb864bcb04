"""examples/train_ppo_sb3.py is the recipe under ``baitball train``: the task's actions
and PPO settings, run as written (docs/learning.md)."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from baitball.learning.policy import Policy
from baitball.learning.tasks import get_task

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "train_ppo_sb3.py"


def _example():
    spec = importlib.util.spec_from_file_location("train_ppo_sb3", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("task", ["evade", "duel"])
def test_the_example_trains_with_the_tasks_actions_and_settings(task, tmp_path, capsys):
    out = tmp_path / f"{task}.pt"
    assert _example().main(["--task", task, "--steps", "2048", "--episodes", "1",
                            "--out", str(out)]) == 0
    policy = Policy.load(out)
    assert policy.meta["action"] == get_task(task).action
    assert "learned: kills" in capsys.readouterr().out


@pytest.mark.slow
def test_the_cem_example_writes_a_pod_with_decisions(tmp_path, capsys):
    from baitball.learning.decisions import space

    spec = importlib.util.spec_from_file_location("search_pod_cem",
                                                  EXAMPLE.with_name("search_pod_cem.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "hunt.pt"
    assert mod.main(["--steps", "1", "--train-episodes", "2", "--episodes", "1",
                     "--out", str(out)]) == 0
    policy = Policy.load(out)
    assert policy.meta["algo"] == "cem" and set(policy.decisions) == set(space("predators"))
    assert "learned: kills" in capsys.readouterr().out
