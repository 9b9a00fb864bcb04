"""``baitball train``: learn a task's policy, with logs, evaluations and checkpoints.

:func:`train` learns with PPO through one of two interfaces on the same
:class:`~.team.TeamBatch`: stable-baselines3 (:mod:`.sb3`, the default) or TorchRL
(:mod:`.torchrl_ppo`). The training is a transaction: it is written into a staging
directory beside the output directory, which replaces it whole at the end
(:func:`baitball.storage.staged_dir`, with the marker of ``train``); a training killed
at any moment leaves the previous one whole. The output directory holds:

==================  ================================================================
``config.yaml``     the resolved configuration of the training episodes
``train.json``      the task, interface, algorithm, seed, steps and hyperparameters
``policy.pt``       the latest checkpoint (:class:`~.policy.Policy`), replaced at each
                    evaluation
``best.pt``         the checkpoint of the best evaluation so far, by the task's score
                    (:meth:`~.tasks.Task.score`; the latest for ``duel``)
``model.zip``       SB3's own checkpoint (SB3 only), to resume with SB3's tools
``cem.json``        the search's state at its last evaluation (CEM only, :mod:`.cem`)
``curve.csv``       one row per evaluation: steps, wall time, mean training return,
                    and the deterministic policy's mean kills, escapes, survivors,
                    ``t_end`` and ``in_play`` over the evaluation episodes
``tb/``             TensorBoard logs (the learner's own and the evaluations')
==================  ================================================================

**Resuming** (``resume=True``, ``baitball train --resume``) continues the training in
``out`` up to ``steps`` in all, from its last checkpoint (``model.zip``, or for the
cross-entropy method ``cem.json``), with the
task, settings and configuration it was started with (``train.json``, ``config.yaml``);
its curve, best checkpoint and logs go on where they stopped. A training stopped by
Ctrl-C keeps what it had at its last evaluation (``train.json`` says ``"interrupted"``),
so that ``--resume`` continues it. A resumed training is repeatable (the same resume
gives the same curve: its episodes and its learner are seeded from ``seed`` and the steps
done); an SB3 training's is not the curve of a training never stopped (the episodes in
flight and the rollout are not saved), a CEM training's is (its state at an evaluation
is all it has).

Evaluations fly the deterministic policy over ``eval_episodes`` fixed seeds
(:data:`EVAL_SEED` onwards, apart from the seeds ``baitball evaluate`` uses by default),
so two points of the curve are comparable. The same seed gives the same curve on the
same machine: the learner's and the episodes' generators are seeded from ``seed``, and
torch runs on a fixed number of threads.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import shutil
import time
from pathlib import Path

import numpy as np

from ..config import dump_yaml
from ..storage import DirLock, atomic_write, held_lock, staged_dir
from . import decisions
from .cem import CEM_DEFAULTS, STATE as CEM_STATE, train_cem
from .evaluate import pilot_for, run_episodes
from .policy import Policy, from_sb3, policy_meta
from .tasks import INTERFACES, MERITS, get_task
from .team import TeamBatch

#: The learners: PPO over actions, the cross-entropy method over decisions (:mod:`.cem`)
ALGOS = ("ppo", "cem")
#: First seed of the training's evaluation episodes
EVAL_SEED = 1_000_000
CURVE = ("steps", "wall_s", "train_return", "kills", "escapes", "survivors", "t_end",
         "in_play") + MERITS
#: PPO's settings by default (both interfaces); ``n_steps`` is per entry
PPO_DEFAULTS = {"n_steps": 64, "batch_size": 4096, "n_epochs": 4, "learning_rate": 3e-4,
                "gamma": 0.99, "gae_lambda": 0.95, "clip_range": 0.2, "ent_coef": 0.0,
                "hidden": (64, 64), "log_std_init": -1.0}


class Session:
    """The output directory of a training, written as it goes (module docstring)."""

    def __init__(self, out: Path, team: TeamBatch, meta: dict, eval_episodes: int,
                 steps: int, progress=None, prior: dict | None = None):
        import torch.utils.tensorboard as tb
        self.out, self.team, self.meta = Path(out), team, meta
        self.eval_seeds = range(EVAL_SEED, EVAL_SEED + eval_episodes)
        self.steps, self.progress = steps, progress
        self.rows: list[dict] = list(prior["rows"]) if prior else []
        self.t0 = time.perf_counter() - (self.rows[-1]["wall_s"] if self.rows else 0.0)
        self.task = get_task(meta["task"])
        self.best = max((self.score(r) for r in self.rows), default=None)
        self.out.mkdir(exist_ok=True)
        if prior:  # the logs and the best checkpoint go on where they stopped
            for name in ("tb", "best.pt", "policy.pt", CEM_STATE):
                src = prior["dir"] / name
                if src.is_dir():
                    shutil.copytree(src, self.out / name)
                elif src.is_file():
                    shutil.copy2(src, self.out / name)
        atomic_write(self.out / "config.yaml", dump_yaml(team.cfg).encode())
        atomic_write(self.out / "train.json", json.dumps(meta, indent=2).encode())
        self.writer = tb.SummaryWriter(str(self.out / "tb" / "eval"))

    def report(self, steps: int, train_return: float, policy: Policy) -> dict:
        """Evaluate ``policy``, write the checkpoint and a row of the curve."""
        cfg = policy.configure(self.team.cfg)
        eps = run_episodes(cfg, self.eval_seeds, pilot_for(cfg, policy))
        row = {"steps": int(steps), "wall_s": round(time.perf_counter() - self.t0, 2),
               "train_return": float(train_return)}
        for k in CURVE[3:]:
            row[k] = float(np.mean([e[k] for e in eps]))
            self.writer.add_scalar(f"eval/{k}", row[k], steps)
        self.writer.add_scalar("train/return", row["train_return"], steps)
        self.writer.flush()
        self.rows.append(row)
        policy.meta["steps"] = int(steps)
        policy.save(self.out / "policy.pt")
        score = self.score(row)
        if self.best is None or score >= self.best:
            self.best = score
            policy.save(self.out / "best.pt")
        buf = io.StringIO()
        w = csv.DictWriter(buf, CURVE, lineterminator="\n")
        w.writeheader()
        w.writerows(self.rows)
        atomic_write(self.out / "curve.csv", buf.getvalue().encode())
        if self.progress is not None:
            self.progress(min(1.0, steps / self.steps))
        return row

    def score(self, row: dict) -> float:
        """The task's score of ``row`` on the training's own reward weights."""
        return self.task.score(row, self.meta["rewards"])

    def close(self) -> None:
        self.writer.close()


def _set_threads(threads: int) -> None:
    import torch
    torch.set_num_threads(threads)
    torch.use_deterministic_algorithms(True)


def train(task, out, *, steps: int, seed: int = 0, interface: str = "sb3",
          algo: str = "ppo", episodes: int = 16, config=None, overrides=None,
          rewards=None, action: str | None = None, eval_every: int | None = None,
          eval_episodes: int = 16, threads: int = 1, progress=None, resume: bool = False,
          **ppo) -> dict:
    """Learn ``task`` for ``steps`` entry steps (module docstring); the last curve row.

    Parameters
    ----------
    task : {"hunt", "evade", "duel"}
    out : path
        The training directory (module docstring).
    steps : int
        Environment steps of the learning entries (``episodes x learners`` a step).
    seed : int
    interface : {"sb3", "torchrl"}
    algo : {"ppo", "cem"}
        The learner: PPO over the actions, or the cross-entropy method over the team's
        decisions (:mod:`.cem`; ``hunt``'s recipe, ``baitball train hunt``).
    episodes : int
        Episodes stepped together (``B``).
    config, overrides, rewards, action
        As :class:`~.team.TeamBatch`; ``action`` None takes the task's.
    eval_every : int, optional
        Steps between evaluations (default: ten over the training, at least one
        rollout apart); one more at the end.
    eval_episodes : int
    threads : int
        Torch's threads (the engine has its own).
    progress : callable, optional
        Called with the fraction done after each evaluation.
    resume : bool
        Continue the training in ``out`` up to ``steps`` (module docstring); every
        other setting is the training's own.
    **ppo
        The learner's settings: PPO's over the task's (:attr:`~.tasks.Task.ppo`), over
        :data:`PPO_DEFAULTS`; the cross-entropy method's over
        :data:`~.cem.CEM_DEFAULTS`.
    """
    task = get_task(task)
    prior = check_resume(out, task, steps) if resume else None
    if prior:
        m = prior["meta"]
        seed, interface, algo, episodes, action = (m["seed"], m["interface"], m["algo"],
                                                   m["episodes"], m["action"])
        config, overrides, rewards = prior["dir"] / "config.yaml", None, m["rewards"]
        eval_every, eval_episodes, threads, ppo = (m["eval_every"], m["eval_episodes"],
                                                   m["threads"], m[m["algo"]])
    if algo not in ALGOS:
        raise ValueError(f"algo: {algo!r} is not one of {', '.join(ALGOS)}")
    if algo == "ppo" and interface not in INTERFACES:
        raise ValueError(f"interface: {interface!r} is not one of {', '.join(INTERFACES)}")
    defaults = CEM_DEFAULTS if algo == "cem" else {**PPO_DEFAULTS, **task.ppo}
    unknown = set(ppo) - set(defaults)
    if unknown:
        raise ValueError(f"{sorted(unknown)[0]}: not a {algo.upper()} setting (known: "
                         f"{', '.join(defaults)})")
    hp = {**defaults, **ppo}
    action = action or task.action
    if algo == "cem" and action != "residual":
        raise ValueError(f"action: cem learns decisions under residual actions, not {action}")
    if algo == "cem" and not decisions.space(task.learners):
        raise ValueError(f"algo: cem learns decisions, and the {task.name} task's learners "
                         "have none (docs/learning.md)")
    _set_threads(threads)
    team_kwargs = {"task": task.name, "num_episodes": episodes, "config": config,
                   "overrides": overrides, "rewards": rewards, "action": action}
    probe = TeamBatch(**team_kwargs)
    n_entries = probe.B * probe.A
    rollout = hp["n_steps"] * n_entries if algo == "ppo" else 1
    every = eval_every or max(rollout, steps // 10)
    if algo == "cem":
        interface = "engine"  # no learner library: the engine's own episodes
    meta = policy_meta(task.name, task.learners, probe.core.obs_spec, action=action,
                       interface=interface, algo=algo, seed=int(seed))
    record = {"task": task.name, "interface": interface, "algo": algo, "seed": int(seed),
              "action": action,
              "steps": int(steps), "episodes": int(episodes), "entries": n_entries,
              "eval_every": int(every), "eval_episodes": int(eval_episodes),
              "threads": int(threads), "rewards": dict(probe.core.weights.__dict__),
              algo: {k: list(v) if isinstance(v, tuple) else v for k, v in hp.items()}}
    if prior:
        record["resumed"] = prior["meta"].get("resumed", []) + [prior["rows"][-1]["steps"]]
    # A transaction, as a run's: the training is written into a staging directory that
    # replaces ``out`` whole at the end, so a killed training leaves the previous one
    # whole (no old logs beside new ones, no train.json of one task over another's
    # policy)
    lock = contextlib.nullcontext() if held_lock(out) else DirLock(out, "train")
    with lock, staged_dir(out) as stage:
        session = Session(stage, probe, record, eval_episodes, steps, progress, prior)
        try:
            if algo == "cem":
                train_cem(session, probe.cfg, {**meta, "obs_dim": probe.obs_dim}, steps,
                          seed, every, hp, episodes, probe.A, prior)
            elif interface == "sb3":
                _train_sb3(team_kwargs, session, meta, steps, seed, every, hp, prior)
            else:
                _train_torchrl(team_kwargs, session, meta, steps, seed, every, hp, probe.A)
        except KeyboardInterrupt:
            if not session.rows:
                raise
            # what the last evaluation had is kept, to resume
            record["interrupted"] = session.rows[-1]["steps"]
            atomic_write(stage / "train.json", json.dumps(record, indent=2).encode())
            interrupted = True
        else:
            interrupted = False
        finally:
            session.close()
    if interrupted:
        raise KeyboardInterrupt(f"interrupted at {record['interrupted']:,} steps; the "
                                "checkpoint of that evaluation is kept: --resume continues")
    return session.rows[-1]


def check_resume(out, task, steps: int) -> dict:
    """The training in ``out`` that ``resume`` continues: its directory, ``meta``
    (train.json) and curve ``rows`` (its SB3 model is read when the learner starts)."""
    out = Path(out)
    if not (out / "train.json").is_file():
        raise ValueError(f"resume: {out} holds no training to resume (train.json missing)")
    meta = json.loads((out / "train.json").read_text())
    cem = meta.get("algo") == "cem"
    for name in ("config.yaml", "curve.csv", CEM_STATE if cem else "model.zip"):
        if not (out / name).is_file():
            raise ValueError(f"resume: {out} holds no {'CEM' if cem else 'SB3'} training "
                             f"to resume ({name} missing)")
    if meta.get("task") != task.name:
        raise ValueError(f"resume: {out} trained {meta.get('task')!r}, not {task.name!r}")
    with open(out / "curve.csv") as f:
        rows = [{k: int(v) if k == "steps" else float(v) for k, v in r.items()}
                for r in csv.DictReader(f)]
    if not rows:
        raise ValueError(f"resume: {out} has no evaluation to resume from")
    if steps <= rows[-1]["steps"]:
        raise ValueError(f"steps: {steps:,} in all is no more than the {rows[-1]['steps']:,} "
                         f"already trained in {out}")
    return {"dir": out, "meta": meta, "rows": rows}


def sb3_ppo(env, hp: dict, seed: int, **kwargs):
    """SB3's PPO on the ``VecEnv`` ``env`` with the settings ``hp`` (the keys of
    :data:`PPO_DEFAULTS`), as ``baitball train`` builds it; ``kwargs`` go to PPO."""
    from stable_baselines3 import PPO

    n = hp["n_steps"] * env.num_envs
    return PPO("MlpPolicy", env, n_steps=hp["n_steps"],
               batch_size=min(hp["batch_size"], n), n_epochs=hp["n_epochs"],
               learning_rate=hp["learning_rate"], gamma=hp["gamma"],
               gae_lambda=hp["gae_lambda"], clip_range=hp["clip_range"],
               ent_coef=hp["ent_coef"], seed=seed,
               policy_kwargs={"net_arch": {"pi": list(hp["hidden"]),
                                           "vf": list(hp["hidden"])},
                              "log_std_init": hp["log_std_init"]}, **kwargs)


def _train_sb3(team_kwargs, session: Session, meta, steps, seed, every, hp, prior) -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback

    from .sb3 import TeamVecEnv

    env = TeamVecEnv(**team_kwargs)
    tb_log = str(session.out / "tb")
    if prior:
        model = PPO.load(prior["dir"] / "model.zip", env=env, tensorboard_log=tb_log)
        # a resumed training's episodes and noise: seeded from the seed and the steps done
        again = int(np.random.SeedSequence([seed, model.num_timesteps]).generate_state(1)[0])
        model.set_random_seed(again)
        env.seed(again)
    else:
        model = sb3_ppo(env, hp, seed, verbose=0, tensorboard_log=tb_log)

    class Evaluations(BaseCallback):
        def __init__(self):
            super().__init__()
            self.next = (session.rows[-1]["steps"] if session.rows else 0) + every

        def _on_step(self) -> bool:
            return True

        def _on_rollout_end(self) -> None:
            if self.num_timesteps >= self.next:
                self.next = self.num_timesteps + every
                self.report()

        def report(self):
            buf = self.model.ep_info_buffer
            ret = float(np.mean([e["r"] for e in buf])) if buf else float("nan")
            session.report(self.num_timesteps, ret, from_sb3(self.model, meta))
            buf = io.BytesIO()
            self.model.save(buf)
            atomic_write(session.out / "model.zip", buf.getvalue())

    cb = Evaluations()
    model.learn(steps - model.num_timesteps, callback=cb, tb_log_name="sb3",
                reset_num_timesteps=not prior)
    if not session.rows or session.rows[-1]["steps"] != model.num_timesteps:
        cb.report()


def _train_torchrl(team_kwargs, session: Session, meta, steps, seed, every, hp, A) -> None:
    from .torchrl_ppo import train_torchrl

    # TorchRL counts frames (one step of one episode, its A learners together)
    B = team_kwargs["num_episodes"]
    nxt, seen = [every], {}

    def callback(frames, mean_reward, policy):
        seen.update(frames=frames, reported=frames * A >= nxt[0])
        if seen["reported"]:
            nxt[0] = frames * A + every
            session.report(frames * A, mean_reward, policy)

    policy = train_torchrl(
        team_kwargs, -(-steps // A), seed, hidden=tuple(hp["hidden"]),
        frames_per_batch=hp["n_steps"] * B, lr=hp["learning_rate"], epochs=hp["n_epochs"],
        minibatch=max(1, hp["batch_size"] // A), gamma=hp["gamma"], lmbda=hp["gae_lambda"],
        clip_epsilon=hp["clip_range"], entropy_coeff=hp["ent_coef"], callback=callback,
        meta=meta)
    if not seen.get("reported"):
        session.report(seen.get("frames", 0) * A, float("nan"), policy)
