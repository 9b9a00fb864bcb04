"""One paper run for the whole session (the e2e viz tests reuse the same folder)."""

import numpy as np
import pytest

from baitball.viz.rundata import load_run


@pytest.fixture(scope="session")
def paper_dir(paper_run_dir):
    """``baitball run`` of the paper scenario, seed 0, with its figures (tests/conftest.py:
    one for the whole session)."""
    return paper_run_dir


@pytest.fixture(scope="session")
def paper(paper_dir):
    return load_run(paper_dir)


def tiny_trajectory():
    """6 frames, dt = 0.5; 3 prey, 2 predators; prey 0 killed at t = 1.5 by predator 1,
    prey 2 escapes at t = 2.0; predator states chosen by hand."""
    T, N, P = 6, 3, 2
    t = 0.5 * np.arange(T)
    alive = np.ones((T, N), bool)
    alive[3:, 0] = False
    esc = np.zeros((T, N), bool)
    esc[4:, 2] = True
    state = np.array([[0, 0], [0, 1], [1, 1], [3, 1], [0, 0], [4, 4]], dtype=np.int8)
    prey = np.zeros((T, N, 2))
    prey[:, :, 0] = np.arange(N) + 0.1 * t[:, None]
    pred = np.zeros((T, P, 2))
    pred[:, :, 1] = -3.0 + np.arange(P)
    return {
        "t": t, "prey_pos": prey, "prey_alive": alive, "prey_escaped": esc,
        "pred_pos": pred, "pred_state": state, "food": np.array([5.0, 5.0]),
        "arena": np.array(10.0), "kill_time": np.array([1.5, np.nan, np.nan]),
        "killer": np.array([1, -1, -1]), "escape_time": np.array([np.nan, np.nan, 2.0]),
        "prey_food_est": np.zeros((T, N, 2)), "pred_cog_est": np.zeros((T, P, 2)),
        "food_est_error": np.full(T, 0.5), "cog_est_error": np.full(T, 0.25),
        "prey_track_err": np.full((T, N), 0.1), "prey_head_err": np.full((T, N), 0.2),
        "pred_track_err": np.full((T, P), 0.3), "pred_head_err": np.full((T, P), 0.4),
    }


@pytest.fixture
def tiny():
    """A fresh hand-made trajectory (see :func:`tiny_trajectory`)."""
    return tiny_trajectory()
