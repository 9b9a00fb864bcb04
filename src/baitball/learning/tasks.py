"""The learning tasks: who learns, against whom, and for what reward.

==========  ==============  ====================================================
task        learners        against
==========  ==============  ====================================================
``hunt``    the predators   the paper's school (MODEL.md §4)
``evade``   the prey        the paper's pod (MODEL.md §5): the paper's own
                            suggestion, learned foraging and evasion
``duel``    both teams      each other (one policy shared by every agent, told
                            its team by the ``is_predator`` observation)
==========  ==============  ====================================================

Each task's reward is the sum of the named terms of
:class:`baitball.envs.rewards.RewardWeights` (defaults there, overridden per task here
and by the user), paid to each learning agent; each task also sets the actions (:mod:`.team`) and the
PPO settings its shipped policy was trained with (:data:`baitball.learning.train.PPO_DEFAULTS` under
them). Why these values: docs/learning.md.
"""

from __future__ import annotations

from dataclasses import dataclass, field

#: The learner interfaces ``baitball train`` runs on (:mod:`.sb3`, :mod:`.torchrl_env`)
INTERFACES = ("sb3", "torchrl")
#: Episode statistics every task reports at an episode's end; ``in_play`` is the mean
#: time a prey stays in play (until it is killed or escapes, or to the end) [s]
STATS = ("kills", "escapes", "survivors", "t_end", "attacks", "in_play")
#: The figures of merit of the paper's mission (docs/learning.md, "Figures of merit"),
#: from an episode's summary: the school forages and lives (``at_food``, the prey in play
#: at the food at the end; ``fed``, 1 when there are any, so that its mean is the share
#: of episodes ending with prey at the food; ``food_time``, prey-seconds at the food; and
#: fewer kills), the pod hunts (kills, and ``kill_rate``, kills per minute of the episode)
MERITS = ("at_food", "fed", "food_time", "kill_rate")


def time_in_play(exits: float, survivors: int, t_end: float, n_prey: int) -> float:
    """``in_play``: the mean over the prey of the time each stays in play, from the sum
    of the kill and escape times ``exits`` and the ``survivors`` in play to ``t_end``."""
    return (exits + survivors * t_end) / n_prey


@dataclass(frozen=True)
class Task:
    """A learning task (see the module docstring)."""

    name: str
    learners: str
    description: str
    rewards: dict = field(default_factory=dict)
    ppo: dict = field(default_factory=dict)
    action: str = "residual"
    #: The recipe its shipped policy was trained by, ``baitball train``'s defaults:
    #: ``steps``, ``eval_every`` and ``eval_episodes``, and ``algo`` when it is not PPO
    #: (docs/learning.md, "Results")
    recipe: dict = field(default_factory=dict)

    def score(self, row: dict, weights=None) -> float:
        """How good an evaluation's means ``row`` are for the learners on the mission's
        figures of merit (higher is better): the pod's ``kill_rate``; for the school,
        the return its own reward pays on its figures, ``at_food * food_time + lived *
        at_food + death * kills`` with the training's ``weights`` (default the task's;
        a school that leaves the arena at once is killed by nobody and scores 0); 0 for
        ``duel`` (each side's gain is the other's loss: the latest checkpoint stands)."""
        if self.learners == "predators":
            return row["kill_rate"]
        if self.learners == "prey":
            # here, not at the top: the CLI's parser reads this module, and importing
            # baitball.envs registers (imports) Gymnasium, which `baitball run` never needs
            from ..envs.rewards import RewardWeights
            w = RewardWeights.from_mapping(weights or self.rewards)
            return (w.at_food * row["food_time"] + w.lived * row["at_food"]
                    + w.death * row["kills"])
        return 0.0


TASKS = {
    # the pod learns its decisions (.decisions) by the cross-entropy method, ranked by its
    # kills a minute; under PPO (its actions) it is paid as a team only: kills, less escapes
    "hunt": Task("hunt", "predators", "the pod learns, against the paper's school",
                 rewards={"capture": 0.0, "closing": 0.0},
                 ppo={"learning_rate": 3e-5, "log_std_init": -2.5},
                 recipe={"algo": "cem", "steps": 30_000_000, "eval_every": 1,
                         "eval_episodes": 32}),
    # each prey paid for its time at the food, and once for being at it at the end;
    # charged for its death, and ten times as much for leaving the arena (the food it
    # would have had, and the school's foraging for good)
    "evade": Task("evade", "prey", "the school learns, against the paper's pod",
                  rewards={"survival": 0.0, "food": 0.02, "at_food": 1.0, "lived": 100.0,
                           "death": -10.0, "escape": -100.0},
                  ppo={"log_std_init": -1.0, "gamma": 0.995},
                  recipe={"steps": 5_000_000, "eval_every": 500_000, "eval_episodes": 32}),
    "duel": Task("duel", "all", "both teams learn, one shared policy",
                 rewards={"capture": 0.0, "closing": 0.0, "survival": 0.0, "food": 0.02,
                          "at_food": 1.0, "lived": 100.0, "death": -10.0, "escape": -100.0},
                 ppo={"learning_rate": 1e-4, "log_std_init": -1.5},
                 recipe={"steps": 5_000_000, "eval_every": 500_000, "eval_episodes": 16}),
}


def get_task(task) -> Task:
    """The :class:`Task` named ``task`` (or ``task`` itself); ValueError naming the
    known tasks otherwise."""
    if isinstance(task, Task):
        return task
    if task not in TASKS:
        raise ValueError(f"task: {task!r} is not one of {', '.join(TASKS)}")
    return TASKS[task]


def task_env(task: str, **options):
    """The Gymnasium environment of ``task`` (``gymnasium.make("baitball/EvadeTask-v0")``):
    :class:`baitball.envs.HuntEnv` with the task's learners as one agent, its rewards
    and its action convention; ``options`` over those."""
    from ..envs.gym_env import HuntEnv
    return HuntEnv(**_task_options(task, options))


def task_vector_env(task: str, num_envs: int = 1, **options):
    """The vector form of :func:`task_env` (``gymnasium.make_vec``)."""
    from ..envs.vector_env import HuntVectorEnv
    return HuntVectorEnv(num_envs, **_task_options(task, options))


def _task_options(task: str, options: dict) -> dict:
    t = get_task(task)
    rewards = {**t.rewards, **(options.pop("rewards", None) or {})}
    return {"learners": t.learners, "action_mode": t.action, "rewards": rewards, **options}
