"""The learning tasks: their recipes, and the score that chooses a checkpoint."""

from __future__ import annotations

import pytest

from baitball.learning.tasks import get_task


def test_train_takes_the_recipe_unless_told_otherwise():
    from argparse import Namespace
    from baitball.commands.train import recipe
    from baitball.errors import UsageError
    evade = get_task("evade")

    def args(**kw):
        return Namespace(**{"algo": None, "steps": None, "eval_every": None,
                            "eval_episodes": None, **kw})
    assert recipe(evade, args()) == ("ppo", 5_000_000, 500_000, 32)
    # a step count of one's own: an evaluation a tenth of the way (None), as before
    assert recipe(evade, args(steps=1000)) == ("ppo", 1000, None, 32)
    assert recipe(evade, args(steps=1000, eval_every=10, eval_episodes=4)) == \
        ("ppo", 1000, 10, 4)
    assert recipe(get_task("duel"), args())[3] == 16
    # the pod's recipe is the cross-entropy method's; PPO on it needs steps of its own
    hunt = get_task("hunt")
    assert recipe(hunt, args()) == ("cem", 30_000_000, 1, 32)
    assert recipe(hunt, args(algo="ppo", steps=10)) == ("ppo", 10, None, 32)
    with pytest.raises(UsageError, match="--steps: hunt's recipe is cem's; give the steps "
                       "of --algo ppo"):
        recipe(hunt, args(algo="ppo"))


def test_the_schools_score_is_its_rewards_return_on_the_figures():
    row = {"food_time": 200.0, "at_food": 1.5, "kills": 12.0, "kill_rate": 6.0}
    evade = get_task("evade")
    # 1 a prey-second at the food, 100 a prey at it at the end, -10 a kill
    assert evade.score(row) == pytest.approx(200.0 + 150.0 - 120.0)
    # a training's own weights, when it was given others
    assert evade.score(row, {"at_food": 2.0, "lived": 0.0, "death": -1.0}) == \
        pytest.approx(400.0 - 12.0)
    assert get_task("hunt").score(row) == 6.0 and get_task("duel").score(row) == 0.0
