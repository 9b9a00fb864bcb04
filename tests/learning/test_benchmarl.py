"""hunt, evade and duel as BenchMARL tasks (baitball.learning.benchmarl_tasks), run end
to end through BenchMARL's own Experiment API."""

from __future__ import annotations

import numpy as np
import pytest

from learnhelpers import SMALL

GROUPS = {"hunt": {"predators": 3}, "evade": {"prey": 6}, "duel": {"prey": 6, "predators": 3}}


def _experiment(algo, task, out, frames=512):
    from benchmarl.algorithms import IppoConfig, MappoConfig, MasacConfig
    from benchmarl.experiment import Experiment
    from benchmarl.models.mlp import MlpConfig

    from baitball.learning.benchmarl_tasks import BaitballTask, experiment_config

    algorithm = {"mappo": MappoConfig, "ippo": IppoConfig, "masac": MasacConfig}[algo]
    return Experiment(
        task=getattr(BaitballTask, task.upper()).get_task({"overrides": SMALL}),
        algorithm_config=algorithm.get_from_yaml(), model_config=MlpConfig.get_from_yaml(),
        critic_model_config=MlpConfig.get_from_yaml(), seed=0,
        config=experiment_config(out, frames=frames, episodes=4, steps_per_batch=64,
                                 on_policy_n_minibatch_iters=2,
                                 off_policy_n_optimizer_steps=4))


def _weights(experiment):
    return [p.detach().clone() for p in experiment.policy.parameters()]


@pytest.mark.slow
@pytest.mark.parametrize("algo, task", [("mappo", "hunt"), ("ippo", "evade"),
                                        ("masac", "duel"), ("mappo", "duel")])
def test_an_algorithm_learns_each_task_and_its_policy_flies(algo, task, tmp_path):
    from baitball.envs.core import build_config
    from baitball.learning.benchmarl_tasks import actor
    from baitball.learning.evaluate import Chain, run_episodes
    from baitball.learning.team import Pilot

    exp = _experiment(algo, task, tmp_path)
    assert {g: len(a) for g, a in exp.group_map.items()} == GROUPS[task]
    before = _weights(exp)
    exp.run()
    # every frame asked for was collected, and the update moved the policy
    assert exp.total_frames == 512
    assert any(not np.array_equal(a, b) for a, b in zip(before, _weights(exp)))
    # each team's policy flies in the engine's own loop, through the same Pilot as a
    # policy file: its actions are in [-1, 1] and the episode runs to its end
    cfg = build_config(None, SMALL)
    # the groups are named after the teams Pilot flies
    pilots = [Pilot(cfg, g, actor(exp, g), action="residual") for g in exp.group_map]
    acts = actor(exp, next(iter(exp.group_map)))(
        np.random.default_rng(0).normal(size=(2 * len(next(iter(exp.group_map.values()))),
                                              pilots[0].spec.dim)).astype(np.float32))
    assert acts.shape[1] == 2 and np.all(np.abs(acts) <= 1.0)
    ep = run_episodes(cfg, [3], pilots[0] if len(pilots) == 1 else Chain(pilots))[0]
    assert ep["t_end"] > 0 and ep["kills"] + ep["escapes"] + ep["survivors"] == 6


def test_task_specs_split_the_observation_from_the_mask_and_the_state(tmp_path):
    from baitball.learning.benchmarl_tasks import BaitballTask

    task = BaitballTask.DUEL.get_task({"overrides": SMALL})
    env = task.get_env_fun(2, True, 0, "cpu")()
    assert task.group_map(env) == env.group_map
    obs = task.observation_spec(env)
    assert set(obs.keys(True, True)) == {("prey", "observation"), ("predators", "observation")}
    assert set(task.state_spec(env).keys()) == {"state"}
    assert set(task.action_spec(env).keys(True, True)) == {("prey", "action"),
                                                           ("predators", "action")}
    # t_max 12 s at dt 0.1
    assert task.max_steps(env) == 120
    assert task.supports_continuous_actions() and not task.supports_discrete_actions()


def test_unknown_task_setting_is_refused():
    from baitball.learning.benchmarl_tasks import BaitballTask

    with pytest.raises(ValueError, match="seed: not a baitball task setting"):
        BaitballTask.HUNT.get_task({"seed": 1})


@pytest.mark.slow
def test_the_docs_table_is_the_scripts():
    # the paper's rows of docs/learning.md's BenchMARL table, made again by the script's
    # own functions on its seeds: the table is the script's output, not typed in
    import importlib.util
    from pathlib import Path

    from baitball.envs.core import build_config
    from baitball.learning.evaluate import run_episodes
    root = Path(__file__).resolve().parents[2]
    spec = importlib.util.spec_from_file_location("benchmarl_table",
                                                  root / "scripts" / "benchmarl_table.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    doc = (root / "docs" / "learning.md").read_text()
    section = doc[doc.index("## BenchMARL"):doc.index("## Throughput")]
    head = section[section.index("Held-out seeds"):].splitlines()[0]
    first, last = (int(s) for s in head.split()[2].rstrip(",").split("-"))
    assert first == script.FIRST_SEED
    eps = run_episodes(build_config(None, None), range(first, last + 1))
    rows = [line for line in section.splitlines() if line.startswith("| ")]
    for task in ("hunt", "evade", "duel"):
        assert script.row(task, "paper", "", "", eps) in rows, task
        assert {r.split(" | ")[1] for r in rows if r.startswith(f"| {task} |")} == {
            "paper", "MAPPO", "IPPO", "MASAC"}
