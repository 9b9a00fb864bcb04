"""The compiled noise streams against numpy's PCG64 and Generator.standard_normal."""

from __future__ import annotations

import numpy as np
import pytest

from baitball.config import load_config
from baitball.engine import episode_rng, init



def test_normals_are_numpys_bit_for_bit():
    from baitball.engine import streams
    seeds = [0, 1, 2**63 + 5, 123456789]
    s = streams.states([episode_rng(x) for x in seeds])
    # 250k draws per stream: the ziggurat's wedge and tail branches are taken
    got = np.empty((len(seeds), 250_000))
    streams.fill_rows(s, got)
    want = np.stack([episode_rng(x).standard_normal(250_000) for x in seeds])
    np.testing.assert_array_equal(got, want)
    assert (np.abs(want) > 3.6541528853610088).any()  # past the ziggurat's base: the tail


def test_fill_continues_the_stream_and_states_round_trip():
    from baitball.engine import streams
    g = episode_rng(9)
    s = streams.states([g])
    out = np.zeros(10)
    streams.fill(s, 0, out, 3, 4)  # four normals into out[3:7]
    want = episode_rng(9).standard_normal(7)
    np.testing.assert_array_equal(out[3:7], want[:4])
    assert (out[:3] == 0).all() and (out[7:] == 0).all()
    # the advanced state is a numpy generator again: it goes on where the stream stopped
    np.testing.assert_array_equal(streams.generator(s[0]).standard_normal(3), want[4:])


def test_other_bit_generators_are_refused():
    from baitball.engine import streams
    with pytest.raises(ValueError, match="PCG64"):
        streams.states([np.random.Generator(np.random.MT19937(1))])


@pytest.mark.parametrize("backend", ["fast", "sparse"])
def test_engine_normals_match_the_reference_engine(backend):
    cfg = load_config("paper")
    ref, _ = init(cfg, [4, 5])
    eng, _ = init(cfg, [4, 5], backend=backend)
    if backend == "fast":  # after init's draws, the same place in every stream
        np.testing.assert_array_equal(ref.normals(50), eng.normals(50))
    else:
        assert eng.normals(50).shape == (2, 50)


def test_adopt_hands_over_the_generators():
    cfg = load_config("paper")
    eng, _ = init(cfg, [1, 2, 3], backend="fast")
    fresh, _ = init(cfg, [7], backend="fast")
    eng.adopt([1], fresh, [0])
    want, _ = init(cfg, [7], backend="fast")
    np.testing.assert_array_equal(eng.normals(20)[1], want.normals(20)[0])
