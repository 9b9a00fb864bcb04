"""The cross-entropy method over a team's decisions: ``baitball train --algo cem``.

The learner searches the unit cube of the team's decisions (:mod:`.decisions`) with a
diagonal Gaussian started at the configuration's own values (the paper's, for the paper
scenario) with the spread ``sigma``. Each generation draws ``population`` candidates,
the mean itself first, flies each over the same ``episodes`` training seeds (common
random numbers: two candidates differ by their decisions alone), ranks them by the
task's score (:meth:`~.tasks.Task.score`: for the pod its kills a minute, the figure
of merit itself) and moves the Gaussian toward the ``elite`` best, smoothed
(Rubinstein & Kroese 2004; De Boer et al. 2005), its spread held at ``sigma_min`` or
more so that the search never stops exploring.

The team flies its decisions with the paper's own flight: the policy it writes is
:meth:`~.policy.Policy.zero` with residual actions, so that it flies in every
interface and in ``baitball run`` as any policy does. Candidates are flown without the
policy (the paper's behaviour under their decisions, the same flight bit for bit);
evaluations fly the policy file, as :func:`~.evaluate.evaluate` does. The steps counted
are the learners' environment steps of the training episodes (``t_end / dt`` per
episode times the learners), as PPO's. The search's state at each evaluation (its
Gaussian, its generator, its steps) is kept in ``cem.json``: ``baitball train
--resume`` goes on from it exactly as the search would have gone on.
"""

from __future__ import annotations

import json
import math

import numpy as np

from ..errors import ConfigError
from ..storage import atomic_write
from . import decisions
from .evaluate import run_episodes
from .policy import Policy
from .tasks import MERITS, STATS

#: The search's state at its last evaluation, in the training directory (to resume)
STATE = "cem.json"
#: The learner's settings by default
CEM_DEFAULTS = {"population": 16, "elite": 4, "sigma": 0.3, "sigma_min": 0.02,
                "smoothing": 0.7}


def draw(rng: np.random.Generator, mean: np.ndarray, std: np.ndarray,
         population: int) -> np.ndarray:
    """``population`` candidates in the unit cube: ``mean`` itself, then Gaussian draws
    around it, clipped to the cube."""
    x = mean + std * rng.standard_normal((population - 1, mean.size))
    return np.clip(np.vstack([mean, x]), 0.0, 1.0)


def update(mean, std, candidates, scores, elite: int, smoothing: float,
           sigma_min: float) -> tuple[np.ndarray, np.ndarray]:
    """The Gaussian moved toward the ``elite`` best ``candidates`` (highest ``scores``;
    ties to the first drawn): ``(1 - a) m + a mean(elite)``, likewise the spread from
    the elite's standard deviation, held at ``sigma_min`` or more."""
    best = candidates[np.argsort(-np.asarray(scores), kind="stable")[:elite]]
    mean = (1.0 - smoothing) * mean + smoothing * best.mean(axis=0)
    std = np.maximum((1.0 - smoothing) * std + smoothing * best.std(axis=0), sigma_min)
    return mean, std


def fly(cfg, task, u, seeds, weights) -> tuple[float, int]:
    """A candidate ``u`` over ``seeds``: its score, and the learners' steps flown (a
    candidate whose decisions make no valid configuration scores ``-inf``)."""
    try:
        flown = decisions.apply(cfg, decisions.decode(u, task.learners))
    except ConfigError:
        return -math.inf, 0
    eps = run_episodes(flown, seeds)
    row = {k: float(np.mean([e[k] for e in eps])) for k in STATS + MERITS}
    n_steps = sum(round(e["t_end"] / cfg.sim.dt) for e in eps)
    return task.score(row, weights), n_steps


def generation(rng: np.random.Generator, mean, std, cfg, task, hp: dict, episodes: int,
               weights) -> tuple[np.ndarray, np.ndarray, list, int]:
    """One generation (module docstring): ``episodes`` training seeds drawn, the
    candidates drawn and flown over them, the Gaussian updated. Returns the new ``mean``
    and ``std``, the candidates' scores and the episode steps flown (all candidates)."""
    seeds = [int(s) for s in rng.integers(0, 2 ** 63, size=episodes)]
    candidates = draw(rng, mean, std, int(hp["population"]))
    flown = [fly(cfg, task, u, seeds, weights) for u in candidates]
    scores = [score for score, _ in flown]
    mean, std = update(mean, std, candidates, scores, int(hp["elite"]),
                       float(hp["smoothing"]), float(hp["sigma_min"]))
    return mean, std, scores, sum(n for _, n in flown)


def train_cem(session, cfg, meta: dict, steps: int, seed: int, every: int, hp: dict,
              episodes: int, n_learners: int, prior: dict | None = None) -> None:
    """Search ``session``'s task's decisions for ``steps`` learner steps (module
    docstring), evaluating the mean at the start and every ``every`` steps; from the
    search's state at its last evaluation (``prior["dir"]/cem.json``) when resumed,
    so that a resumed search is the search never stopped."""
    task, team = session.task, session.task.learners
    rng = np.random.default_rng(seed)
    if prior:
        state = json.loads((prior["dir"] / STATE).read_text())
        if state["done"] != prior["rows"][-1]["steps"]:  # stopped between the two writes
            raise ValueError(f"resume: {prior['dir']}: the search's state ({STATE}) is not "
                             "that of the last evaluation (curve.csv); train it again")
        rng.bit_generator.state = state["rng"]
        mean, std = np.array(state["mean"]), np.array(state["std"])
        done, nxt = state["done"], state["next"]
    else:
        mean = decisions.encode(decisions.current(cfg, team), team)
        std = np.full(mean.size, float(hp["sigma"]))
        done, nxt = 0, every

    def report(train_return):
        policy = Policy.zero({**meta, "decisions": decisions.decode(mean, team)})
        session.report(done, train_return, policy)
        state = {"mean": mean.tolist(), "std": std.tolist(), "done": done, "next": nxt,
                 "rng": rng.bit_generator.state}
        atomic_write(session.out / STATE, json.dumps(state).encode())

    if not prior:
        report(math.nan)
    while done < steps:
        mean, std, scores, n = generation(rng, mean, std, cfg, task, hp, episodes,
                                          session.meta["rewards"])
        done += n * n_learners
        if done >= nxt or done >= steps:
            nxt = done + every
            finite = [s for s in scores if math.isfinite(s)]
            report(float(np.mean(finite)) if finite else math.nan)
