"""The degenerate schools (learning.baselines) on hand-built states, and against the
paper's school on the figures of merit (docs/learning.md, "Figures of merit")."""

from __future__ import annotations

import numpy as np
import pytest

from baitball.config import load_config
from baitball.engine import init
from baitball.learning.baselines import KINDS, Degenerate, nearest_edge
from baitball.learning.evaluate import episode_stats
from baitball.learning.tasks import get_task
from baitball.recorder import simulate

CFG = load_config("paper")
A, V = CFG.sim.arena, CFG.prey.v_max


def test_nearest_edge_is_the_coordinate_nearest_its_edge():
    x = np.array([[9.0, 1.0], [-2.0, -9.5], [-7.0, 6.0], [0.0, 0.0]])
    normal, gap = nearest_edge(x, A)
    assert normal.tolist() == [[1, 0], [0, -1], [-1, 0], [1, 0]]
    assert gap.tolist() == [1.0, 0.5, 3.0, 10.0]


def test_leave_flies_out_at_v_max_hold_hovers_edge_goes_to_its_hover_point():
    x = np.array([[9.0, 1.0], [-2.0, -3.0]])
    assert Degenerate(CFG, "leave").velocity(x).tolist() == [[V, 0.0], [0.0, -V]]
    assert Degenerate(CFG, "hold").velocity(x).tolist() == [[0.0, 0.0], [0.0, 0.0]]
    edge = Degenerate(CFG, "edge", margin=0.5, gain=1.0).velocity(x)
    # 0.5 m to its hover point (9.5, 1): gain 1/s; 6.5 m to (-2, -9.5): held to v_max
    np.testing.assert_allclose(edge, [[0.5, 0.0], [0.0, -V]])
    at = Degenerate(CFG, "edge").velocity(np.array([[9.5, 0.0]]))
    np.testing.assert_allclose(at, [[0.0, 0.0]], atol=1e-12)


def test_the_pilot_flies_only_the_prey_in_play():
    cfg = load_config("paper", overrides=["prey.count=3", "predators.count=2"])
    _, st = init(cfg, [0])
    st.alive[0, 1] = False
    st.escaped[0, 2] = True
    act = Degenerate(cfg, "leave")(st, None)
    assert act.mask[0].tolist() == [True, False, False, False, False]
    np.testing.assert_allclose(np.linalg.norm(act.velocity[0, 0]), cfg.prey.v_max)


def test_an_unknown_kind_is_refused_by_name():
    with pytest.raises(ValueError, match="kind: 'flee' is not one of leave, hold, edge"):
        Degenerate(CFG, "flee")


def mean_row(episodes):
    return {k: np.mean([e[k] for e in episodes]) for k in episodes[0]}


@pytest.mark.slow
def test_every_degenerate_school_scores_below_the_papers_on_the_figures_of_merit():
    # seeds 0-9, point-mass: the paper's school 344 prey-seconds at the food a run (158
    # at least) and 1.9 prey at it at the end; each degenerate school none of either
    cfg = load_config("paper", overrides=["sim.mode=point-mass"])
    seeds = list(range(5))
    evade = get_task("evade")
    paper = [episode_stats(r.summary) for r in simulate(cfg, seeds, record=False)]
    assert all(e["food_time"] > 0 for e in paper)
    for kind in KINDS:
        runs = simulate(cfg, seeds, record=False, pilot=Degenerate(cfg, kind))
        got = [episode_stats(r.summary) for r in runs]
        for merit in ("food_time", "at_food", "fed"):
            assert np.mean([e[merit] for e in got]) < np.mean([e[merit] for e in paper]), \
                (kind, merit)
        # and on the score that chooses the school's checkpoint (its reward's return)
        assert evade.score(mean_row(got)) < evade.score(mean_row(paper)), kind
