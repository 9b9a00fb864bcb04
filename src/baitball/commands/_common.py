"""Argument helpers shared by the commands."""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from pathlib import Path

from ..errors import UsageError
from ..config import Config, load_config


def add_config_arguments(p: argparse.ArgumentParser) -> None:
    """``--preset``, ``--config`` and ``--set``, the three layers of a configuration."""
    p.add_argument("--preset", default="paper", help="named preset (default: paper)")
    p.add_argument("--config", metavar="FILE", help="YAML or TOML file merged over the preset")
    p.add_argument("--set", metavar="KEY=VALUE", action="append", default=[], dest="overrides",
                   help="override one dotted key, e.g. --set prey.count=32 (repeatable)")


def config_from_args(args: argparse.Namespace) -> Config:
    return load_config(args.preset, args.config, args.overrides)


def number(kind=float, minimum: float = 0.0, strict: bool = True):
    """An argparse type: a finite ``kind`` above ``minimum`` (or at least it, if not strict)."""
    word = "an integer" if kind is int else "a number"
    bound = f"> {minimum:g}" if strict else f">= {minimum:g}"

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {word}, got {text!r}") from None
        if not math.isfinite(value) or value < minimum or (strict and value == minimum):
            raise argparse.ArgumentTypeError(f"must be {bound}, got {text}")
        return value

    return parse


positive_int = number(int, 1, strict=False)
positive_float = number(float, 0.0)
seed_type = number(int, 0, strict=False)


def output_dir(path: str | os.PathLike) -> Path:
    """Check that ``path`` can receive results before any work starts.

    The directory may exist (its files are replaced one by one, atomically) or not
    (it is created, with its parents); a file in its place or an unwritable location
    is refused.
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a directory")
    probe = out
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise UsageError(f"--out {out}: {probe} is not a directory")
    try:
        with tempfile.TemporaryFile(dir=probe):
            pass
    except OSError as exc:
        raise UsageError(f"--out {out}: not writable ({exc.strerror or exc})") from None
    return out


def input_dir(path: str | os.PathLike, needs: tuple[str, ...] = ()) -> Path:
    """A run directory that must exist and hold the files ``needs``."""
    d = Path(path)
    if not d.is_dir():
        raise UsageError(f"{d}: not a run directory")
    for name in needs:
        if not (d / name).is_file():
            raise UsageError(f"{d}: has no {name}")
    return d
