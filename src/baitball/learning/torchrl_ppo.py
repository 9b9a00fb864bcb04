"""PPO with TorchRL's components over :class:`~.torchrl_env.TeamEnv`: one shared policy.

>>> from baitball.learning.torchrl_ppo import train_torchrl
>>> policy = train_torchrl({"task": "evade", "num_episodes": 16}, steps=200_000, seed=0)
>>> policy.save("out/evade/policy.pt")

The loop is that of TorchRL's multi-agent PPO tutorial: a synchronous ``Collector``
(TorchRL's ``SyncDataCollector``) of ``frames_per_batch`` frames, GAE,
``epochs`` passes of ``ClipPPOLoss`` over shuffled minibatches. A *frame* is one step
of one episode, its ``A`` learners together (TorchRL's count; :mod:`.sb3` counts each
learner's step). Parameter sharing: the actor is one MLP applied to every learner's
observation (``D -> 4``, then ``NormalParamExtractor``: the ``loc`` and ``scale`` of a
``TanhNormal`` over the action box), the critic one MLP ``D -> 1`` of the same
observation (IPPO's decentralised critic).

- **Episode ends** are per learner: the tutorial's root ``done`` and ``terminated``
  expanded to the agents' shape, and besides a learner's episode ends in the step that
  takes it out of the game (``mask`` False after it), *terminated* (no bootstrap) unless
  the episode was truncated at ``sim.t_max`` in that step (bootstrapped from the last
  observation). Each later masked step is an episode of one step, as in :mod:`.team`.
- **Groups**: the env is built with ``groups="one"``, every learner in ``"agents"``.
- **Masked learners** are left out of every loss term: ``ClipPPOLoss`` is built with
  ``reduction="none"`` and :func:`masked_loss` averages each term over the learners in
  the game (``("agents", "mask")`` at the step's root) only, so the objective, the
  entropy bonus and the value loss are means over those learners.
- **Export.** The returned :class:`~.policy.Policy` is the deterministic actor: its net
  ``mlp(D, hidden, 2)`` takes the actor's hidden layers and the ``loc`` rows of its last
  layer (the first two: ``NormalParamExtractor`` splits the outputs in halves, ``loc``
  first), ``squash = "tanh"``. ``TanhNormal``'s deterministic sample is ``tanh(loc)``
  clamped to ``1 - eps`` (float32), the same action to 1.2e-7.
- **Seeds.** ``seed`` seeds torch (a forked generator: the caller's is left alone) and
  the env (``TeamEnv.set_seed``): on one machine and thread count the same seed gives
  the same learning curve, bit for bit, whatever ``callback`` draws from torch.
"""

from __future__ import annotations

import torch
from tensordict.nn import NormalParamExtractor, TensorDictModule
from torchrl.collectors import Collector
from torchrl.modules import ProbabilisticActor, TanhNormal
from torchrl.objectives import ClipPPOLoss, ValueEstimators

from .policy import Policy, mlp, policy_meta
from .torchrl_env import GROUP, TeamEnv

ACTIVATION = "tanh"


def make_actor(env: TeamEnv, hidden=(64, 64)) -> ProbabilisticActor:
    """The shared stochastic actor: a ``TanhNormal`` over ``[-1, 1]^2`` per learner."""
    net = torch.nn.Sequential(mlp(env.team.obs_dim, hidden, 4, ACTIVATION),
                              NormalParamExtractor())
    module = TensorDictModule(net, in_keys=[(GROUP, "observation")],
                              out_keys=[(GROUP, "loc"), (GROUP, "scale")])
    return ProbabilisticActor(
        module, in_keys=[(GROUP, "loc"), (GROUP, "scale")], out_keys=[env.action_key],
        spec=env.full_action_spec_unbatched[env.action_key], distribution_class=TanhNormal,
        distribution_kwargs={"low": -1.0, "high": 1.0}, return_log_prob=True)


def make_critic(env: TeamEnv, hidden=(64, 64)) -> TensorDictModule:
    """The shared critic: each learner's value from its own observation."""
    return TensorDictModule(mlp(env.team.obs_dim, hidden, 1, ACTIVATION),
                            in_keys=[(GROUP, "observation")],
                            out_keys=[(GROUP, "state_value")])


def actor_mlp(actor: ProbabilisticActor) -> torch.nn.Sequential:
    """The ``mlp(D, hidden, 4)`` inside :func:`make_actor`'s actor."""
    return actor.module[0].module[0]


def export_policy(actor: ProbabilisticActor, meta: dict) -> Policy:
    """The deterministic actor as a :class:`~.policy.Policy` (module docstring: Export)."""
    src = actor_mlp(actor)
    linears = [m for m in src if isinstance(m, torch.nn.Linear)]
    hidden = [m.out_features for m in linears[:-1]]
    net = mlp(linears[0].in_features, hidden, 2, ACTIVATION)
    ours = [m for m in net if isinstance(m, torch.nn.Linear)]
    with torch.no_grad():
        for dst, lin in zip(ours[:-1], linears[:-1]):
            dst.load_state_dict(lin.state_dict())
        ours[-1].weight.copy_(linears[-1].weight[:2])
        ours[-1].bias.copy_(linears[-1].bias[:2])
    return Policy(net, {**meta, "obs_dim": ours[0].in_features, "hidden": hidden,
                        "activation": ACTIVATION, "squash": "tanh"})


def make_loss(env: TeamEnv, actor, critic, *, gamma: float = 0.99, lmbda: float = 0.95,
              clip_epsilon: float = 0.2, entropy_coeff: float = 1e-4) -> ClipPPOLoss:
    """``ClipPPOLoss`` on the agents' keys, GAE its value estimator, unreduced (each
    learner's terms, for :func:`masked_loss`)."""
    loss = ClipPPOLoss(actor, critic, clip_epsilon=clip_epsilon,
                       entropy_coeff=entropy_coeff, normalize_advantage=False,
                       reduction="none")
    loss.set_keys(reward=env.reward_key, action=env.action_key,
                  value=(GROUP, "state_value"), done=(GROUP, "done"),
                  terminated=(GROUP, "terminated"))
    loss.make_value_estimator(ValueEstimators.GAE, gamma=gamma, lmbda=lmbda)
    return loss


LOSSES = ("loss_objective", "loss_critic", "loss_entropy")


def masked_loss(loss: ClipPPOLoss, td) -> dict:
    """The terms of :func:`make_loss`'s ``loss`` on ``td``, each the mean over the
    learners in the game only (module docstring: Masked learners)."""
    out = loss(td)
    mask = td.get((GROUP, "mask"))
    n = mask.sum().clamp_min(1)
    return {k: torch.where(mask, out[k].reshape(mask.shape), 0.0).sum() / n for k in LOSSES}


def agent_ends(data) -> None:
    """Write ``("next", "agents", "done" | "terminated")`` (B, T, A, 1) into collected
    ``data``: the root flags expanded, and the step a learner leaves the game (module
    docstring: Episode ends)."""
    shape = data.get_item_shape(("next", GROUP, "reward"))
    nxt = data.get("next")
    left = ~nxt.get((GROUP, "mask")).unsqueeze(-1)
    done = nxt.get("done").unsqueeze(-1).expand(shape) | left
    terminated = (nxt.get("terminated").unsqueeze(-1).expand(shape)
                  | (left & ~nxt.get("truncated").unsqueeze(-1).expand(shape)))
    nxt.set((GROUP, "done"), done)
    nxt.set((GROUP, "terminated"), terminated)


def train_torchrl(team_kwargs: dict, steps: int, seed: int, *, hidden=(64, 64),
                  frames_per_batch: int | None = None, lr: float = 3e-4, epochs: int = 4,
                  minibatch: int | None = None, gamma: float = 0.99, lmbda: float = 0.95,
                  clip_epsilon: float = 0.2, entropy_coeff: float = 1e-4,
                  max_grad_norm: float = 1.0, torch_threads: int | None = 1,
                  callback=None, meta: dict | None = None) -> Policy:
    """Train a shared policy with PPO on :class:`~.torchrl_env.TeamEnv` (module docstring).

    Parameters
    ----------
    team_kwargs : dict
        :class:`~.torchrl_env.TeamEnv`'s arguments (``task``, ``num_episodes``,
        ``config``, ``overrides``, ``rewards``, ``obs``).
    steps : int
        Frames to collect in all (rounded up to whole batches).
    seed : int
        Seeds torch and the episodes.
    hidden : sequence of int
        The hidden layers of the actor and of the critic.
    frames_per_batch : int, optional
        Frames a batch, a multiple of ``num_episodes`` (``B``); default ``128 * B``.
    lr, epochs, gamma, lmbda, clip_epsilon, entropy_coeff, max_grad_norm
        Adam's step size, passes over a batch, discount, GAE's lambda, PPO's clip, the
        entropy bonus's weight, the gradient norm's bound.
    minibatch : int, optional
        Frames a minibatch (default a quarter of a batch).
    torch_threads : int or None
        torch's intra-op threads while training, restored after (None: leave them).
        One by default: networks this small gain nothing from more, and on a busy
        machine a second thread can make each layer many times slower.
    meta : dict, optional
        Over the policy's metadata (:func:`~.policy.policy_meta`).
    callback : callable, optional
        ``callback(step_count, mean_train_reward, policy)`` after each batch's update:
        the frames so far, the batch's mean reward a learner-step over the learners in
        the game, and the current :class:`~.policy.Policy`.

    Returns
    -------
    Policy
        The deterministic actor after the last batch.
    """
    env = TeamEnv(**team_kwargs, groups="one")
    B = env.team.B
    frames_per_batch = int(frames_per_batch or 128 * B)
    if frames_per_batch % B:
        raise ValueError(f"frames_per_batch: must be a multiple of num_episodes ({B}), "
                         f"got {frames_per_batch}")
    minibatch = int(minibatch or max(frames_per_batch // 4, 1))
    n_batches = max(-(-int(steps) // frames_per_batch), 1)
    meta = {**policy_meta(env.team.task.name, env.team.task.learners, env.team.core.obs_spec,
                          action=env.team.action, interface="torchrl", algo="ppo",
                          seed=int(seed)), **(meta or {})}
    threads = torch.get_num_threads()
    try:
        with torch.random.fork_rng(devices=[]):
            if torch_threads is not None:
                torch.set_num_threads(int(torch_threads))
            torch.manual_seed(seed)
            env.set_seed(seed)
            actor, critic = make_actor(env, hidden), make_critic(env, hidden)
            loss = make_loss(env, actor, critic, gamma=gamma, lmbda=lmbda,
                             clip_epsilon=clip_epsilon, entropy_coeff=entropy_coeff)
            optim = torch.optim.Adam(loss.parameters(), lr)
            collector = Collector(env, actor, frames_per_batch=frames_per_batch,
                                  total_frames=n_batches * frames_per_batch, device="cpu")
            try:
                policy = _learn(collector, actor, loss, optim, meta, epochs, minibatch,
                                max_grad_norm, callback)
            finally:
                collector.shutdown()
    finally:
        torch.set_num_threads(threads)
    return policy


def _learn(collector, actor, loss, optim, meta, epochs, minibatch, max_grad_norm,
           callback) -> Policy:
    """The PPO updates over the collector's batches; the last batch's policy."""
    frames, policy = 0, None
    for data in collector:
        agent_ends(data)
        with torch.no_grad():
            loss.value_estimator(data, params=loss.critic_network_params,
                                 target_params=loss.target_critic_network_params)
        flat = data.reshape(-1)
        n = flat.numel()
        for _ in range(epochs):
            order = torch.randperm(n)
            for i in range(0, n, minibatch):
                out = masked_loss(loss, flat[order[i:i + minibatch]])
                optim.zero_grad()
                sum(out.values()).backward()
                torch.nn.utils.clip_grad_norm_(loss.parameters(), max_grad_norm)
                optim.step()
        collector.update_policy_weights_()
        frames += n
        mask = data.get((GROUP, "mask"))
        reward = data.get(("next", GROUP, "reward"))[..., 0]
        mean_reward = float(reward[mask].mean()) if mask.any() else 0.0
        policy = export_policy(actor, {**meta, "steps": frames})
        if callback is not None:   # whatever it draws from torch, the curve is the same
            rng = torch.get_rng_state()
            callback(frames, mean_reward, policy)
            torch.set_rng_state(rng)
    return policy
