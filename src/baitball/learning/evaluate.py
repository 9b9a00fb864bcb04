"""A learned policy against the paper's policy and random actions, on the same seeds.

:func:`evaluate` runs ``K`` episodes three times with the same seeds: the team flown
by the learned :class:`~.policy.Policy`, by the paper's behaviour (MODEL.md §4-5), and
by random actions (desired velocities uniform in ``[-v_max, v_max]^2`` each step, from
one generator seeded with the first seed). Every other vehicle flies the paper's behaviour. Each episode is the
engine's own (:func:`baitball.recorder.simulate` with a :class:`~.team.Pilot`), so
the numbers are those ``baitball run`` would print for the same seeds and pilots.

The statistics per episode are the kills, escapes, survivors (prey neither killed nor
escaped at the end), ``t_end``, attacks and ``in_play``, the mean time a prey stays in
play (until it is killed or leaves the arena, or to the end); with the figures of merit
of the mission (:data:`~.tasks.MERITS`): the prey in play at the food at the end,
whether there are any (``fed``), the prey-seconds at the food and the kills per minute.
:func:`evaluate` gives each one's mean and 95% confidence interval (Student's t over the
episodes).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats as sps

from ..recorder import simulate
from .decisions import describe
from .policy import Policy
from .tasks import MERITS, STATS, time_in_play
from .team import Pilot

#: The three policies of an evaluation, in the order they are shown
POLICIES = ("learned", "paper", "random")
#: The first held-out seed: ``baitball evaluate`` reports on seeds 1000 onwards, which
#: neither a training (its first batch seeds ``seed .. seed + B - 1``, then 63-bit draws)
#: nor its choice of checkpoint (seeds from :data:`~.train.EVAL_SEED`, 1,000,000) sees
HELD_OUT = 1000


def teams_of(policy: Policy) -> list[str]:
    """The teams a policy flies: ``prey``, ``predators``, or both for ``all``."""
    return ["prey", "predators"] if policy.team == "all" else [policy.team]


class Chain:
    """Pilots for several teams, their actions combined."""

    def __init__(self, pilots):
        self.pilots = pilots

    def __call__(self, st, dec):
        acts = [p(st, dec) for p in self.pilots]
        out = acts[0]
        for a in acts[1:]:
            out.velocity[a.mask] = a.velocity[a.mask]
            out.mask |= a.mask
        return out


def pilot_for(cfg, policy: Policy, teams=None, act=None, action=None):
    """The pilot that flies ``teams`` (default: the policy's) with ``act`` and
    ``action`` (default: the policy's own)."""
    teams = teams or teams_of(policy)
    action = action or policy.meta.get("action", "absolute")
    pilots = [Pilot(cfg, t, act or policy.act, policy.obs_spec, action) for t in teams]
    return pilots[0] if len(pilots) == 1 else Chain(pilots)


def mean_ci(values) -> dict:
    """Mean and 95% confidence interval (Student's t) of ``values``."""
    v = np.asarray(values, dtype=float)
    m = float(v.mean()) if v.size else math.nan
    if v.size < 2:
        return {"mean": m, "lo": math.nan, "hi": math.nan, "n": int(v.size)}
    half = float(sps.t.ppf(0.975, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))
    return {"mean": m, "lo": m - half, "hi": m + half, "n": int(v.size)}


def episode_stats(summary: dict) -> dict:
    """The statistics and figures of merit of one episode (keys :data:`~.tasks.STATS`,
    :data:`~.tasks.MERITS`) from its summary."""
    exits = sum(summary["kill_times"]) + sum(summary["escape_times"])
    t_end = summary["t_end"]
    return {"kills": summary["killed"], "escapes": summary["escaped"],
            "survivors": summary["alive"], "t_end": t_end,
            "attacks": summary["attacks"],
            "in_play": time_in_play(exits, summary["alive"], t_end, summary["n_prey"]),
            "at_food": summary["at_food"], "fed": float(summary["at_food"] > 0),
            "food_time": summary["food_time"],
            "kill_rate": 60.0 * summary["killed"] / t_end if t_end > 0 else 0.0}


def run_episodes(cfg, seeds, pilot=None) -> list[dict]:
    """Per-episode statistics of ``seeds`` flown with ``pilot`` (None: the paper's)."""
    return [episode_stats(r.summary) for r in simulate(cfg, list(seeds), record=False,
                                                       pilot=pilot)]


def evaluate(cfg, policy: Policy, episodes: int = 100, first_seed: int = HELD_OUT,
             which=POLICIES) -> dict:
    """The learned policy, the paper's and random actions on seeds
    ``first_seed .. first_seed + episodes - 1`` (see the module docstring).

    Returns
    -------
    dict
        ``{"seeds": [...], "teams": [...], "task": ..., "decisions": {...} (the learned
        team's, :mod:`.decisions`), "results": {policy: {stat: {"mean", "lo", "hi",
        "n"}}}, "episodes": {policy: [per-episode stats]}}``.
    """
    seeds = list(range(first_seed, first_seed + episodes))
    rng = np.random.default_rng(first_seed)
    # the learned team flies with its decisions, if it has any (:mod:`.decisions`)
    cfgs = {"learned": policy.configure(cfg), "paper": cfg, "random": cfg}
    pilots = {"learned": pilot_for(cfgs["learned"], policy), "paper": None,
              "random": pilot_for(cfg, policy, action="absolute",
                                  act=lambda o: rng.uniform(-1.0, 1.0, (o.shape[0], 2)))}
    per = {name: run_episodes(cfgs[name], seeds, pilots[name]) for name in which}
    results = {name: {k: mean_ci([e[k] for e in eps]) for k in STATS + MERITS}
               for name, eps in per.items()}
    return {"task": policy.meta.get("task"), "teams": teams_of(policy), "seeds": seeds,
            "decisions": policy.decisions, "results": results, "episodes": per}


def table(report: dict) -> str:
    """The evaluation as a text table: each statistic's and figure of merit's mean
    [95% CI] per policy."""
    keys = STATS + MERITS
    head = f"{'policy':<8}" + "".join(f"{k:>22}" for k in keys)
    lines = [f"{report['task']} ({' + '.join(report['teams'])} flown), "
             f"{len(report['seeds'])} episodes, seeds {report['seeds'][0]}.."
             f"{report['seeds'][-1]}", head]
    for name, res in report["results"].items():
        cells = "".join(f"{res[k]['mean']:>8.2f} [{res[k]['lo']:6.2f},{res[k]['hi']:6.2f}]"
                        for k in keys)
        lines.append(f"{name:<8}{cells}")
    if report.get("decisions"):
        lines.append(f"learned decisions: {describe(report['decisions'])}")
    return "\n".join(lines)
