"""numba's own ``np.random.Generator`` support against :mod:`baitball.streams`.

``python benchmarks/generator_vs_streams.py [--quick]``

numba compiles functions that take a ``numpy.random.Generator`` and draw numpy's
numbers from it. :mod:`baitball.streams` instead reimplements PCG64 and numpy's
ziggurat so that one compiled call draws a step's normals for a whole batch from a
``(B, 4)`` array of generator states. This measures, per step, ``B`` episodes each
drawing ``N = 600`` standard normals (the paper scenario's draws per step):

(a) ``streams.fill_rows(states, out)``: one compiled call for the batch;
(b) a Python loop over the episodes, one ``@njit`` call each taking that episode's
    ``Generator`` and filling its row;
(c) a Python loop ``out[b] = g.standard_normal(N)`` (plain numpy), and
    (c') the same with ``g.standard_normal(out=out[b])`` (no allocation);
(d) one ``@njit`` call taking every episode's ``Generator`` at once, in a
    ``numba.typed.List`` and in a tuple, where numba accepts them.

It also checks that (a), (b) and (d) give numpy's numbers bit for bit, and prints
microseconds per step and each ratio to (a). Single-threaded throughout (``fill_rows``
is a serial loop).
"""

from __future__ import annotations

import statistics
import sys
import time

import numba
import numpy as np
from numba import njit
from numba.typed import List

from baitball import streams

N = 600  # standard normals an episode draws per step
SEED = 12345


@njit(nogil=True)
def fill_one(g, row):
    """Row ``row`` from the Generator ``g`` (numba's Generator support)."""
    for i in range(row.shape[0]):
        row[i] = g.standard_normal()


@njit(nogil=True)
def fill_all(gens, out):  # not cached, so the tuple's compile times below are real
    """Row ``b`` of ``out`` from ``gens[b]``, every episode in one call."""
    for b in range(out.shape[0]):
        g = gens[b]
        for i in range(out.shape[1]):
            out[b, i] = g.standard_normal()


def generators(batch: int) -> list[np.random.Generator]:
    """One PCG64 generator per episode, as the engine spawns them."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence(SEED).spawn(batch)]


def expected(batch: int, steps: int) -> np.ndarray:
    """numpy's own draws, (steps, batch, N)."""
    gens = generators(batch)
    return np.stack([np.stack([g.standard_normal(N) for g in gens]) for _ in range(steps)])


# -- the ways of drawing one step, each (setup(batch) -> state, step(state, out)) ----------

def _a_setup(batch):
    return streams.states(generators(batch))


def _a_step(s, out):
    streams.fill_rows(s, out)


def _b_step(gens, out):
    for b, g in enumerate(gens):
        fill_one(g, out[b])


def _c_step(gens, out):
    for b, g in enumerate(gens):
        out[b] = g.standard_normal(N)


def _c2_step(gens, out):
    for b, g in enumerate(gens):
        g.standard_normal(out=out[b])


def _d_list_setup(batch):
    return List(generators(batch))


def _d_tuple_setup(batch):
    return tuple(generators(batch))


def _d_step(gens, out):
    fill_all(gens, out)


WAYS = {  # key: (column, description, setup, step)
    "a": ("(a)", "streams.fill_rows, one call", _a_setup, _a_step),
    "b": ("(b)", "loop of njit(Generator) calls", generators, _b_step),
    "c": ("(c)", "loop of g.standard_normal(N)", generators, _c_step),
    "c2": ("(c')", "loop of g.standard_normal(out=row)", generators, _c2_step),
    "d_list": ("(d) List", "njit(typed.List of Generators), one call", _d_list_setup, _d_step),
    "d_tuple": ("(d) tuple", "njit(tuple of Generators), one call", _d_tuple_setup, _d_step),
}


def check(key: str, batch: int, steps: int = 3) -> str:
    """'' when the way gives numpy's numbers bit for bit over ``steps`` steps, else why not."""
    _, _, setup, step = WAYS[key]
    try:
        state = setup(batch)
        got = np.empty((steps, batch, N))
        for k in range(steps):
            step(state, got[k])
    except Exception as exc:  # numba refuses the argument type: report, go on
        lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
        why = lines[1] if len(lines) > 1 and lines[0].startswith("Failed in") else \
            (lines[0] if lines else "")
        return f"{type(exc).__name__}: {why}"[:160]
    want = expected(batch, steps + 1)
    if not np.array_equal(got, want[:steps]):
        return "numbers differ from numpy's"
    if key != "a":  # the Generators themselves moved on: Python draws the next step
        after = np.stack([g.standard_normal(N) for g in state])
        if not np.array_equal(after, want[steps]):
            return "the Python-side Generators did not advance"
    return ""


def timing(key: str, batch: int, budget: float, repeats: int = 5) -> float:
    """Median over ``repeats`` of the seconds one step takes (each repeat ~budget s)."""
    _, _, setup, step = WAYS[key]
    state, out = setup(batch), np.empty((batch, N))
    step(state, out)  # compiled already; warm caches
    t0, calls = time.perf_counter(), 0
    while time.perf_counter() - t0 < budget / 10 or calls < 2:
        step(state, out)
        calls += 1
    per = (time.perf_counter() - t0) / calls
    n = max(1, int(budget / per))
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            step(state, out)
        samples.append((time.perf_counter() - t0) / n)
    return statistics.median(samples)


def main() -> int:
    quick = "--quick" in sys.argv
    batches = (1, 64) if quick else (1, 64, 1024)
    budget = 0.05 if quick else 0.4
    print(f"numpy {np.__version__}, numba {numba.__version__}; {N} standard normals per "
          f"episode per step; median of 5; one thread")
    status = {key: check(key, 4) for key in WAYS}  # also compiles every njit function
    for key, why in status.items():
        col, desc = WAYS[key][:2]
        print(f"  {col:10s} {desc:42s} {'numpy bit for bit' if not why else 'no: ' + why}")
    works = [k for k in WAYS if not status[k]]
    notes = []
    print("\nus per step (ratio to (a))")
    print(f"{'B':>6} " + " ".join(f"{WAYS[k][0]:>19s}" for k in works))
    for batch in batches:
        cells = {}
        for key in works:
            # a tuple's type holds its length: each B is a new compile, timed here
            t0 = time.perf_counter()
            why = check(key, batch, steps=1)
            first = time.perf_counter() - t0
            if key == "d_tuple":
                notes.append(f"(d) tuple, B = {batch}: " + (
                    f"first call, compiling for this B, {first:.1f} s" if not why else f"refused: {why}"))
            if why:
                cells[key] = "n/a"
            else:
                cells[key] = timing(key, batch, budget)
        a = cells["a"]
        row = [c if isinstance(c, str) else f"{1e6 * c:9.1f} ({c / a:5.2f}x)"
               for c in cells.values()]
        print(f"{batch:>6} " + " ".join(f"{c:>19s}" for c in row))
    print()
    for note in notes:
        print(note)
    print("\nonce per batch, not per step: the (B, 4) states of (a), the typed.List of (d)")
    for batch in batches:
        gens = generators(batch)
        once = {}
        for name, make in (("states", streams.states), ("typed.List", List)):
            t0 = time.perf_counter()
            make(gens)
            once[name] = time.perf_counter() - t0
        print(f"{batch:>6}  states {1e6 * once['states']:9.1f} us   "
              f"typed.List {1e6 * once['typed.List']:9.1f} us")
    return 0


if __name__ == "__main__":
    sys.exit(main())
