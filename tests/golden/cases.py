"""The golden cases: configurations, seeds and how a run is fingerprinted.

A fingerprint is the sha256 of every State field (the alarm memory and the held noise
aside: they are the engine's internal layout, and what they hold reaches the other
fields one step later) after every step, chained over the episode, plus the same digest
at a few checkpoints so a mismatch says when the runs parted. ``generate.py`` writes ``golden.json`` from these;
``test_golden.py`` checks the engine against it.

Bit for bit holds on one platform: the C library's mathematical functions (glibc picks
them by the CPU's features) and the compilers' builds may part a run in the last bit
elsewhere. Each fingerprint therefore also keeps every vehicle's position at a few
steps as numbers, which the test compares within ``ATOL`` everywhere; the chains are
compared where ``platform()`` is the generating machine's.
"""

from __future__ import annotations

import hashlib
import platform as _platform
from pathlib import Path

import llvmlite
import numba
import numpy as np

from baitball.config import load_config

SEEDS = list(range(10))
CHECKPOINTS = (1, 2, 5, 10, 20, 50, 100, 200, 400)
#: checkpoints whose positions are kept as numbers, and the tolerance [m] they are held
#: to: a platform's last bits grow to some 1e-13 m by step 200, a change of the model
#: moves vehicles by millimetres within a few steps
POSITIONS = (10, 200)
ATOL = 1e-7
#: cases whose last bits grow into another trajectory by step 200 on another platform,
#: so that off the generating platform only their early positions (step 10) are held
#: to ``ATOL``: under the paper's own tracking law the runs of a second AMD EPYC, whose
#: CPU features differ, part from the golden ones by up to 0.11 m by step 200 (every
#: other case within 1e-10 m there)
CHAOTIC = ("paper-law",)
#: name -> overrides of the paper preset; each run for every seed in SEEDS
CASES = {
    "unicycle": [],
    "point-mass": ["sim.mode=point-mass"],
    "paper-law": ["controller.kind=paper"],
    "kanayama": ["controller.kind=kanayama"],
    "mixed-laws": ["controller.kind=kanayama", "controller.kind_predators=paper"],
    "rk4": ["vehicle.integrator=rk4"],
    "prey-uniform": ["sim.mode=point-mass", "prey.weights=uniform"],
    "prey-relative-degree": ["sim.mode=point-mass", "prey.weights=relative-degree"],
    "pred-uniform": ["sim.mode=point-mass", "predators.weights=uniform"],
    "pred-relative-degree": ["sim.mode=point-mass", "predators.weights=relative-degree"],
    "eq3": ["sim.mode=point-mass", "predators.estimator=eq3"],
    "c3-printed": ["sim.mode=point-mass", "predators.c3_rule=printed"],
    "c3-printed-unicycle": ["predators.c3_rule=printed"],
}
#: batches of 16 in one call, one fingerprint per row
BATCHES = {"batch-point-mass": ["sim.mode=point-mass"], "batch-unicycle": []}
BATCH_SEEDS = list(range(100, 116))
#: State fields left out of the fingerprint (see the module docstring)
INTERNAL = ("alarm_pos", "alarm_ttl", "alarm_key", "held_key", "held")
#: Fields added since the golden runs were made, constant in every case (the static
#: food): left out, so that the fingerprints still say the runs are the same bit for bit
ADDED = ("food", "detour", "msg", "bad", "heard")


def platform() -> str:
    """What a run's last bits depend on: the CPU and its features, the C library, and
    the builds of numpy, numba and llvmlite."""
    cpu = {}
    info = Path("/proc/cpuinfo")
    for line in info.read_text().splitlines() if info.exists() else []:
        key, _, value = line.partition(":")
        cpu.setdefault(key.strip(), value.strip())
    flags = hashlib.sha256(cpu.get("flags", "").encode()).hexdigest()[:12]
    return (f"{_platform.machine()} {cpu.get('model name', _platform.processor())} "
            f"flags {flags} {'-'.join(_platform.libc_ver())} numpy {np.__version__} "
            f"numba {numba.__version__} llvmlite {llvmlite.__version__}")


def config(overrides):
    return load_config("paper", overrides=list(overrides))


def _digest(st, b) -> bytes:
    h = hashlib.sha256()
    for name, a in sorted(st.arrays().items()):
        if name not in INTERNAL + ADDED:
            h.update(name.encode())
            h.update(np.ascontiguousarray(a[b]).tobytes())
    return h.digest()


def fingerprints(init, step, cfg, seeds, **kw):
    """Run ``seeds`` as one batch to the end; one fingerprint dict per seed."""
    eng, st = init(cfg, seeds, **kw)
    B = len(seeds)
    chain = [hashlib.sha256(_digest(st, b)) for b in range(B)]
    marks = [{} for _ in range(B)]
    where = [{} for _ in range(B)]
    while not st.done.all():
        was = st.done.copy()
        st = step(eng, st)
        for b in np.flatnonzero(~was):
            d = _digest(st, b)
            chain[b].update(d)
            n = int(st.steps[b])
            if n in CHECKPOINTS:
                marks[b][str(n)] = d.hex()[:16]
            if n in POSITIONS:
                where[b][str(n)] = np.round(st.pos[b], 10).tolist()
    out = []
    for b in range(B):
        out.append({"steps": int(st.steps[b]), "killed": int((~st.alive[b]).sum()),
                    "escaped": int(st.escaped[b].sum()), "t_end": float(st.t[b]),
                    "attacks": int(st.attacks[b]), "chain": chain[b].hexdigest(),
                    "checkpoints": marks[b], "positions": where[b]})
    return out
