"""A learned team policy as a small file: the actor's network and what it was trained on.

A :class:`Policy` maps a learner's scaled observation (:mod:`.team`) to its action in
``[-1, 1]^2``, deterministically (the mean of the learned distribution, squashed as the
learner squashed it: clipped for SB3's Gaussian, ``tanh`` for TorchRL's TanhNormal).
The file (``policy.pt``) holds the network's weights and a metadata dict: the task,
the team it flies, the observation options, the interface and algorithm, the training
seed and steps. It is read with ``torch.load(weights_only=True)``: tensors and plain
values only, nothing executed.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import torch
from torch import nn

from ..envs.observations import ObsSpec
from ..errors import ConfigError
from ..storage import atomic_write
from .team import ACTIONS

FORMAT = "baitball-policy/1"
ACTIVATIONS = {"tanh": nn.Tanh, "relu": nn.ReLU}
SQUASH = ("clip", "tanh")


def mlp(n_in: int, hidden, n_out: int, activation: str = "tanh") -> nn.Sequential:
    """Linear layers of sizes ``n_in, *hidden, n_out``, ``activation`` between them."""
    layers, n = [], n_in
    for h in hidden:
        layers += [nn.Linear(n, h), ACTIVATIONS[activation]()]
        n = h
    layers.append(nn.Linear(n, n_out))
    return nn.Sequential(*layers)


class Policy:
    """A learned policy (see the module docstring).

    Parameters
    ----------
    net : nn.Sequential
        Built by :func:`mlp` from ``meta["obs_dim"]``, ``meta["hidden"]``,
        ``meta["activation"]``; outputs the action's mean (2 values).
    meta : dict
        ``task``, ``team`` (``prey``, ``predators`` or ``all``), ``obs`` (the
        :class:`~baitball.envs.observations.ObsSpec` fields), ``obs_dim``, ``hidden``,
        ``activation``, ``squash`` (``clip`` or ``tanh``), ``action`` (``residual`` or
        ``absolute``: :mod:`.team`), and how it was trained
        (``interface``, ``algo``, ``seed``, ``steps``).
    """

    def __init__(self, net: nn.Sequential, meta: dict):
        self.net, self.meta = net.eval(), dict(meta)

    @property
    def team(self) -> str:
        return self.meta["team"]

    @property
    def obs_spec(self) -> ObsSpec:
        return ObsSpec(**self.meta["obs"])

    def serves(self, team: str) -> bool:
        """Whether this policy may fly ``team`` (``prey`` or ``predators``)."""
        return self.team in (team, "all")

    @torch.no_grad()
    def act(self, obs: np.ndarray) -> np.ndarray:
        """(n, 2) float64 actions in ``[-1, 1]`` of (n, D) scaled observations."""
        obs = np.asarray(obs, dtype=np.float32)
        if obs.ndim != 2 or obs.shape[1] != self.meta["obs_dim"]:
            raise ValueError(f"observations: expected (n, {self.meta['obs_dim']}), got "
                             f"{obs.shape}")
        mean = self.net(torch.from_numpy(obs))
        a = torch.tanh(mean) if self.meta["squash"] == "tanh" else mean.clamp(-1.0, 1.0)
        return a.double().numpy()

    __call__ = act

    # -- files ------------------------------------------------------------------------
    def save(self, path) -> Path:
        """Write ``path`` atomically (a temporary file renamed over it)."""
        buf = io.BytesIO()
        torch.save({"format": FORMAT, "meta": self.meta, "weights": self.net.state_dict()},
                   buf)
        path = Path(path)
        atomic_write(path, buf.getvalue())
        return path

    @classmethod
    def load(cls, path) -> "Policy":
        """Read a policy file, the ``policy.pt`` of a training directory, or a policy
        shipped with the package by its name (:func:`shipped`: ``hunt``, ``evade``,
        ``duel``) when no such file or directory exists.

        Raises
        ------
        ConfigError
            One line: the file is missing, not a policy, or damaged.
        """
        path = Path(path)
        if not path.exists() and str(path) in shipped():
            path = shipped()[str(path)]
        if path.is_dir():
            path = path / "policy.pt"
        if not path.is_file():
            raise ConfigError(f"policy {path}: no such file")
        try:
            data = torch.load(path, map_location="cpu", weights_only=True)
            if not isinstance(data, dict) or data.get("format") != FORMAT:
                raise ValueError("not a baitball policy file")
            meta = data["meta"]
            net = mlp(meta["obs_dim"], meta["hidden"], 2, meta["activation"])
            net.load_state_dict(data["weights"])
            if (meta["squash"] not in SQUASH or meta["team"] not in ("prey", "predators", "all")
                    or meta.get("action", "absolute") not in ACTIONS):
                raise ValueError("unknown squash, team or action")
        except Exception as exc:  # noqa: BLE001 - any failure is one line about the file
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise ConfigError(f"policy {path}: not a readable baitball policy "
                              f"({reason[:160]})") from None
        return cls(net, meta)


def from_sb3(model, meta: dict) -> Policy:
    """The deterministic actor of an SB3 PPO ``MlpPolicy`` as a :class:`Policy`.

    SB3's actor is ``mlp_extractor.policy_net`` (Linear + activation pairs) then
    ``action_net``; its Gaussian's mean, clipped to the action box, is the action.
    """
    pol = model.policy
    linears = [m for m in pol.mlp_extractor.policy_net if isinstance(m, nn.Linear)]
    act = next((name for name, k in ACTIVATIONS.items()
                if any(isinstance(m, k) for m in pol.mlp_extractor.policy_net)), "tanh")
    hidden = [m.out_features for m in linears]
    net = mlp(linears[0].in_features if linears else pol.action_net.in_features, hidden, 2, act)
    ours = [m for m in net if isinstance(m, nn.Linear)]
    for dst, src in zip(ours, linears + [pol.action_net]):
        dst.load_state_dict(src.state_dict())
    return Policy(net, {**meta, "obs_dim": ours[0].in_features, "hidden": hidden,
                        "activation": act, "squash": "clip"})


def policy_meta(task: str, team: str, obs: ObsSpec, **trained) -> dict:
    """The metadata of a policy of ``task`` for ``team`` (see :class:`Policy`)."""
    return {"task": task, "team": team,
            "obs": {"k_prey": obs.k_prey, "k_predators": obs.k_predators,
                    "radius": obs.radius, "k_obstacles": obs.k_obstacles}, **trained}


#: Where the package keeps its trained policies (``<task>.pt``, with the training's
#: ``<task>.curve.csv`` and ``<task>.train.json``)
SHIPPED = Path(__file__).resolve().parent.parent / "policies"


def shipped() -> dict[str, Path]:
    """The policies shipped with the package, by name."""
    return {p.stem: p for p in sorted(SHIPPED.glob("*.pt"))}
