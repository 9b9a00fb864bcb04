"""The policy file: round trip, and one clear line for a file that is not one."""

from __future__ import annotations

import numpy as np
import pytest

from baitball.envs.observations import ObsSpec
from baitball.errors import ConfigError

# torch (through baitball.learning.policy) is imported inside the tests, so collecting
# the suite does not load it


def make(squash="clip", team="prey"):
    import torch

    from baitball.learning.policy import Policy, mlp, policy_meta
    torch.manual_seed(0)
    spec = ObsSpec()
    meta = {**policy_meta("evade", team, spec), "obs_dim": spec.dim, "hidden": [8, 8],
            "activation": "tanh", "squash": squash}
    return Policy(mlp(spec.dim, [8, 8], 2), meta)


@pytest.mark.parametrize("squash", ["clip", "tanh"])
def test_round_trip_acts_the_same(tmp_path, squash):
    import torch

    from baitball.learning.policy import Policy
    p = make(squash)
    obs = np.random.default_rng(0).normal(size=(20, p.meta["obs_dim"])).astype(np.float32) * 5
    p.save(tmp_path / "p.pt")
    q = Policy.load(tmp_path / "p.pt")
    np.testing.assert_array_equal(q.act(obs), p.act(obs))
    assert q.meta == p.meta and (np.abs(q.act(obs)) <= 1).all()
    # the squash, by hand
    mean = p.net(torch.from_numpy(obs)).detach().numpy().astype(float)
    want = np.tanh(mean) if squash == "tanh" else np.clip(mean, -1, 1)
    np.testing.assert_allclose(p.act(obs), want, atol=1e-6)


def test_a_directory_stands_for_its_chosen_checkpoint(tmp_path):
    from baitball.learning.policy import Policy
    make().save(tmp_path / "policy.pt")
    assert Policy.load(tmp_path).team == "prey"  # the latest, when none was chosen
    make(team="all").save(tmp_path / "best.pt")
    assert Policy.load(tmp_path).team == "all"  # the best evaluation's


def test_serves():
    assert make(team="all").serves("prey") and make(team="all").serves("predators")
    assert not make(team="prey").serves("predators")


@pytest.mark.parametrize("content, why", [
    (None, "no such file"),
    (b"sim:\n  dt: 0.1\n", "not a readable baitball policy"),
    (b"\x80\x02garbage", "not a readable baitball policy"),
])
def test_a_file_that_is_not_a_policy_is_one_line(tmp_path, content, why):
    from baitball.learning.policy import Policy
    path = tmp_path / "p.pt"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(ConfigError, match=why) as exc:
        Policy.load(path)
    assert "\n" not in str(exc.value)


def test_a_truncated_policy_is_one_line(tmp_path):
    from baitball.learning.policy import Policy
    make().save(tmp_path / "p.pt")
    data = (tmp_path / "p.pt").read_bytes()
    (tmp_path / "p.pt").write_bytes(data[: len(data) // 2])
    with pytest.raises(ConfigError, match="not a readable baitball policy"):
        Policy.load(tmp_path / "p.pt")


def test_wrong_observation_width_is_refused():
    with pytest.raises(ValueError, match="observations: expected"):
        make().act(np.zeros((3, 5), np.float32))
