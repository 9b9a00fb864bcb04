"""The state of a batch of episodes: plain arrays with a leading batch axis ``B``.

Vehicles (prey first, then predators) share the pose arrays, so the navigation, reference
and control layers run over all ``M = N + P`` vehicles at once; ``pos[:, :N]`` are the
prey, ``pos[:, N:]`` the predators. Group arrays carry the behaviour's memory.

=================  ===============  =====================================================
field              shape            meaning (MODEL.md symbol)
=================  ===============  =====================================================
t                  (B,)             time [s]
steps              (B,)             navigation steps taken
done               (B,)             episode finished (frozen from then on)
end_reason         (B,)             0 running, 1 resolved, 2 t_max
pos                (B, M, 2)        vehicle positions x
theta              (B, M)           headings theta
vel                (B, M, 2)        achieved velocity over the last step
vel_cmd            (B, M, 2)        desired velocity v of the navigation layer
ref                (B, M, 4)        each vehicle's reference, its virtual leader
                                    (MODEL.md §2): x_r, y_r, theta_d, omega_d
err_pos, err_head  (B, M)           RMS tracking error over the last step's sub-steps
track_sq           (B, M, 2)        running sums of squared position / heading error
track_n            (B, M)           number of sub-steps in those sums
alive              (B, N)           prey not killed
escaped            (B, N)           prey that left the arena
kill_time          (B, N)           time of the kill (NaN if alive)
killer             (B, N)           predator that killed it (-1 if alive)
escape_time        (B, N)           time of the escape (NaN if not escaped)
w                  (B, N, 2)        food estimate w_k (ATC)
vg                 (B, N, 2)        school velocity estimate v^g_k (ATC)
alarm_key          (B, C)           the alarm memory as a list: ``k * P + p`` of each
                                    entry, prey k's knowledge of predator p (ascending,
                                    -1 after the last); C = N * P on the fast backend,
                                    grown as needed on the sparse one
alarm_pos          (B, C, 2)        that predator's last known position, own or alarm
alarm_ttl          (B, C)           remaining life of that knowledge [s]
mode               (B, P)           predator state S0..S3, RETURN (int8)
t_entered          (B, P)           time the state was entered
c2                 (B, P)           encircle direction (+1 counter-clockwise)
target             (B, P)           prey of interest (-1 none)
trap               (B, P)           outlier trapped in S2 (-1 none)
wp                 (B, P, 2)        node-of-interest estimate w_l (paper eq. 3)
vw                 (B, P, 2)        its velocity estimate v_w
xg                 (B, P, 2)        centre-of-gravity estimate x^g_l (ATC)
vs                 (B, P, 2)        the school's velocity as predator l sees it (x^g_l's)
xm                 (B, N, 2)        the pod's track of each prey: its measured positions,
                                    averaged and adapted (the outlier and target tests)
food               (B, 2)           the food's position w_o (it may move, docs/model.md §7)
detour             (B, M)           side each vehicle goes round the obstacles near it:
                                    +1 counter-clockwise, -1 clockwise, 0 none near
msg                (B, H, M, 4)     the networks' messages of the last H steps (H: the
                                    longest delay + 1; docs/model.md §9): prey psi of
                                    w_k and v^g_k, predators psi of x^g and position
bad                (B, M)           receiver in a bad burst (Gilbert-Elliott)
heard              (B, P, P, 2)     where predator k last heard predator l was (its own
                                    position for l = k): its ring slot and turn use it
held_key           (B, D)           the last step's measurements as a list: the key of
                                    each observer-target pair (``estimation.held_key``;
                                    ascending, -1 after the last); D = N + P + 2 N P on
                                    the fast backend, grown as needed on the sparse one
held               (B, D, 4)        the noise each holds in its window and the window
                                    (``sim.noise_hold``, ``estimation.held_noise``)
home               (B, P, 2)        start positions, where predators return
kills              (B, P)           kills by each predator in the last step
rr                 (B,)             round-robin pointer of the next attacker
attacks            (B,)             attacks started
=================  ===============  =====================================================
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..models.events import END_REASONS, RESOLVED, RUNNING, T_MAX  # noqa: F401


@dataclass
class State:
    """Arrays of a batch of episodes; see the module docstring for shapes."""

    n_prey: int
    t: np.ndarray
    steps: np.ndarray
    done: np.ndarray
    end_reason: np.ndarray
    pos: np.ndarray
    theta: np.ndarray
    vel: np.ndarray
    vel_cmd: np.ndarray
    ref: np.ndarray
    err_pos: np.ndarray
    err_head: np.ndarray
    track_sq: np.ndarray
    track_n: np.ndarray
    alive: np.ndarray
    escaped: np.ndarray
    kill_time: np.ndarray
    killer: np.ndarray
    escape_time: np.ndarray
    w: np.ndarray
    vg: np.ndarray
    alarm_pos: np.ndarray
    alarm_ttl: np.ndarray
    mode: np.ndarray
    t_entered: np.ndarray
    c2: np.ndarray
    target: np.ndarray
    trap: np.ndarray
    wp: np.ndarray
    vw: np.ndarray
    xg: np.ndarray
    home: np.ndarray
    kills: np.ndarray
    rr: np.ndarray
    attacks: np.ndarray
    alarm_key: np.ndarray
    vs: np.ndarray
    xm: np.ndarray
    food: np.ndarray
    detour: np.ndarray
    msg: np.ndarray
    bad: np.ndarray
    heard: np.ndarray
    held_key: np.ndarray
    held: np.ndarray

    @property
    def batch(self) -> int:
        return self.t.shape[0]

    @property
    def prey_pos(self) -> np.ndarray:
        return self.pos[:, : self.n_prey]

    @property
    def pred_pos(self) -> np.ndarray:
        return self.pos[:, self.n_prey:]

    def arrays(self) -> dict[str, np.ndarray]:
        """The array fields by name."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)
                if f.name != "n_prey" and getattr(self, f.name) is not None}

    def copy(self) -> "State":
        """A deep copy (every array copied)."""
        return State(n_prey=self.n_prey, **{k: a.copy() for k, a in self.arrays().items()})

    def row(self, b: int) -> "State":
        """Episode ``b`` as a batch of one (copies)."""
        return State(n_prey=self.n_prey,
                     **{k: a[b:b + 1].copy() for k, a in self.arrays().items()})


@dataclass
class Actions:
    """External commands for some vehicles, replacing their built-in behaviour.

    Attributes
    ----------
    mask : (B, M) bool
        Vehicles (prey first, then predators) that follow these commands.
    velocity : (B, M, 2), optional
        Desired velocity ``v`` for the navigation layer, fed through the same
        reference and controller as the built-in behaviours; clipped to the group's
        ``v_max``.
    inputs : (B, M, 2), optional
        Raw unicycle inputs ``(u1, u2)`` held over the step (unicycle mode only),
        saturated to the vehicle limits. Takes precedence over ``velocity``.
    """

    mask: np.ndarray
    velocity: np.ndarray | None = None
    inputs: np.ndarray | None = None


@dataclass
class Decision:
    """What the navigation layer decided in one step, before anything moves.

    ``memory`` holds the new values of the behaviours' State fields (estimates,
    alarms, predator states); ``v_cmd`` (B, M, 2) the desired velocities of every
    vehicle; ``active`` (B, N) the prey in play at the start of the step.
    """

    memory: dict
    v_cmd: np.ndarray
    active: np.ndarray


def alarm_table(key: np.ndarray, pos: np.ndarray, ttl: np.ndarray, n_prey: int,
                n_pred: int) -> tuple[np.ndarray, np.ndarray]:
    """The alarm list (``alarm_key, alarm_pos, alarm_ttl``) as tables by prey and
    predator: ``pos (B, N, P, 2)`` and ``ttl (B, N, P)``, zero where nothing is known."""
    B = key.shape[0]
    tab_pos, tab_ttl = np.zeros((B, n_prey * n_pred, 2)), np.zeros((B, n_prey * n_pred))
    rows, cols = np.nonzero(key >= 0)
    tab_pos[rows, key[rows, cols]] = pos[rows, cols]
    tab_ttl[rows, key[rows, cols]] = ttl[rows, cols]
    return tab_pos.reshape(B, n_prey, n_pred, 2), tab_ttl.reshape(B, n_prey, n_pred)
