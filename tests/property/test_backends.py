"""The backends over drawn configurations (docs/performance.md).

``fast`` and ``sparse`` differ only in how they find neighbours: the same trajectory bit
for bit; ``sparse`` keeps every invariant, and a batch equals its single runs. The first
call compiles the kernels (cached on disk by numba afterwards).
"""

from __future__ import annotations

from hypothesis import given, strategies as st

from baitball_strategies import assert_states_equal, configs, profile, run, seeds


@given(cfg=configs(), seed=seeds())
@profile("backends")
def test_fast_and_sparse_give_the_same_trajectory(cfg, seed):
    fast = run(cfg, [seed], check=False, backend="fast")
    sparse = run(cfg, [seed], check=False, backend="sparse")
    assert len(fast) == len(sparse)
    for k, (a, b) in enumerate(zip(fast, sparse)):
        assert_states_equal(a, b, where=f"step {k}: ")


@given(cfg=configs(), seed=seeds())
@profile("sparse")
def test_sparse_backend_keeps_the_invariants(cfg, seed):
    assert run(cfg, [seed], backend="sparse")[-1].done.all()


@given(cfg=configs(), seeds_=st.lists(seeds(), min_size=2, max_size=3))
@profile("sparse_batch")
def test_sparse_batch_equals_its_single_runs(cfg, seeds_):
    batch = run(cfg, seeds_, check=False, backend="sparse")
    for b, seed in enumerate(seeds_):
        single = run(cfg, [seed], check=False, backend="sparse")
        for k, s in enumerate(single):
            assert_states_equal(batch[k].row(b), s, where=f"seed {seed}, step {k}: ")
        for later in batch[len(single):]:
            assert_states_equal(later.row(b), single[-1], where=f"seed {seed}, frozen: ")
