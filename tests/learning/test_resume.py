"""``train(resume=True)``: a training stopped (or finished) goes on from its checkpoint."""

from __future__ import annotations

import csv
import json
import shutil

import pytest

from learnhelpers import SMALL

KW = {"episodes": 2, "eval_episodes": 2, "overrides": SMALL, "n_steps": 64}


def _curve(d):
    with open(d / "curve.csv") as f:
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]


def _stop_after(n):
    calls = []

    def progress(fraction):
        calls.append(fraction)
        if len(calls) == n:
            raise KeyboardInterrupt

    return progress


@pytest.mark.slow
def test_an_interrupted_training_keeps_its_checkpoint_and_resumes(tmp_path):
    from baitball.learning.train import train

    d = tmp_path / "t"
    # 6 prey x 2 episodes x 64 steps: a rollout is 768 steps, an evaluation each
    with pytest.raises(KeyboardInterrupt, match="interrupted at 1,536 steps"):
        train("evade", d, steps=4608, eval_every=768, progress=_stop_after(2), **KW)
    meta = json.loads((d / "train.json").read_text())
    assert meta["interrupted"] == 1536
    assert [int(r["steps"]) for r in _curve(d)] == [768, 1536]
    first = _curve(d)
    copy = tmp_path / "copy"
    shutil.copytree(d, copy)
    train("evade", d, steps=4608, resume=True)
    rows = _curve(d)
    # the curve goes on where it stopped, at the training's own schedule and settings
    assert rows[:2] == first and [int(r["steps"]) for r in rows] == [768, 1536, 2304,
                                                                        3072, 3840, 4608]
    meta = json.loads((d / "train.json").read_text())
    assert meta["resumed"] == [1536] and meta["eval_every"] == 768 and "interrupted" not in meta
    # the same resume twice: the same curve
    train("evade", copy, steps=4608, resume=True)
    assert _curve(copy) == rows
    assert (copy / "policy.pt").read_bytes() == (d / "policy.pt").read_bytes()


def test_resume_needs_a_training_to_continue(tmp_path):
    from baitball.learning.train import train

    with pytest.raises(ValueError, match="resume: .* holds no training to resume "
                                         r"\(train.json missing\)"):
        train("evade", tmp_path / "none", steps=100, resume=True)


@pytest.mark.slow
def test_resume_refuses_another_task_and_fewer_steps(tmp_path):
    from baitball.learning.train import train

    d = tmp_path / "t"
    train("evade", d, steps=768, eval_every=768, **KW)
    with pytest.raises(ValueError, match="resume: .* trained 'evade', not 'hunt'"):
        train("hunt", d, steps=4000, resume=True)
    with pytest.raises(ValueError, match="steps: 768 in all is no more than the 768"):
        train("evade", d, steps=768, resume=True)
