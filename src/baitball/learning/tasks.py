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
and by the user), paid to each learning agent.
"""

from __future__ import annotations

from dataclasses import dataclass, field

#: Episode statistics every task reports at an episode's end
STATS = ("kills", "escapes", "survivors", "t_end", "attacks")


@dataclass(frozen=True)
class Task:
    """A learning task (see the module docstring)."""

    name: str
    learners: str
    description: str
    rewards: dict = field(default_factory=dict)


TASKS = {
    "hunt": Task("hunt", "predators", "the pod learns, against the paper's school"),
    "evade": Task("evade", "prey", "the school learns, against the paper's pod"),
    "duel": Task("duel", "all", "both teams learn, one shared policy"),
}


def get_task(task) -> Task:
    """The :class:`Task` named ``task`` (or ``task`` itself); ValueError naming the
    known tasks otherwise."""
    if isinstance(task, Task):
        return task
    if task not in TASKS:
        raise ValueError(f"task: {task!r} is not one of {', '.join(TASKS)}")
    return TASKS[task]
