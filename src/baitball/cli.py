"""The ``baitball`` command line.

Each command is a module of :mod:`baitball.commands` defining ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``main(args) -> int``; this file only discovers and
dispatches them. Expected failures (bad configuration, unusable paths) end with one
line on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys

# The kernels use no BLAS, and OpenBLAS's idle worker threads (numpy's and scipy's pools,
# both loaded) spin on the cores the episode runs on: a paper run takes some 12% longer
# with them. The command sets one thread before numpy loads, unless the user set it.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from . import __version__, commands
from .errors import ConfigError, UsageError


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, no usage dump
        self.exit(2, f"{self.prog}: error: {message}\n")


def _command_modules():
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda m: m.name):
        if not info.name.startswith("_"):
            yield importlib.import_module(f"{commands.__name__}.{info.name}")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="baitball", description="A UAV swarm under attack by a pod of "
                     "cooperating predator UAVs: simulate, control, analyse.")
    parser.add_argument("--version", action="version", version=f"baitball {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for mod in _command_modules():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_main=mod.main)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args._main(args) or 0)
    except (ConfigError, UsageError) as exc:
        print(f"baitball {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except MemoryError as exc:
        # numpy refuses an array larger than the machine at once: a team size problem
        detail = " ".join(str(exc).split()) or "no detail"
        print(f"baitball {args.command}: error: out of memory ({detail}); reduce "
              "prey.count, predators.count or the number of episodes", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"baitball {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
