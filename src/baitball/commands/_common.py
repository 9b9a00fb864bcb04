"""Argument helpers shared by the commands."""

from __future__ import annotations

import argparse
import math
import os
import tempfile
from pathlib import Path

from ..errors import ConfigError, UsageError, directory_problem
from ..config import Config, load_config
from ..seeds import parse_seed
from ..storage import NAME_MAX


def add_config_arguments(p: argparse.ArgumentParser) -> None:
    """``--preset``, ``--config`` and ``--set``, the three layers of a configuration."""
    p.add_argument("--preset", default="paper", help="named preset (default: paper)")
    p.add_argument("--config", metavar="FILE", help="YAML or TOML file merged over the preset")
    p.add_argument("--set", metavar="KEY=VALUE", action="append", default=[], dest="overrides",
                   help="override one dotted key, e.g. --set prey.count=32 (repeatable)")


def config_from_args(args: argparse.Namespace) -> Config:
    return load_config(args.preset, args.config, args.overrides)


def number(kind=float, minimum: float = 0.0, strict: bool = True,
           maximum: float | None = None):
    """An argparse type: a finite ``kind`` above ``minimum`` (or at least it, if not
    strict), and at most ``maximum`` if given."""
    word = "an integer" if kind is int else "a number"
    bound = f"> {minimum:g}" if strict else f">= {minimum:g}"
    if maximum is not None:
        bound += f" and <= {maximum:g}"

    def parse(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {word}, got {text[:40]!r}") from None
        if not math.isfinite(value) or value < minimum or (strict and value == minimum) \
                or (maximum is not None and value > maximum):
            raise argparse.ArgumentTypeError(f"must be {bound}, got {text[:40]}")
        return value

    return parse


positive_int = number(int, 1, strict=False)
positive_float = number(float, 0.0)
#: A count of worker processes, batches, bins or repeats: at least 1, at most 4096
small_count = number(int, 1, strict=False, maximum=4096)


def seed_type(text: str) -> int:
    """An argparse type: a seed, any non-negative integer (:mod:`baitball.seeds`)."""
    try:
        return parse_seed(text)
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("--seed: ")) from None


def add_budget_arguments(p: argparse.ArgumentParser) -> None:
    """``--max-steps`` and ``--max-record-mb``: the budget checked before a run starts."""
    from ..recorder import MAX_RECORD_MB, MAX_STEPS
    p.add_argument("--max-steps", type=positive_int, default=MAX_STEPS, metavar="N",
                   help=f"refuse an episode of more than N steps, t_max / dt (default "
                   f"{MAX_STEPS:,})")
    p.add_argument("--max-record-mb", type=positive_float, default=MAX_RECORD_MB,
                   metavar="MB", help=f"refuse a recorded trajectory larger than MB in "
                   f"memory (default {MAX_RECORD_MB:,})")


def check_replaceable(out: Path, command: str, option: str = "--out") -> None:
    """Refuse to replace an existing directory that is not ``command``'s own.

    A command writes its directory whole, replacing the previous one: it may replace
    an empty directory, or one carrying its marker whose every file is as baitball wrote
    it (:func:`baitball.storage.replace_problem`); anything else is the user's and would
    be lost. Call it holding the directory's lock; the check is made again at the end.
    """
    from ..storage import replace_problem
    problem = replace_problem(out, command)
    if problem is not None:
        raise UsageError(f"{option} {out}: {problem}; the directory is replaced whole, so "
                         f"choose another {option} or move it away")


def add_force_argument(p: argparse.ArgumentParser) -> None:
    """``--force``: replace an existing output file baitball did not write."""
    p.add_argument("--force", action="store_true",
                   help="replace an existing output file that baitball did not write "
                   "(without it, such a file is refused)")


def output_dir(path: str | os.PathLike, option: str = "--out") -> Path:
    """Check that ``path`` can receive results before any work starts.

    The directory may exist (it is replaced whole, see :func:`check_replaceable`) or
    not (it is created, with its parents); a file in its place, a dangling symbolic
    link, a name too long, ``.`` or ``..``, or an unwritable location is refused. A
    symbolic link to a directory stands for that directory.
    """
    out = Path(path)
    if str(path) == "" or out.name in ("", ".", ".."):
        raise UsageError(f"{option} {path}: name a directory (not '.', '..' or '/')")
    for part in out.parts:
        if len(os.fsencode(part)) > NAME_MAX - 40:
            raise UsageError(f"{option} {out}: the name {part[:40]!r}... is too long "
                             f"(at most {NAME_MAX - 40} bytes)")
    if out.is_symlink():
        if not out.exists():
            raise UsageError(f"{option} {out}: a dangling symbolic link "
                             f"(to {os.readlink(out)})")
        out = Path(os.path.realpath(out))
    if out.exists() and not out.is_dir():
        raise UsageError(f"{option} {out}: exists and is not a directory")
    probe = out
    while not probe.exists():
        probe = probe.parent
    if not probe.is_dir():
        raise UsageError(f"{option} {out}: {probe} is not a directory")
    # the directory is replaced from beside it: its parent must take new entries
    _check_writable(out.parent if out.exists() else probe, f"{option} {out}")
    return out


def output_file(path: Path, option: str = "--out", command: str | None = None,
                force: bool = False) -> Path:
    """Check that the file ``path`` can be written (atomically, beside itself).

    With ``command``, an existing file baitball did not write there is refused unless
    ``force`` (:func:`baitball.storage.check_single_output`).
    """
    path = Path(path)
    if path.name in ("", ".", ".."):
        raise UsageError(f"{option} {path}: name a file")
    if len(os.fsencode(path.name)) > NAME_MAX - 40:
        raise UsageError(f"{option} {path}: the name is too long (at most "
                         f"{NAME_MAX - 40} bytes)")
    if path.is_dir():
        raise UsageError(f"{option} {path}: is a directory")
    if path.exists() and not path.is_file():
        # a device or a pipe: renaming over it would replace the device itself
        raise UsageError(f"{option} {path}: not a regular file")
    if path.is_symlink() and not path.exists():
        raise UsageError(f"{option} {path}: a dangling symbolic link")
    if not path.parent.is_dir():
        raise UsageError(f"{option} {path}: {path.parent} is not a directory")
    _check_writable(path.parent, f"{option} {path}")
    if command is not None:
        from ..storage import check_single_output
        check_single_output(path, command, force, option)
    return path


def _check_writable(directory: Path, what: str) -> None:
    """Refuse, naming ``what``, a ``directory`` that takes no new file."""
    try:
        with tempfile.TemporaryFile(dir=directory):
            pass
    except OSError as exc:
        raise UsageError(f"{what}: not writable ({exc.strerror or exc})") from None


def lock_if_inside(run_dir: Path, out: Path, command: str):
    """The run directory's lock: exclusive when ``out`` goes into it (a writer of the
    directory), else shared (a reader: no writer replaces the run while it reads)."""
    from ..storage import DirLock
    run_dir = Path(run_dir)
    if directory_problem(run_dir):
        raise UsageError(directory_problem(run_dir))
    inside = Path(os.path.realpath(Path(out).parent)) == Path(os.path.realpath(run_dir))
    return DirLock(run_dir, command, shared=not inside)


def input_dir(path: str | os.PathLike, needs: tuple[str, ...] = (),
              kind: str = "a run directory") -> Path:
    """A directory (``kind``) that must exist and hold the files ``needs``."""
    d = Path(path)
    if directory_problem(d, kind):
        raise UsageError(directory_problem(d, kind))
    for name in needs:
        if not (d / name).is_file():
            raise UsageError(f"{d}: has no {name}")
    return d
