"""The model's behaviours, each one small compiled function (numba).

numba caches each compiled function on disk, keyed by its own source file only: a
kernel that calls a behaviour of another file would keep running the old behaviour
after that file changed. So the cache lives in a directory named after a hash of every
compiled source (this package and :mod:`baitball.engine`); a change anywhere starts a
fresh cache. ``NUMBA_CACHE_DIR``, when set, is used as it is.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numba


def _cache_dir() -> Path:
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for package in ("models", "engine"):
        for f in sorted((root / package).glob("*.py")):
            h.update(f.name.encode())
            h.update(f.read_bytes())
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "baitball" / f"numba-{h.hexdigest()[:16]}"


if not os.environ.get("NUMBA_CACHE_DIR"):
    numba.config.CACHE_DIR = str(_cache_dir())


def cache_is_cold() -> bool:
    """No compiled code of this version on disk yet: the next kernel call compiles."""
    d = Path(numba.config.CACHE_DIR) if numba.config.CACHE_DIR else None
    return d is None or not any(d.rglob("*.nbi"))
