"""TeamBatch: entries, masks, episode ends, restarts and seeds, against hand-built
expectations and the engine's own runs."""

from __future__ import annotations

import numpy as np
import pytest

from baitball.envs.core import build_config, new_generator, next_episode_seed
from baitball.envs.observations import SELF, ObsSpec
from baitball.learning.tasks import STATS, TASKS, get_task
from baitball.envs.observations import obs_scale
from baitball.learning.team import Pilot, TeamBatch
from baitball.recorder import simulate

from learnhelpers import SMALL


def rollout(team, seed, steps, act=None):
    """Every TeamStep of ``steps`` steps from ``reset(seed)``."""
    out = [team.reset(seed)]
    for _ in range(steps):
        out.append(team.step(team.builtin_action() if act is None else act(team)))
    return out


def test_unknown_task_names_the_known_ones():
    with pytest.raises(ValueError, match="task: 'chase' is not one of hunt, evade, duel"):
        get_task("chase")
    assert set(TASKS) == {"hunt", "evade", "duel"}


@pytest.mark.parametrize("task, learners", [("hunt", 3), ("evade", 6), ("duel", 9)])
def test_grid_holds_each_learner_of_each_episode(task, learners):
    team = TeamBatch(task, 4, overrides=SMALL)
    obs = team.reset(0)
    assert obs.shape == (4, learners, ObsSpec().dim) and obs.dtype == np.float32
    assert team.alive.all()


def test_bad_episode_count_is_refused():
    with pytest.raises(ValueError, match="num_episodes: must be an integer >= 1, got 0"):
        TeamBatch("hunt", 0)


def test_observation_scale_is_the_arena_and_the_fastest_speed():
    cfg = build_config(None, SMALL)
    spec = ObsSpec()
    s = obs_scale(cfg, spec, np.array([True, False]))
    L, V = cfg.sim.arena, max(cfg.prey.v_max, cfg.predators.v_max)
    assert list(s[0, :len(SELF)]) == [L, L, 1, 1, V, V, 1, 1]
    lay = spec.layout()
    # prey estimates: food offset (m), school velocity (m/s), threat offset (m), flag
    assert list(s[0, lay["estimates"]]) == [L, L, V, V, L, L, 1]
    # predator estimates: centre offset, target offset (m), target velocity (m/s), flag
    assert list(s[1, lay["estimates"]]) == [L, L, L, L, V, V, 1]
    team = TeamBatch("evade", 2, overrides=SMALL)
    obs = team.reset(3)
    x = team.core.st.pos[:, :6]
    np.testing.assert_allclose(obs[..., 0:2], x / L, rtol=1e-6)


def test_masked_entries_show_zeros_earn_nothing_and_are_done_each_step():
    team = TeamBatch("evade", 3, overrides=SMALL)
    steps = rollout(team, 0, 125)
    seen_end = False
    ret = np.zeros((3, 6))
    for prev, r in zip(steps[:-1], steps[1:]):
        if isinstance(prev, np.ndarray):
            was = np.ones((3, 6), bool)
        else:
            was = prev.alive
        ret += r.reward
        gone = ~was
        assert (r.reward[gone] == 0).all() and r.done[gone].all()
        assert (r.obs[~r.alive] == 0).all()
        if r.ended.any():
            seen_end = True
            # the last observation of an ended entry is a real one
            assert (np.abs(r.final_obs[r.ended]).sum(axis=-1) > 0).all()
            np.testing.assert_allclose(r.episode_return[r.ended], ret[r.ended], atol=1e-9)
            ret[r.ended] = 0.0
    assert seen_end


def test_episodes_restart_on_the_next_step_with_seeds_from_the_generator():
    team = TeamBatch("hunt", 2, overrides={**SMALL, "sim.t_max": 3.0})
    team.reset(5)
    rng = new_generator(5)
    finished, restarted = [], None
    for _ in range(70):
        r = team.step(team.builtin_action())
        if restarted is not None:
            # the step after the end: new episodes, every entry done once, obs not zero
            assert r.done[restarted].all() and team.alive[restarted].all()
            assert (np.abs(r.obs[restarted]).sum(axis=-1) > 0).all()
            restarted = None
        if len(r.finished_rows):
            restarted = r.finished_rows
            finished += r.finished
    # t_max 3 s = 30 steps: 70 steps end each episode twice (both rows in step)
    seeds = [f["seed"] for f in finished]
    assert seeds[:2] == [5, 6]
    assert seeds[2:4] == [next_episode_seed(rng), next_episode_seed(rng)]
    assert all(set(STATS) <= set(f) for f in finished)
    assert all(f["t_end"] == pytest.approx(3.0) for f in finished)
    # nobody killed or escaped in 3 s: every prey in play to the end
    assert all(f["in_play"] == pytest.approx(3.0) for f in finished if f["kills"] + f["escapes"] == 0)


def test_same_seed_same_steps_bit_for_bit():
    def run():
        team = TeamBatch("duel", 2, overrides=SMALL)
        rng = np.random.default_rng(0)
        return rollout(team, 9, 60, act=lambda t: rng.uniform(-1, 1, (t.B, t.A, 2)))
    a, b = run(), run()
    assert np.array_equal(a[0], b[0])
    for x, y in zip(a[1:], b[1:]):
        assert np.array_equal(x.obs, y.obs) and np.array_equal(x.reward, y.reward)


def test_builtin_actions_play_the_engine_episode():
    """With the built-in actions, the kills and escapes of each finished episode are
    those of ``baitball run`` for its seed."""
    from baitball.learning.evaluate import episode_stats  # imports torch
    team = TeamBatch("evade", 3, overrides=SMALL)
    team.reset(0)
    got = {}
    while len(got) < 3:
        r = team.step(team.builtin_action())
        for f in r.finished:
            got.setdefault(f["seed"], f)
    cfg = build_config(None, SMALL)
    for run in simulate(cfg, [0, 1, 2], record=False):
        s = run.summary
        assert (got[run.seed]["kills"], got[run.seed]["escapes"]) == (s["killed"], s["escaped"])
        assert got[run.seed]["in_play"] == pytest.approx(episode_stats(s)["in_play"])


def test_hunt_over_when_no_prey_is_left_in_play():
    # the paper's pod takes every prey of seed 0 when its hunt is not cut short
    team = TeamBatch("hunt", 1, overrides={"predators.t_hunt": 1000.0})
    team.reset(0)
    for _ in range(3000):
        r = team.step(team.builtin_action())
        if len(r.finished_rows):
            break
    st = team.core.st
    assert r.ended.all() and not (st.alive & ~st.escaped).any()
    # the engine itself would run on: the pod has yet to fly home
    assert not st.done[0]


def test_pilot_holds_prey_still_in_point_mass():
    """A pilot commanding zero velocity leaves every prey in play where it is."""
    cfg = build_config(None, SMALL)
    from baitball.engine import advance, decide, init
    eng, st = init(cfg, [0])
    pilot = Pilot(cfg, "prey", lambda o: np.zeros((o.shape[0], 2)), action="absolute")
    for _ in range(20):
        dec = decide(eng, st)
        new = advance(eng, st, dec, pilot(st, dec))
        play = st.alive & ~st.escaped & new.alive
        np.testing.assert_array_equal(new.pos[:, :6][play], st.pos[:, :6][play])
        st = new
    assert not np.array_equal(st.pos[:, 6:], init(cfg, [0])[1].pos[:, 6:])


def test_zero_residual_actions_fly_the_paper_bit_for_bit():
    """``residual`` zeros are the built-in commands: every step's positions are those
    of ``baitball run`` for the same seed."""
    cfg = build_config(None, SMALL)
    tr = simulate(cfg, [7])[0].trajectory
    team = TeamBatch("duel", 1, overrides=SMALL)
    team.reset(7)
    for k in range(1, len(tr["t"])):
        team.step(np.zeros((1, 9, 2)))
        assert np.array_equal(team.core.st.pos[0, :6], tr["prey_pos"][k])
        assert np.array_equal(team.core.st.pos[0, 6:], tr["pred_pos"][k])


def test_absolute_and_residual_commands():
    team = TeamBatch("hunt", 1, overrides=SMALL, action="absolute")
    team.reset(0)
    a = np.array([[[0.5, -2.0], [0.0, 0.0], [1.0, 1.0]]])
    v_max = team.cfg.predators.v_max
    np.testing.assert_array_equal(team.velocity(a), np.array([[[0.5, -1.0], [0, 0], [1, 1]]]) * v_max)
    res = TeamBatch("hunt", 1, overrides=SMALL)
    res.reset(0)
    np.testing.assert_allclose(res.velocity(a), res.core.builtin() + team.velocity(a))
    with pytest.raises(ValueError, match="action: 'delta' is not one of residual, absolute"):
        TeamBatch("hunt", 1, action="delta")
