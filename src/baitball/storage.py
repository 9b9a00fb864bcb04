"""Writing results safely: atomic files, atomic directories and one writer at a time.

Three helpers, used by every command that writes:

:func:`atomic_write`
    A file written to a temporary file beside it and renamed into place.
:class:`DirLock`
    A lock file beside a directory, ``.NAME.lock``, naming its holder (pid, host,
    command, start time). It is held with ``flock``, which the kernel releases when the
    holder dies however it dies, so a lock left by a dead holder is taken over safely:
    the next writer finds the file unlocked and makes it its own. A second writer of a
    held directory is refused with :class:`~baitball.errors.BusyError` naming the
    holder.
:func:`staged_dir`
    A directory written whole: the caller fills a staging directory beside the target
    (``.NAME.stage-XXXXXXXX``), which replaces the target in one step when the block
    ends (``renameat2(RENAME_EXCHANGE)`` where the kernel has it, else two renames that
    the next writer completes should it die between them). On any failure, an
    exception or an interrupt, the staging directory is removed and the target is
    exactly as it was. Leftovers of a writer killed by SIGKILL are removed by the next
    holder of the lock.

Only a lock holder may stage: ``with DirLock(out, "run"), staged_dir(out) as d: ...``.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import datetime as _dt
import errno
import fcntl
import hashlib
import json
import os
import secrets
import shutil
import socket
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

from .errors import BusyError, UsageError

__all__ = ["atomic_write", "DirLock", "staged_dir", "lock_path", "file_mode"]

#: Longest file name most file systems take (bytes)
NAME_MAX = 255


def file_mode(directory: bool = False) -> int:
    """Permissions of a new file (or directory) under the current umask."""
    mask = os.umask(0)
    os.umask(mask)
    return (0o777 if directory else 0o666) & ~mask


def atomic_write(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{_stem(path.name)}.",
                               suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, file_mode())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _stem(name: str) -> str:
    """``name`` short enough that ``.NAME.stage-XXXXXXXX`` stays a legal file name."""
    if len(name.encode()) <= NAME_MAX - 40:
        return name
    digest = hashlib.sha1(name.encode("utf-8", "surrogateescape")).hexdigest()[:12]
    return name.encode()[:NAME_MAX - 60].decode("utf-8", "ignore") + "~" + digest


def lock_path(target: Path) -> Path:
    """The lock file of directory ``target``: ``.NAME.lock`` beside it."""
    target = Path(target)
    return target.parent / f".{_stem(target.name)}.lock"


def _holder_text(fd: int) -> str:
    try:
        info = json.loads(os.pread(fd, 4096, 0).decode())
        since = str(info.get("since", "?"))
        return (f"baitball {info.get('command', '?')} (pid {info.get('pid', '?')} on "
                f"{info.get('host', '?')}, since {since})")
    except (OSError, ValueError, AttributeError):
        return "another process"


class DirLock:
    """Hold the lock of directory ``target`` (a context manager).

    Parameters
    ----------
    target : path-like
        The directory written (it need not exist; its parent is created).
    command : str
        The holder's command, named to a writer refused.

    Raises
    ------
    BusyError
        Another live process holds the lock (one line naming it).
    UsageError
        The lock file cannot be made (an unwritable place, a name too long...).
    """

    def __init__(self, target, command: str):
        self.target = Path(target)
        self.command = command
        self.path = lock_path(self.target)
        self.fd = -1

    def acquire(self) -> "DirLock":
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UsageError(f"{self.target}: cannot create {self.path.parent} "
                             f"({exc.strerror or exc})") from None
        for _ in range(100):
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
            except OSError as exc:
                raise UsageError(f"{self.target}: cannot lock ({exc.strerror or exc})") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _holder_text(fd)
                os.close(fd)
                raise BusyError(f"{self.target}: in use by {holder}; wait for it to "
                                "finish or choose another directory") from None
            except OSError as exc:
                os.close(fd)
                raise UsageError(f"{self.target}: cannot lock ({exc.strerror or exc})") from None
            # the file may have been removed by its last holder between our open and
            # flock: only the file still at the path is the lock
            try:
                same = os.stat(self.path).st_ino == os.fstat(fd).st_ino
            except FileNotFoundError:
                same = False
            if not same:
                os.close(fd)
                continue
            info = {"pid": os.getpid(), "host": socket.gethostname(), "command": self.command,
                    "since": _dt.datetime.now().isoformat(timespec="seconds")}
            try:
                os.ftruncate(fd, 0)
                os.pwrite(fd, (json.dumps(info) + "\n").encode(), 0)
            except OSError as exc:
                os.close(fd)
                raise UsageError(f"{self.target}: cannot lock ({exc.strerror or exc})") from None
            self.fd = fd
            _recover(self.target)
            return self
        raise BusyError(f"{self.target}: its lock keeps changing hands; try again")

    def release(self) -> None:
        if self.fd < 0:
            return
        try:
            os.unlink(self.path)  # while still holding it: see acquire
        except OSError:
            pass
        os.close(self.fd)
        self.fd = -1

    def __enter__(self) -> "DirLock":
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


# -- staging ----------------------------------------------------------------------------

def _siblings(target: Path, kind: str) -> list[Path]:
    prefix = f".{_stem(target.name)}.{kind}-"
    try:
        return [p for p in target.parent.iterdir() if p.name.startswith(prefix)]
    except OSError:
        return []


def _recover(target: Path) -> None:
    """Finish or undo what a writer killed mid-way left beside ``target`` (lock held)."""
    olds = _siblings(target, "old")
    if olds and not os.path.lexists(target):
        # killed between moving the old directory away and the new one in
        os.rename(olds.pop(), target)
    for p in olds + _siblings(target, "stage"):
        shutil.rmtree(p, ignore_errors=True)


_RENAME_EXCHANGE = 2
_libc = None


def _exchange(a: Path, b: Path) -> bool:
    """Swap ``a`` and ``b`` in one step; False where the system cannot."""
    global _libc
    if _libc is None:
        try:
            _libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
            _libc.renameat2  # noqa: B018 - glibc >= 2.28
        except (OSError, AttributeError):
            _libc = False
    if not _libc:
        return False
    AT_FDCWD = -100
    r = _libc.renameat2(AT_FDCWD, os.fsencode(a), AT_FDCWD, os.fsencode(b),
                        _RENAME_EXCHANGE)
    if r == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _commit(stage: Path, target: Path) -> None:
    if not os.path.lexists(target):
        os.rename(stage, target)
    elif _exchange(stage, target):
        shutil.rmtree(stage, ignore_errors=True)   # the old directory, now at stage
    else:
        old = target.parent / f".{_stem(target.name)}.old-{secrets.token_hex(4)}"
        os.rename(target, old)
        os.rename(stage, target)
        shutil.rmtree(old, ignore_errors=True)
    _fsync_dir(target.parent)


@contextmanager
def staged_dir(target) -> Iterator[Path]:
    """A staging directory that replaces ``target`` whole when the block ends.

    The caller must hold ``DirLock(target)``. On an exception (or an interrupt) the
    staging directory is removed and ``target`` is left as it was.
    """
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(dir=target.parent, prefix=f".{_stem(target.name)}.stage-"))
    try:
        os.chmod(stage, file_mode(directory=True))
        yield stage
        _commit(stage, target)
    except BaseException:
        shutil.rmtree(stage, ignore_errors=True)
        raise
