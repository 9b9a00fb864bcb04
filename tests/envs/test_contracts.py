"""The environments by the Gymnasium and PettingZoo contracts: no step after the end,
actions of real numbers only, strict reward weights, render modes as their metadata says,
bounded observation sizes."""

from __future__ import annotations

import numpy as np
import pytest

from baitball.envs.gym_env import HuntEnv
from baitball.envs.parallel import HuntParallelEnv
from baitball.envs.rewards import RewardWeights
from baitball.envs.vector_env import HuntVectorEnv
from envhelpers import SMALL

# 1.2 s: the episode truncates at t_max after 12 steps of the built-in behaviour
SHORT = {**SMALL, "sim.t_max": 1.2}


def _env(**kw):
    return HuntEnv(SHORT, **kw)


def test_a_step_after_truncation_is_refused_until_reset():
    env = _env()
    obs, info = env.reset(seed=1)
    ends = []
    for _ in range(100):
        obs, r, term, trunc, info = env.step(info["builtin_action"])
        if term or trunc:
            ends.append((term, trunc))
            break
    assert ends == [(False, True)]  # the episode ran to t_max: truncated, not terminated
    with pytest.raises(RuntimeError, match="reset"):
        env.step(info["builtin_action"])
    obs, info = env.reset(seed=1)  # and a reset starts again
    obs, r, term, trunc, info = env.step(info["builtin_action"])
    assert not term and not trunc


def test_a_step_after_termination_is_refused_too():
    # one predator against one prey next to it: the kill ends the episode
    env = HuntEnv({**SHORT, "sim.t_max": 200.0}, learners="prey")
    obs, info = env.reset(seed=0)
    for _ in range(5000):
        obs, r, term, trunc, info = env.step(info["builtin_velocity"])
        if term or trunc:
            break
    assert term or trunc
    with pytest.raises(RuntimeError, match="ended"):
        env.step(info["builtin_velocity"])


@pytest.mark.parametrize("action, word", [
    (np.array([0.1 + 0.5j, 0.2]), "complex"),
    ([0.1j, 0.0], "complex"),
    (np.array(["0.1", "0.2"]), "strings"),
    (np.array([True, False]), "booleans"),
    (np.array([0.1, 0.2], dtype=object), "objects"),
    ([object(), object()], "objects"),
])
def test_actions_of_no_real_number_are_refused(action, word):
    env = _env(learners="predator_0")
    env.reset(seed=0)
    with pytest.raises(TypeError, match=word):
        env.step(action)
    par = HuntParallelEnv(SHORT)
    par.reset(seed=0)
    with pytest.raises(TypeError, match=word):
        par.step({par.agents[0]: action})
    vec = HuntVectorEnv(2, SHORT, learners="predator_0")
    vec.reset(seed=0)
    with pytest.raises(TypeError, match=word):
        vec.step(np.stack([np.asarray(action)] * 2))


def test_real_actions_of_any_real_dtype_still_step():
    env = _env(learners="predator_0")
    env.reset(seed=0)
    for a in (np.array([0, 0], dtype=np.int32), np.array([0.1, 0.0], dtype=np.float32), [0, 0]):
        env.step(a)


@pytest.mark.parametrize("value", ["1", True, np.bool_(True), None, [1.0], b"1"])
def test_reward_weights_are_numbers_only(value):
    with pytest.raises(TypeError, match="rewards.capture"):
        RewardWeights.from_mapping({"capture": value})
    with pytest.raises(TypeError, match="rewards.capture"):
        _env(rewards={"capture": value})


@pytest.mark.parametrize("weights", [[1], [("capture", 1)], "capture", 1.0])
def test_reward_weights_are_a_mapping_only(weights):
    with pytest.raises(TypeError, match="rewards: must be a mapping"):
        RewardWeights.from_mapping(weights)


def test_reward_weights_that_are_numbers_are_taken():
    w = RewardWeights.from_mapping({"capture": 2, "death": np.float32(-0.5)})
    assert w.capture == 2.0 and w.death == -0.5
    with pytest.raises(ValueError, match="finite"):
        RewardWeights.from_mapping({"capture": float("inf")})
    with pytest.raises(ValueError, match="finite"):
        RewardWeights.from_mapping({"capture": 10 ** 400})


@pytest.mark.parametrize("cls", [HuntEnv, HuntParallelEnv])
def test_render_modes_are_what_the_metadata_lists(cls):
    assert cls.metadata["render_modes"] == ["human", "rgb_array"]
    for mode in ("ansi", "rgb_array_list", ""):
        with pytest.raises(ValueError, match="render_mode"):
            cls(SHORT, render_mode=mode)
    env = cls(SHORT, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8 and frame.ndim == 3
    env.close()
    quiet = cls(SHORT)
    quiet.reset(seed=0)
    assert quiet.render() is None


def test_the_vector_env_renders_as_the_others():
    assert HuntVectorEnv.metadata["render_modes"] == ["human", "rgb_array"]
    with pytest.raises(ValueError, match="render_mode"):
        HuntVectorEnv(2, SHORT, render_mode="ansi")


@pytest.mark.parametrize("make", [
    lambda mode: HuntEnv(SHORT, render_mode=mode),
    lambda mode: HuntParallelEnv(SHORT, render_mode=mode),
    lambda mode: HuntVectorEnv(2, SHORT, render_mode=mode)])
def test_human_rendering_shows_the_rgb_frame_in_a_window(make, monkeypatch):
    # a real pygame window on SDL's display-less video driver: after each reset and
    # step the window holds the frame render_mode="rgb_array" gives for that state
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    import pygame

    env, twin = make("human"), make("rgb_array")
    for e in (env, twin):
        e.reset(seed=3)
    for _ in range(3):
        shown = pygame.surfarray.array3d(pygame.display.get_surface()).swapaxes(0, 1)
        frame = twin.render()
        frame = frame[0] if isinstance(frame, tuple) else frame
        assert np.array_equal(shown, frame)
        assert env.render() is None
        for e in (env, twin):  # the same actions: the built-in ones, or standing still
            e.step({} if isinstance(e, HuntParallelEnv) else np.zeros(e.action_space.shape))
    env.close()
    assert not pygame.display.get_init()


@pytest.mark.parametrize("kw, word", [
    ({"k_prey": 10 ** 9}, "k_prey"), ({"k_predators": 2048}, "k_predators"),
    ({"k_obstacles": 10 ** 6}, "k_obstacles"), ({"k_prey": True}, "k_prey"),
    ({"obs_radius": True}, "obs_radius"), ({"obs_radius": 1e300}, "obs_radius"),
    ({"obs_radius": "5"}, "obs_radius"),
])
def test_observation_sizes_are_bounded(kw, word):
    with pytest.raises(ValueError, match=word):
        _env(**kw)


def test_a_batch_too_large_for_memory_is_refused_before_it_is_allocated():
    import resource
    from baitball.envs.core import MAX_BATCH_BYTES
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    with pytest.raises(ValueError, match=r"^num_envs: 1,000,000 episodes .* GiB, more than "
                                         rf"{MAX_BATCH_BYTES >> 30} GiB at once: run fewer$"):
        HuntVectorEnv(10 ** 6, SMALL)
    grown_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    assert grown_mb < 100  # refused from an estimate, not by trying
    envs = HuntVectorEnv(64, SMALL)  # a batch that fits still runs
    obs, _ = envs.reset(seed=0)
    assert obs.shape[0] == 64
