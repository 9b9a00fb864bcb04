"""The model's behaviours, each one small compiled function (numba).

numba caches each compiled function on disk, keyed by its own source file only: a
kernel that calls a behaviour of another file would keep running the old behaviour
after that file changed. So the cache lives in a directory named after a hash of every
compiled source (this package and :mod:`baitball.engine`); a change anywhere starts a
fresh cache. The cache is the user's (``XDG_CACHE_HOME`` or ``~/.cache``); when that cannot be
written (a read-only or missing home), a directory of the user's in the temporary
directory (:func:`_cache_dir`). ``NUMBA_CACHE_DIR``, when set, is used as it is.

Reference counts: a compiled function that takes arrays counts a reference to each on
entry and drops it on return (atomic operations), unless it is a leaf, one that calls no
other compiled function with arrays; then LLVM removes the pair. So a behaviour called
in a loop is kept a leaf: the small helpers it calls with arrays are inlined
(``inline="always"``: ``planar.find`` and ``sort_small``, ``prey.nearest_threat`` and
``alarm_sources``, ``estimation.held_noise``, ``obstacles.count``), and the kernel calls
the obstacles' functions only when there are obstacles (without, each returns its input).
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

import numba


def _version_name() -> str:
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for package in ("models", "engine"):
        for f in sorted((root / package).glob("*.py")):
            h.update(f.name.encode())
            h.update(f.read_bytes())
    return f"numba-{h.hexdigest()[:16]}"


def _writable(d: Path) -> bool:
    """Whether ``d`` exists or can be made, and takes a new file."""
    try:
        d.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=d):
            pass
        return True
    except OSError:
        return False


def _cache_dir() -> Path:
    """The first writable of: the user's cache (``XDG_CACHE_HOME``, else
    ``~/.cache``), a directory of this user's in the temporary directory, a fresh
    temporary directory. numba refuses to compile a cached function at all when its
    cache cannot be written, so a user without a writable home still runs."""
    name = _version_name()
    candidates = []
    try:
        base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
        candidates.append(Path(base) / "baitball" / name)
    except (RuntimeError, KeyError):  # no home directory to find
        pass
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    candidates.append(Path(tempfile.gettempdir()) / f"baitball-{uid}" / name)
    for d in candidates:
        if _writable(d):
            return d
    return Path(tempfile.mkdtemp(prefix="baitball-numba-"))


if not os.environ.get("NUMBA_CACHE_DIR"):
    numba.config.CACHE_DIR = str(_cache_dir())


def cache_is_cold() -> bool:
    """No compiled step of this version on disk yet: the next kernel call compiles. The
    step's decide kernel is looked for, not any compiled code: a ufunc of the model
    (``events.in_play``) compiles and caches itself when it is imported."""
    d = Path(numba.config.CACHE_DIR) if numba.config.CACHE_DIR else None
    return d is None or not any(d.rglob("*decide_episode*.nbi"))
