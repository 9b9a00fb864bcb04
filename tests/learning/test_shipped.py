"""The policies shipped with the package, and the results table of docs/learning.md
they must reproduce."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from baitball.config import load_config

# torch (through baitball.learning.policy) is imported inside the tests, so collecting
# the suite does not load it

DOC = Path(__file__).resolve().parents[2] / "docs" / "learning.md"
STATS = ("kills", "escapes", "survivors", "at_food", "food_time", "kill_rate", "t_end")


def doc_rows() -> dict:
    """{(task, policy): [cells]} of the results table."""
    rows = {}
    for line in DOC.read_text().splitlines():
        m = re.match(r"\| (hunt|evade|duel) \| (learned|paper|random) \| (.*) \|$", line)
        if m:
            rows[m.group(1), m.group(2)] = [c.strip() for c in m.group(3).split("|")]
    return rows


def test_every_task_ships_a_small_policy_with_its_curve():
    from baitball.learning.policy import SHIPPED, Policy, shipped
    assert set(shipped()) == {"hunt", "evade", "duel"}
    for name, path in shipped().items():
        p = Policy.load(name)
        assert p.meta["task"] == name and path.stat().st_size < 1_000_000
        assert (SHIPPED / f"{name}.curve.csv").is_file()
        assert (SHIPPED / f"{name}.train.json").is_file()


def test_the_table_has_a_row_per_task_and_policy():
    rows = doc_rows()
    assert set(rows) == {(t, p) for t in ("hunt", "evade", "duel")
                         for p in ("learned", "paper", "random")}


@pytest.mark.slow
@pytest.mark.parametrize("task", ["hunt", "evade", "duel"])
def test_the_learned_rows_are_the_shipped_policies(task):
    """``python scripts/learning.py`` wrote the table: the learned row again, on the
    100 held-out seeds.

    Each mean falls inside the table's 95% interval (to its rounding). Not digit for
    digit: the network's arithmetic follows the CPU (its vector kernels), and a last-bit
    difference in an action parts an episode; on another machine the hunt's means moved
    by 0.06 kills and 0.6 s, within their intervals.
    """
    from baitball.learning.evaluate import evaluate
    from baitball.learning.policy import Policy
    rep = evaluate(load_config("paper"), Policy.load(task), episodes=100, which=("learned",))
    res = rep["results"]["learned"]
    for stat, cell in zip(STATS, doc_rows()[task, "learned"]):
        m = re.match(r"(\S+) \[(\S+), (\S+)\]$", cell)
        digits = len(m.group(1).partition(".")[2])  # "221" has none
        lo, hi = float(m.group(2)), float(m.group(3))
        slack = 0.5 * 10.0 ** -digits
        assert lo - slack <= res[stat]["mean"] <= hi + slack, (stat, res[stat], cell)


def test_each_shipped_policy_was_trained_by_its_tasks_recipe():
    # one recipe per task: what `baitball train TASK` runs by default is what made the
    # shipped policy (its train.json), so the documented command reproduces it
    import json
    from baitball.learning.cem import CEM_DEFAULTS
    from baitball.learning.policy import SHIPPED
    from baitball.learning.tasks import TASKS
    from baitball.learning.train import PPO_DEFAULTS
    for name, task in TASKS.items():
        made = json.loads((SHIPPED / f"{name}.train.json").read_text())
        assert {k: made[k] for k in task.recipe} == task.recipe, name
        assert made["seed"] == 0 and made["episodes"] == 32
        # and the learner's settings by default
        algo = task.recipe.get("algo", "ppo")
        want = CEM_DEFAULTS if algo == "cem" else {**PPO_DEFAULTS, **task.ppo}
        assert made[algo] == {k: list(v) if isinstance(v, tuple) else v
                              for k, v in want.items()}, name

