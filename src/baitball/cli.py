"""The ``baitball`` command line.

Each command is a module of :mod:`baitball.commands` defining ``NAME``, ``HELP``,
``add_arguments(parser)`` and ``main(args) -> int``; this file only discovers and
dispatches them. Every failure ends with one line on stderr and an exit status, never a
traceback: 2 for bad input (configuration, arguments, unusable paths, unreadable files),
1 for a failure (a run that could not finish, a directory another command is writing, a
full disk), 130 for an interrupt (see :func:`main`).
"""

from __future__ import annotations

import argparse
import errno
import importlib
import os
import pkgutil
import signal
import sys
import warnings

# The kernels use no BLAS, and OpenBLAS's idle worker threads (numpy's and scipy's pools,
# both loaded) spin on the cores the episode runs on: a paper run takes some 12% longer
# with them. The command sets one thread before numpy loads, unless the user set it.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from . import __version__, commands
from .errors import (BusyError, ConfigError, RunDataError, RunError, StoreError, SweepError,
                     UsageError, printable)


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


#: errno values that mean the user's path cannot be used (bad input, status 2); any
#: other OS error (a full disk, an I/O error) is a failure (status 1)
_PATH_ERRNOS = {errno.EACCES, errno.EPERM, errno.EROFS, errno.ENAMETOOLONG, errno.ENOTDIR,
                errno.EISDIR, errno.ENOENT, errno.ELOOP, errno.EEXIST, errno.EXDEV,
                errno.ENOTEMPTY, errno.EINVAL, errno.EBUSY, errno.ETXTBSY}


#: Longest error line printed: every reader quotes values short (errors.short), and
#: this last guard keeps a value some reader quoted whole (a 2 MB row) off the terminal
MAX_LINE = 1000


def _say(line: str) -> None:
    line = printable(" ".join(line.split()))
    if len(line) > MAX_LINE:
        more = f"... ({len(line):,} characters in all)"
        line = line[:MAX_LINE - len(more)] + more
    try:
        print(line, file=sys.stderr, flush=True)
    except (OSError, ValueError):  # stderr closed too: nothing more to say
        pass


def _os_error(exc: OSError) -> str:
    where = exc.filename if exc.filename is not None else ""
    if exc.filename2 is not None:
        where = f"{where} -> {exc.filename2}"
    why = exc.strerror or str(exc) or type(exc).__name__
    return f"{where}: {why}" if where else why


#: errno values of a standard output that cannot take the command's lines: closed at
#: start (EBADF), opened for reading only (EBADF), its reader gone (EPIPE)
_LOST_ERRNOS = {errno.EBADF, errno.EPIPE}


class _GuardedOutput:
    """Standard output through a guard: a stream closed or broken under the command
    (``>&-``, ``1</dev/null``, ``| head``) swallows the rest of the output and records
    why, so the command ends with one line and status 1, not a traceback."""

    def __init__(self, stream):
        self._stream, self.lost = stream, None if stream is not None else "closed"
        self.command = "baitball"

    def _guard(self, call, *args):
        if self.lost is not None:
            return None
        try:
            return call(*args)
        except BrokenPipeError:
            self.lost = "broken pipe"
        except ValueError:  # a closed file object
            self.lost = "closed"
        except OSError as exc:
            if exc.errno not in _LOST_ERRNOS:
                raise  # a full disk is a failure of its own (status 1, its own line)
            self.lost = (exc.strerror or "not writable").lower()
        return None

    def write(self, text: str) -> int:
        if self._stream is not None:
            self._guard(self._stream.write, self._terminal_safe(text))
        return len(text)

    def _terminal_safe(self, text: str) -> str:
        """``text`` with its control characters escaped (a path or key of the user's
        cannot clear the screen), lines and tabs kept, and what the stream cannot
        encode (a file name of non-UTF-8 bytes, any non-ASCII under an ASCII locale)
        written as escapes."""
        text = "\n".join("\t".join(printable(part) for part in line.split("\t"))
                         for line in text.split("\n"))
        encoding = getattr(self._stream, "encoding", None) or "utf-8"
        try:
            return text.encode(encoding, "backslashreplace").decode(encoding)
        except LookupError:
            return text

    def flush(self) -> None:
        if self._stream is not None:
            self._guard(self._stream.flush)

    def isatty(self) -> bool:
        try:
            return self._stream is not None and self._stream.isatty()
        except (OSError, ValueError):
            return False

    def fileno(self) -> int:
        if self._stream is None:
            raise OSError(errno.EBADF, "standard output is closed")
        return self._stream.fileno()

    def __getattr__(self, name):  # encoding, errors, buffer...
        return getattr(self._stream, name)


def _silence_stdout() -> None:
    # the reader went away (| head): later writes and the exit's flush go nowhere
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno() if sys.stdout is not None else 1)
    except (OSError, ValueError, AttributeError):
        pass


def main(argv: list[str] | None = None) -> int:
    """Run one command; every failure ends as one line on stderr and an exit status:
    0 done, 1 failed (a run that could not finish, a busy directory, a full disk, an
    unexpected error), 2 bad input (configuration, arguments, paths, files), 130
    interrupted. ``BAITBALL_DEBUG=1`` lets an unexpected error's traceback through."""
    debug = bool(os.environ.get("BAITBALL_DEBUG"))
    out = _GuardedOutput(sys.stdout)
    sys.stdout, given = out, sys.stdout
    try:
        code = _main(argv, debug, out)
    except SystemExit:
        # argparse's --help and --version: help no one reads is nothing to report (its
        # usage errors go to stderr)
        if out.lost is not None:
            _silence_stdout()
        raise
    finally:
        sys.stdout = given
    if out.lost is not None:
        _silence_stdout()
        _say(f"{out.command}: error: output closed before the end (broken pipe)"
             if out.lost == "broken pipe" else f"{out.command}: error: standard output "
             f"not writable ({out.lost}); its lines are lost")
        return code or 1
    return code


def _main(argv, debug: bool, out: _GuardedOutput) -> int:
    name = "baitball"
    with warnings.catch_warnings():
        if not debug:  # a library's warning would break the one-line contract
            warnings.simplefilter("ignore")
        try:
            parser = build_parser()
            args = parser.parse_args(argv)
            name = out.command = f"baitball {args.command}"
            code = int(args._main(args) or 0)
            sys.stdout.flush()
            return code
        except (ConfigError, UsageError, StoreError, RunDataError) as exc:
            _say(f"{name}: error: {exc}")
            return 2
        except (RunError, BusyError) as exc:
            _say(f"{name}: error: {exc}")
            return 1
        except SweepError as exc:
            _say(f"{name}: failed: {exc}")
            return 1
        except MemoryError as exc:
            # numpy refuses an array larger than the machine at once: a team size problem
            detail = " ".join(str(exc).split()) or "no detail"
            _say(f"{name}: error: out of memory ({detail}); reduce prey.count, "
                 "predators.count or the number of episodes")
            return 2
        except KeyboardInterrupt as exc:
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # a second Ctrl-C: same status
            _say(f"{name}: {exc}" if str(exc) else f"{name}: interrupted")
            return 130
        except BrokenPipeError:
            _silence_stdout()
            _say(f"{name}: error: output closed before the end (broken pipe)")
            return 1
        except RecursionError:
            _say(f"{name}: error: an input nested too deeply")
            return 2
        except OSError as exc:
            _say(f"{name}: error: {_os_error(exc)}")
            return 2 if exc.errno in _PATH_ERRNOS else 1
        except Exception as exc:  # noqa: BLE001 - the outer layer: never a traceback
            if debug:
                raise
            _say(f"{name}: internal error: {type(exc).__name__}: {str(exc)[:300]} "
                 "(BAITBALL_DEBUG=1 shows the traceback)")
            return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
