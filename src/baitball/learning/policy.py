"""A learned team policy as a small file: the actor's network and what it was trained on.

A :class:`Policy` maps a learner's scaled observation (:mod:`.team`) to its action in
``[-1, 1]^2``, deterministically (the mean of the learned distribution, squashed as the
learner squashed it: clipped for SB3's Gaussian, ``tanh`` for TorchRL's TanhNormal).
The file (``policy.pt``) holds the network's weights and a metadata dict: the task,
the team it flies, the observation options, the interface and algorithm, the training
seed and steps. It is read with ``torch.load(weights_only=True)``: tensors and plain
values only, nothing executed.

A policy file is read within bounds (:func:`read_policy_file`), so that a small hostile
file cannot take the process's memory: the file at most :data:`MAX_POLICY_BYTES`, a zip
archive of at most :data:`MAX_MEMBERS` members whose sizes, declared and as
decompressed, add up to at most :data:`MAX_POLICY_BYTES`; the metadata is validated by
a schema (:class:`PolicyMeta`: types, ranges, known keys, an ``obs_dim`` equal to the
observation layout's) before any network is built, and the weights must have exactly
the network's names and shapes.
"""

from __future__ import annotations

import io
import zipfile
from pathlib import Path
from typing import Literal, Optional, Union

import numpy as np
import torch
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator
from torch import nn

from ..config import format_error
from ..envs.observations import MAX_NEIGHBOURS, ObsSpec
from ..errors import ConfigError, short
from ..storage import atomic_write
from . import decisions as decisions_mod

FORMAT = "baitball-policy/1"
ACTIVATIONS = {"tanh": nn.Tanh, "relu": nn.ReLU}
SQUASH = ("clip", "tanh")
#: Largest policy file, and most bytes its members may hold once decompressed
#: (a shipped policy takes 33 kB at most)
MAX_POLICY_BYTES = 64 << 20
#: Most members of a policy file's archive (a policy has a dozen)
MAX_MEMBERS = 256
#: Most hidden layers, widest layer and most weights of a policy's network
MAX_LAYERS, MAX_WIDTH, MAX_PARAMETERS = 16, 4096, 16_000_000


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True, allow_inf_nan=False,
                              frozen=True)


class ObsMeta(_Strict):
    """The observation options of a policy (:class:`~baitball.envs.observations.ObsSpec`)."""

    k_prey: int = Field(ge=0, le=MAX_NEIGHBOURS)
    k_predators: int = Field(ge=0, le=MAX_NEIGHBOURS)
    radius: Optional[float] = Field(None, gt=0, le=1e6)
    k_obstacles: Optional[int] = Field(None, ge=0, le=MAX_NEIGHBOURS)


class PolicyMeta(_Strict):
    """The metadata of a policy file, validated before a network is built from it."""

    task: str = Field(min_length=1, max_length=64)
    team: Literal["prey", "predators", "all"]
    obs: ObsMeta
    obs_dim: int = Field(ge=1)
    hidden: list[int] = Field(max_length=MAX_LAYERS)
    activation: Literal["tanh", "relu"]
    squash: Literal["clip", "tanh"]
    action: Literal["residual", "absolute"] = "absolute"
    interface: Optional[str] = Field(None, max_length=64)
    algo: Optional[str] = Field(None, max_length=64)
    seed: Optional[int] = Field(None, ge=0, lt=2 ** 64)
    steps: Optional[int] = Field(None, ge=0, lt=2 ** 63)
    #: the team's learned decisions (:mod:`.decisions`): configuration values it flies with
    decisions: Optional[dict[str, Union[float, str]]] = Field(None, max_length=64)

    @model_validator(mode="after")
    def _sizes(self) -> "PolicyMeta":
        if self.decisions:
            decisions_mod.check(self.decisions, self.team)
        for i, h in enumerate(self.hidden):
            if not 1 <= h <= MAX_WIDTH:
                raise ValueError(f"hidden.{i}: a layer of {h} units, not within 1..{MAX_WIDTH}")
        dim = ObsSpec(**self.obs.model_dump()).dim
        if self.obs_dim != dim:
            raise ValueError(f"obs_dim: {self.obs_dim}, but the observation layout of obs "
                             f"has {dim} values")
        sizes = [self.obs_dim, *self.hidden, 2]
        n = sum((a + 1) * b for a, b in zip(sizes, sizes[1:]))
        if n > MAX_PARAMETERS:
            raise ValueError(f"hidden: a network of {n:,} weights, more than "
                             f"{MAX_PARAMETERS:,}")
        return self


def _member_bytes(zf: zipfile.ZipFile, info: zipfile.ZipInfo, budget: int) -> bytes:
    """A member decompressed, refusing more than ``budget`` bytes whatever its header
    declares (a header may lie; the stream is cut at the budget)."""
    with zf.open(info) as f:
        data = f.read(budget + 1)
    if len(data) > budget:
        raise ValueError(f"its members hold more than {MAX_POLICY_BYTES >> 20} MB")
    return data


def read_policy_file(path: Path) -> dict:
    """The ``torch.load`` of a policy file, read within the bounds of the module
    docstring: the archive is checked and decompressed here, then handed to torch
    rewritten with its members stored as they are, so that torch allocates nothing the
    bounds did not admit. ValueError, one line, otherwise."""
    size = path.stat().st_size
    if size > MAX_POLICY_BYTES:
        raise ValueError(f"a file of {size / 2**20:,.0f} MB, more than a policy may be "
                         f"({MAX_POLICY_BYTES >> 20} MB)")
    with path.open("rb") as f:
        raw = f.read(MAX_POLICY_BYTES + 1)
    if not zipfile.is_zipfile(io.BytesIO(raw)):
        raise ValueError("not a zip archive (a policy file is torch's zip format)")
    out = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(raw)) as zf, \
            zipfile.ZipFile(out, "w", zipfile.ZIP_STORED) as copy:
        infos = zf.infolist()
        if len(infos) > MAX_MEMBERS:
            raise ValueError(f"an archive of {len(infos):,} members, more than {MAX_MEMBERS}")
        declared = sum(i.file_size for i in infos)
        if declared > MAX_POLICY_BYTES:
            raise ValueError(f"its members declare {declared / 2**20:,.0f} MB, more than "
                             f"{MAX_POLICY_BYTES >> 20} MB")
        left = MAX_POLICY_BYTES
        for info in infos:
            data = _member_bytes(zf, info, left)
            left -= len(data)
            copy.writestr(info.filename, data)
    out.seek(0)
    return torch.load(out, map_location="cpu", weights_only=True)


def check_weights(weights, meta: PolicyMeta) -> None:
    """The weights must be the network's: the same names, shapes, floats, finite."""
    sizes = [meta.obs_dim, *meta.hidden, 2]
    want = {}
    for i, (a, b) in enumerate(zip(sizes, sizes[1:])):
        want[f"{2 * i}.weight"], want[f"{2 * i}.bias"] = (b, a), (b,)
    if not isinstance(weights, dict) or not all(isinstance(k, str) for k in weights):
        raise ValueError("weights: expected a mapping of names to tensors")
    extra = sorted(set(weights) - set(want))
    missing = sorted(set(want) - set(weights))
    if extra or missing:
        which = f"unknown {short(extra[0])}" if extra else f"missing {missing[0]}"
        raise ValueError(f"weights: {which} (the network of hidden {meta.hidden} has "
                         f"{', '.join(want)})")
    for k, shape in want.items():
        w = weights[k]
        if not isinstance(w, torch.Tensor) or not w.is_floating_point():
            raise ValueError(f"weights.{k}: expected a tensor of floats")
        if tuple(w.shape) != shape:
            raise ValueError(f"weights.{k}: expected shape {shape} (from obs_dim and "
                             f"hidden), got {tuple(w.shape)}")
        if not bool(torch.isfinite(w).all()):
            raise ValueError(f"weights.{k}: holds NaN or infinite values")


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
        (``interface``, ``algo``, ``seed``, ``steps``); optionally ``decisions``, the
        values of its team's free parameters it flies with (:mod:`.decisions`,
        :meth:`configure`).
    """

    def __init__(self, net: nn.Sequential, meta: dict):
        self.net, self.meta = net.eval(), dict(meta)

    @property
    def team(self) -> str:
        return self.meta["team"]

    @property
    def obs_spec(self) -> ObsSpec:
        return ObsSpec(**self.meta["obs"])

    def env_options(self) -> dict:
        """The options of an environment of :mod:`baitball.envs` in which this policy
        flies as it was trained: its learners, its action convention, its observation
        layout, its decisions as ``section__key`` settings
        (``parallel_env(**policy.env_options())``; then ``policy.act(obs)`` on the
        stacked observations gives the actions, docs/learning.md)."""
        o = self.meta["obs"]
        return {"learners": self.team, "action_mode": self.meta.get("action", "absolute"),
                "k_prey": o["k_prey"], "k_predators": o["k_predators"],
                "obs_radius": o["radius"], "k_obstacles": o["k_obstacles"],
                **{k.replace(".", "__"): v for k, v in self.decisions.items()}}

    @property
    def decisions(self) -> dict:
        """The team's learned decisions (:mod:`.decisions`; empty for most policies)."""
        return dict(self.meta.get("decisions") or {})

    def configure(self, cfg):
        """``cfg`` with this policy's decisions set: the configuration its team flies in
        (``cfg`` itself for a policy without decisions)."""
        return decisions_mod.apply(cfg, self.decisions)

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

    @classmethod
    def zero(cls, meta: dict) -> "Policy":
        """A policy whose every action is 0, a linear network of zero weights: with
        ``residual`` actions, the paper's flight bit for bit; the policy of a learner of
        decisions alone (``meta["decisions"]``)."""
        net = mlp(meta["obs_dim"], [], 2)
        for p in net.parameters():
            nn.init.zeros_(p)
        return cls(net, {**meta, "hidden": [], "activation": "tanh", "squash": "clip"})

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
        """Read a policy file, a training directory's chosen checkpoint (``best.pt``,
        else ``policy.pt``, the latest), or a policy shipped with the package by its
        name (:func:`shipped`: ``hunt``, ``evade``, ``duel``) when no such file or
        directory exists.

        Raises
        ------
        ConfigError
            One line: the file is missing, not a policy, or damaged.
        """
        path = Path(path)
        if not path.exists() and str(path) in shipped():
            path = shipped()[str(path)]
        if path.is_dir():
            path = path / "best.pt" if (path / "best.pt").is_file() else path / "policy.pt"
        if not path.is_file():
            raise ConfigError(f"policy {path}: no such file")
        try:
            data = read_policy_file(path)
            if not isinstance(data, dict) or data.get("format") != FORMAT:
                raise ValueError("not a baitball policy file")
            extra = sorted(map(str, set(data) - {"format", "meta", "weights"}))
            if extra:
                raise ValueError(f"unknown entry {short(extra[0])}")
            if not isinstance(data.get("meta"), dict):
                raise ValueError("meta: expected a mapping")
            try:
                meta = PolicyMeta.model_validate(data["meta"])
            except ValidationError as exc:
                raise ValueError(format_error(exc, "meta.")) from None
            check_weights(data.get("weights"), meta)
            net = mlp(meta.obs_dim, meta.hidden, 2, meta.activation)
            net.load_state_dict(data["weights"])
        except MemoryError:
            raise ConfigError(f"policy {path}: not a readable baitball policy (too large "
                              "to load)") from None
        except Exception as exc:  # noqa: BLE001 - any failure is one line about the file
            text = " ".join(str(exc).split())
            reason = text[:200] if text else type(exc).__name__
            raise ConfigError(f"policy {path}: not a readable baitball policy "
                              f"({reason})") from None
        return cls(net, meta.model_dump(exclude_unset=True))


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
