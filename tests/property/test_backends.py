"""The sparse backend over drawn configurations (docs/performance.md).

``sparse`` draws other noise than ``fast`` but must keep every invariant, and a batch
must equal its single runs. The first call compiles the kernels (cached on disk by numba
afterwards).
"""

from __future__ import annotations

from hypothesis import given, strategies as st

from baitball_strategies import assert_states_equal, configs, profile, run, seeds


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
