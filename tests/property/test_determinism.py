"""Same configuration and seed, same result bit for bit; a batch equals its single runs."""

from __future__ import annotations

import pytest
from hypothesis import Phase, find, given, settings, strategies as st

from baitball_strategies import CHOICES, assert_states_equal, configs, profile, run, seeds


@given(cfg=configs(), seed=seeds())
@profile("determinism")
def test_same_config_and_seed_twice_give_identical_runs(cfg, seed):
    a = run(cfg, [seed], check=False)
    b = run(cfg, [seed], check=False)
    assert len(a) == len(b)
    for k, (x, y) in enumerate(zip(a, b)):
        assert_states_equal(x, y, where=f"step {k}: ")


@given(cfg=configs(), seeds_=st.lists(seeds(), min_size=2, max_size=4))
@profile("batch")
def test_a_batch_equals_its_single_runs(cfg, seeds_):
    batch = run(cfg, seeds_, check=False)
    for b, seed in enumerate(seeds_):
        single = run(cfg, [seed], check=False)
        # the batch row follows the single run step by step, then stays frozen
        for k, s in enumerate(single):
            assert_states_equal(batch[k].row(b), s, where=f"seed {seed}, step {k}: ")
        for later in batch[len(single):]:
            assert_states_equal(later.row(b), single[-1], where=f"seed {seed}, frozen: ")


@pytest.mark.parametrize("key", sorted(CHOICES))
def test_the_strategies_draw_every_option_of_every_choice(key):
    # a choice of the schema the strategies never drew would never be tested
    def value(cfg):
        v = cfg
        for part in key.split("."):
            v = getattr(v, part)
        return v
    for option in CHOICES[key]:
        found = find(configs(), lambda c: value(c) == option,
                     settings=settings(derandomize=True, database=None, max_examples=2000,
                                       phases=[Phase.generate]))
        assert value(found) == option
