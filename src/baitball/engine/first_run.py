"""The first run of a version: the kernels compiled on two cores at once.

numba compiles on one core, function by function, and keeps each compiled function in
its on-disk cache, where any process finds it. On a cold cache ``init`` calls
:func:`compile`: it starts a helper process that compiles the neighbour search and the
advance kernel (stepping a scratch episode), while this process compiles the decide
kernel for the argument types of the coming step (without running it). When the step
comes, the helper's kernels load from the cache. Only the time of the first run depends on it,
never a result: a kernel the helper has not finished is compiled here as usual.

The two processes compile a few small behaviours both (the vector helpers), always for
the same argument types: numba's cache keeps one entry per types, whoever writes it.
The fast backend only; the sparse backend compiles as it goes.
"""

from __future__ import annotations

import subprocess
import sys

import numba
import numpy as np

from . import entries, kernel, layout, neighbours
from .state import State

#: Longest wait for the helper [s]; then this process goes on and compiles what is left.
HELPER_TIMEOUT = 300.0


def compile(eng, st: State) -> None:
    """Compile the kernel of ``eng``'s steps on two cores (fast backend; see above)."""
    if eng.backend != "fast" or numba.config.DISABLE_JIT:
        return
    try:
        helper = subprocess.Popen(
            [sys.executable, "-c", HELPER.format(mode=eng.cfg.sim.mode)],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    except OSError:  # no process to spare: compile here, as the steps come
        return
    old, new = layout.groups(st), layout.groups(st)
    N, P = st.n_prey, st.mode.shape[1]
    noise = kernel.draws(eng._params, N, P, entries._NO_LISTS, np.zeros(1))
    _compile(kernel.decide_episode, 0, eng._params, eng._world, N, P, old, new,
             entries._NO_LISTS, noise)
    try:
        helper.wait(HELPER_TIMEOUT)
    except subprocess.TimeoutExpired:
        helper.kill()
        helper.wait()


#: The helper process: the default scenario in the run's mode (the argument types do not
#: depend on the sizes), whose own ``init`` starts no helper of its own.
HELPER = """
from baitball.engine import _ANNOUNCED, init
from baitball.engine.first_run import helper_side
from baitball.parameters import Config
_ANNOUNCED.append(True)
helper_side(*init(Config.model_validate({{"sim": {{"mode": {mode!r}}}}}), [0], backend="fast"))
"""


def helper_side(eng, st: State) -> None:
    """The helper's side: compile the neighbour search and the advance phases for the
    types of ``eng``'s steps from ``st``."""
    N, P = st.n_prey, st.mode.shape[1]
    p = eng._params
    _compile(neighbours.structures, N > entries.CELL_THRESHOLD, kernel.neighbour_radius(p),
             p.prey_r_d, p.predators_r_sense, st.pos[0, :N], st.alive[0], st.escaped[0],
             st.pos[0, N:], eng._world, False)
    g = layout.groups(st)
    _compile(kernel.advance_episode, 0, p, eng._world, N, P, eng.cfg.sim.mode == "unicycle",
             N > entries.CELL_THRESHOLD, g, g, entries._no_commands(st))


def _compile(kern, *args) -> None:
    # compile (or load) kern for the types of args, without running it
    kern.compile(tuple(numba.typeof(a) for a in args))
