"""Writing results safely: atomic files, atomic directories, provenance and locks.

:func:`atomic_write`
    A file written to a temporary file beside it (a unique name, created with
    ``O_EXCL``), flushed to disk and renamed into place.
:class:`DirLock`
    A lock file beside a directory, ``.NAME.lock``, naming its holder (pid, host,
    command, start time) and the temporary names it made. It is held with ``flock``,
    which the kernel releases when the holder dies however it dies, so a lock left by
    a dead holder is taken over safely: the next writer finds the file unlocked, makes
    it its own and removes the temporary directories the dead holder named in it, and
    nothing else. A writer holds it exclusively, a reader (``shared=True``) with
    others; a writer of a held directory is refused with
    :class:`~baitball.errors.BusyError` naming the holder. The lock file is opened
    without following a symbolic link.
:func:`staged_dir`
    A directory written whole: the caller fills a staging directory beside the target
    (``.NAME.stage-XXXXXXXX``), which replaces the target in one step when the block
    ends (``renameat2(RENAME_EXCHANGE)`` where the kernel has it, else two renames that
    the next writer completes should it die between them). On any failure, an
    exception or an interrupt, the staging directory is removed and the target is
    exactly as it was. The directory gets a **marker**, :data:`MARKER`, naming the
    command, a run id and the version, and the size and SHA-256 of every file written;
    an existing target is replaced only when everything in it is proven baitball's
    (see :func:`replace_problem`), checked again at the moment of the switch.
:func:`single_output`
    One output file (a page, a clip, a JSON report) written whole, with a **sidecar**,
    ``.NAME.baitball``, recording the command and the file's size and SHA-256: an
    existing file is replaced only when its sidecar proves it is the one baitball wrote.

:class:`Ground`
    The directories a transaction stands on, held open and checked before it
    publishes: one removed or replaced meanwhile is reported, never made again.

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
import stat
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

from .errors import BusyError, RunError, UsageError

__all__ = ["atomic_write", "DirLock", "staged_dir", "single_output", "lock_path",
           "file_mode", "MARKER", "read_marker", "write_marker", "replace_problem",
           "check_marked_files", "output_is_ours", "check_single_output", "held_lock",
           "Ground", "read_regular", "named"]

#: Longest file name most file systems take (bytes)
NAME_MAX = 255
#: The marker of a directory baitball wrote whole (in the directory)
MARKER = ".baitball.json"
#: The sidecar of an output file: ``.NAME`` + this, beside it
SIDECAR = ".baitball"
_MARKER_FORMAT = 1
_CHUNK = 1 << 20


def file_mode(directory: bool = False) -> int:
    """Permissions of a new file (or directory) under the current umask."""
    mask = os.umask(0)
    os.umask(mask)
    return (0o777 if directory else 0o666) & ~mask


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _temp_file(directory: Path, name: str, suffix: str = ".tmp") -> tuple[int, Path]:
    """A new file of a unique name beside ``name`` (``O_EXCL``: never someone else's)."""
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=f".{_stem(name)}.", suffix=suffix)
    return fd, Path(tmp)


def atomic_write(path: Path, data: bytes, mode: int | None = None) -> None:
    """Write ``data`` to ``path`` through a temporary file, ``fsync`` and a rename.

    ``mode`` is the new file's permissions (default: those of the file replaced, else
    the umask's). On any failure the temporary file is removed and ``path`` is as it was.
    """
    path = Path(path)
    fd, tmp = _temp_file(path.parent, path.name)
    try:
        try:
            _write_all(fd, data)
            os.fsync(fd)
        finally:
            os.close(fd)
        if mode is None:
            try:
                st = os.stat(path)
                mode = stat.S_IMODE(st.st_mode) if stat.S_ISREG(st.st_mode) else None
            except OSError:
                mode = None
        os.chmod(tmp, file_mode() if mode is None else mode)
        os.replace(tmp, path)
    except OSError as exc:
        _unlink(tmp)
        raise named(exc, path, tmp) from None
    except BaseException:
        _unlink(tmp)
        raise
    _fsync_dir(path.parent)


class Ground:
    """The directories (and the lock file) a transaction stands on, each held open from
    the moment it is added: while it is open its inode cannot be reused, so a directory
    removed (and perhaps made again under the same name) is told from the one added.

    :meth:`check` raises :class:`~baitball.errors.RunError`, one line naming the
    directory, when one was removed or replaced since: a lost directory is reported,
    never silently made again.
    """

    def __init__(self):
        self._held: list[tuple[Path, int, Path, bool]] = []

    def add(self, path, name=None, fd: int | None = None) -> "Ground":
        """Hold ``path`` (a directory, or the file open as ``fd``, not closed here);
        ``name`` is what a failed check names (default ``path``)."""
        path = Path(path)
        name = path if name is None else name
        if fd is None:
            try:
                fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)
            except FileNotFoundError:
                raise self._lost(name) from None
            self._held.append((path, fd, name, True))
        else:
            self._held.append((path, fd, name, False))
        return self

    @staticmethod
    def _lost(name) -> RunError:
        return RunError(f"{name}: removed or replaced while the command ran; nothing "
                        "was written")

    def check(self) -> None:
        """Raise :class:`~baitball.errors.RunError` if an entry was lost since added."""
        for path, fd, name, _ in self._held:
            held = os.fstat(fd)
            try:
                now = os.stat(path)  # a link to a directory stands for it
            except OSError:
                raise self._lost(name) from None
            if held.st_nlink == 0 or (now.st_dev, now.st_ino) != (held.st_dev, held.st_ino):
                raise self._lost(name)

    def close(self) -> None:
        """Let go of the directories held (not of a lock file)."""
        for _, fd, _, owned in self._held:
            if owned:
                os.close(fd)
        self._held = []

    def __enter__(self) -> "Ground":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def named(exc: OSError, path, temporary=None) -> OSError:
    """``exc`` naming ``path`` when it names no file (a write or a flush that fails,
    ``ENOSPC``, ``EIO``, names none, and the line would not say where), or names the
    ``temporary`` file or directory standing for ``path`` (a name the user never gave)."""
    where = exc.filename
    if where is not None and temporary is not None and not isinstance(where, int):
        where, tmp = os.fsdecode(where), os.fsdecode(temporary)
        if where == tmp or where.startswith(tmp + os.sep):
            where = os.fsdecode(path) + where[len(tmp):]
    elif where is None:
        where = os.fsdecode(path)
    if where == exc.filename:
        return exc
    return OSError(exc.errno, exc.strerror or str(exc), where)


def read_regular(path, limit: int, error: type[Exception] = UsageError,
                 what: str = "this file") -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them: the one reader
    of the files a command is given (a table, a manifest, a summary).

    A FIFO or a device (``/dev/zero``: read for ever, or until memory runs out), or a
    file of more than ``limit`` bytes, is refused before anything is read; opening never
    waits for a FIFO's writer.

    Raises
    ------
    error
        One line naming the file and the problem (``what`` names the kind of file).
    """
    path = Path(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as exc:
        raise error(f"{path}: cannot read ({exc.strerror or exc})") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise error(f"{path}: not a regular file")
        if st.st_size > limit:
            raise error(f"{path}: too large for {what} (over {limit:,} bytes)")
        chunks, n = [], 0
        while n <= limit:
            chunk = os.read(fd, min(_CHUNK, limit + 1 - n))
            if not chunk:
                break
            chunks.append(chunk)
            n += len(chunk)
    except OSError as exc:
        raise error(f"{path}: cannot read ({exc.strerror or exc})") from None
    finally:
        os.close(fd)
    if n > limit:  # grown while read
        raise error(f"{path}: too large for {what} (over {limit:,} bytes)")
    return b"".join(chunks)


def _unlink(p: Path) -> None:
    try:
        os.unlink(p)
    except OSError:
        pass


def _stem(name: str) -> str:
    """``name`` short enough that ``.NAME.stage-XXXXXXXX`` stays a legal file name."""
    raw = os.fsencode(name)  # a name of any bytes (not UTF-8: surrogate escapes)
    if len(raw) <= NAME_MAX - 40:
        return name
    digest = hashlib.sha1(raw).hexdigest()[:12]
    return raw[:NAME_MAX - 60].decode("utf-8", "ignore") + "~" + digest


def lock_path(target: Path) -> Path:
    """The lock file of directory ``target``: ``.NAME.lock`` beside it."""
    target = Path(target)
    return target.parent / f".{_stem(target.name)}.lock"


def _read_lock(fd: int) -> dict | None:
    """The lock file's record; None for an empty file; raises ValueError if foreign."""
    raw = os.pread(fd, 1 << 16, 0)
    if not raw.strip():
        return None
    info = json.loads(raw.decode())
    if not isinstance(info, dict) or "pid" not in info or "command" not in info:
        raise ValueError("not a lock record")
    return info


def _holder_text(fd: int) -> str:
    try:
        info = _read_lock(fd) or {}
        since = str(info.get("since", "?"))
        return (f"baitball {info.get('command', '?')} (pid {info.get('pid', '?')} on "
                f"{info.get('host', '?')}, since {since})")
    except (OSError, ValueError, AttributeError):
        return "another process"


#: The locks this process holds, by the real path of their directory
_HELD: dict[str, "DirLock"] = {}


def _key(p: Path) -> str:
    return os.path.realpath(p)


def held_lock(target) -> "DirLock | None":
    """The exclusive lock this process holds on ``target`` or on a directory above it."""
    p = Path(_key(Path(target)))
    for q in (p, *p.parents):
        lock = _HELD.get(str(q))
        if lock is not None and not lock.shared:
            return lock
    return None


class DirLock:
    """Hold the lock of directory ``target`` (a context manager).

    Parameters
    ----------
    target : path-like
        The directory written (it need not exist; its parent is created).
    command : str
        The holder's command, named to a writer refused and in the directory's marker.
    shared : bool
        A reader's lock: held with other readers, never with a writer. Where the lock
        file cannot be made (a read-only location, where nobody writes either) a
        reader goes on without it.

    Raises
    ------
    BusyError
        Another live process holds the lock (one line naming it).
    UsageError
        The lock file cannot be made or is not a lock (a symbolic link, a file of
        someone else's, an unwritable place, a name too long...).
    """

    def __init__(self, target, command: str, shared: bool = False):
        self.target = Path(target)
        self.command = command
        self.shared = shared
        self.path = lock_path(self.target)
        self.fd = self.target_fd = -1
        self.info: dict[str, Any] = {}

    def _open(self) -> int | None:
        flags = os.O_RDWR | os.O_CREAT | os.O_CLOEXEC | os.O_NOFOLLOW
        try:
            return os.open(self.path, flags, 0o666)
        except OSError as exc:
            if exc.errno == errno.ELOOP:
                raise UsageError(f"{self.target}: its lock file {self.path} is a symbolic "
                                 "link; it is never followed, remove it") from None
            if self.shared and exc.errno in (errno.EACCES, errno.EROFS, errno.EPERM):
                if not os.path.lexists(self.path):
                    return None  # nobody can write beside it either
                try:  # another user's lock: a reader's flock needs no write access
                    return os.open(self.path, os.O_RDONLY | os.O_CLOEXEC | os.O_NOFOLLOW)
                except OSError:
                    pass
            raise UsageError(f"{self.target}: cannot lock ({exc.strerror or exc})") from None

    def acquire(self) -> "DirLock":
        """Take the lock (see the class); the directory, when it exists, is held open
        for :meth:`ground` from now on."""
        self._take()
        if self.fd >= 0:
            try:
                self.target_fd = os.open(self.target, os.O_RDONLY | os.O_DIRECTORY
                                         | os.O_CLOEXEC)
            except OSError:
                self.target_fd = -1  # made later, or replaced whole: not ground
        return self

    def _take(self) -> None:
        if not self.shared:
            try:
                self.path.parent.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise UsageError(f"{self.target}: cannot create {self.path.parent} "
                                 f"({exc.strerror or exc})") from None
        elif not self.path.parent.is_dir():
            return
        for _ in range(100):
            fd = self._open()
            if fd is None:
                return
            try:
                st = os.fstat(fd)
                if not stat.S_ISREG(st.st_mode):
                    raise UsageError(f"{self.target}: its lock file {self.path} is not a "
                                     "regular file; remove it")
                if st.st_nlink > 1:  # a hard link: writing the record would write there
                    raise UsageError(f"{self.target}: its lock file {self.path} has other "
                                     "names (a hard link to a file of someone else's?); "
                                     "remove it")
                fcntl.flock(fd, (fcntl.LOCK_SH if self.shared else fcntl.LOCK_EX)
                            | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _holder_text(fd)
                os.close(fd)
                raise BusyError(f"{self.target}: in use by {holder}; wait for it to "
                                "finish or choose another directory") from None
            except OSError as exc:
                os.close(fd)
                raise UsageError(f"{self.target}: cannot lock ({exc.strerror or exc})") from None
            except BaseException:
                os.close(fd)
                raise
            # the file may have been removed by its last holder between our open and
            # flock: only the file still at the path is the lock
            try:
                same = os.stat(self.path, follow_symlinks=False).st_ino == st.st_ino
            except FileNotFoundError:
                same = False
            if not same:
                os.close(fd)
                continue
            try:
                previous = _read_lock(fd)
            except (OSError, ValueError, UnicodeDecodeError):
                os.close(fd)
                raise UsageError(f"{self.target}: {self.path} is not a baitball lock file "
                                 "(a file of someone else's?); move it away") from None
            self.fd = fd
            if self.shared:
                _HELD.setdefault(_key(self.target), self)
                return
            self.info = {"pid": os.getpid(), "host": socket.gethostname(),
                         "command": self.command,
                         "since": _dt.datetime.now().isoformat(timespec="seconds"),
                         "stages": [], "olds": []}
            try:
                self._save()
            except OSError as exc:
                os.close(fd)
                self.fd = -1
                raise UsageError(f"{self.target}: cannot lock ({exc.strerror or exc})") from None
            _HELD[_key(self.target)] = self
            if previous:
                _recover(self.path.parent, previous)
            return
        raise BusyError(f"{self.target}: its lock keeps changing hands; try again")

    def ground(self, within=None) -> Ground:
        """A :class:`Ground` holding the lock file (one no longer at its path means its
        directory was removed or replaced under the holder) and, when ``within`` is the
        locked directory, that directory as it was when the lock was taken."""
        ground = Ground()
        if self.fd >= 0:
            ground.add(self.path, self.path.parent, fd=self.fd)
        if self.target_fd >= 0 and within is not None and _key(within) == _key(self.target):
            ground.add(self.target, fd=self.target_fd)
        return ground

    def _save(self) -> None:
        data = (json.dumps(self.info) + "\n").encode()
        # no fsync: the record serves a holder killed (the page cache outlives it); a
        # crash of the machine loses the staging names, and leaves only leftovers
        os.ftruncate(self.fd, 0)
        if os.pwrite(self.fd, data, 0) != len(data):
            raise OSError(errno.EIO, "short write of the lock record", str(self.path))

    def note(self, kind: str, path: Path, target: Path | None = None) -> None:
        """Record a temporary name this holder made (``stages``) or a directory it moved
        aside (``olds``, with its ``target``), so that the next holder may finish or
        undo what a killed holder left: nothing else is ever removed."""
        base = _key(self.path.parent)
        rel = os.path.relpath(_key(path), base)
        entry = rel if target is None else [rel, os.path.relpath(_key(target), base)]
        self.info[kind].append(entry)
        self._save()

    def forget(self, kind: str, path: Path) -> None:
        rel = os.path.relpath(_key(path), _key(self.path.parent))
        self.info[kind] = [e for e in self.info[kind]
                           if (e if isinstance(e, str) else e[0]) != rel]
        self._save()

    def release(self) -> None:
        if self.fd < 0:
            return
        if _HELD.get(_key(self.target)) is self:
            del _HELD[_key(self.target)]
        try:
            if self.shared:
                # a reader removes the file only when nobody else holds it and it
                # names no one (it is the file this reader made)
                fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                if _read_lock(self.fd) is None:
                    os.unlink(self.path)
            else:
                os.unlink(self.path)  # while still holding it: see acquire
        except (OSError, ValueError, UnicodeDecodeError):
            pass
        os.close(self.fd)
        self.fd = -1
        if self.target_fd >= 0:
            os.close(self.target_fd)
            self.target_fd = -1

    def __enter__(self) -> "DirLock":
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


# -- recovery -----------------------------------------------------------------------------

def _inside(base: Path, rel: str) -> Path | None:
    """``base / rel`` if it stays below ``base`` (a record is never trusted further)."""
    p = Path(os.path.normpath(base / rel))
    return p if base in p.parents else None


def _recover(base: Path, previous: dict) -> None:
    """Finish or undo what the killed holder recorded in its lock file (lock held)."""
    base = Path(_key(base))
    for entry in previous.get("olds") or []:
        if not (isinstance(entry, list) and len(entry) == 2
                and all(isinstance(e, str) for e in entry)):
            continue
        old, target = _inside(base, entry[0]), _inside(base, entry[1])
        if old is None or target is None or not _is_real_dir(old):
            continue
        if not os.path.lexists(target):
            # killed between moving the old directory away and the new one in
            os.rename(old, target)
        else:
            shutil.rmtree(old, ignore_errors=True)
    for entry in previous.get("stages") or []:
        p = _inside(base, entry) if isinstance(entry, str) else None
        if p is not None and _is_real_dir(p):
            shutil.rmtree(p, ignore_errors=True)


def _is_real_dir(p: Path) -> bool:
    try:
        return stat.S_ISDIR(os.lstat(p).st_mode)
    except OSError:
        return False


# -- provenance ---------------------------------------------------------------------------

def _digest(path: Path) -> tuple[int, str]:
    h = hashlib.sha256()
    n = 0
    fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
    try:
        while True:
            chunk = os.read(fd, _CHUNK)
            if not chunk:
                break
            n += len(chunk)
            h.update(chunk)
    finally:
        os.close(fd)
    return n, h.hexdigest()


def _listing(d: Path) -> dict[str, dict]:
    """Every entry under ``d`` (relative names, ``/``-separated) with what proves it."""
    files: dict[str, dict] = {}
    for root, dirs, names in os.walk(d):
        rel = os.path.relpath(root, d)
        prefix = "" if rel == "." else rel.replace(os.sep, "/") + "/"
        for name in dirs:
            files[prefix + name] = {"type": "d"}
        for name in names:
            if prefix == "" and name == MARKER:
                continue
            p = Path(root) / name
            st = os.lstat(p)
            if not stat.S_ISREG(st.st_mode):
                continue  # never written by baitball: it stays foreign
            size, sha = _digest(p)
            files[prefix + name] = {"type": "f", "size": size, "sha256": sha,
                                    "mtime_ns": st.st_mtime_ns}
    return files


def write_marker(d: Path, command: str, run_id: str | None = None) -> dict:
    """Write the marker of directory ``d``: the command, a run id, the version and every
    entry it holds; returns it."""
    from . import __version__
    marker = {"baitball": _MARKER_FORMAT, "command": command,
              "run_id": run_id or secrets.token_hex(8), "version": __version__,
              "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
              "files": _listing(d)}
    atomic_write(Path(d) / MARKER, (json.dumps(marker, indent=1) + "\n").encode())
    return marker


def _relist(d: Path, name: str) -> None:
    """List the new entry ``name`` of directory ``d`` in ``d``'s marker."""
    marker = read_marker(d)
    if marker is None:
        return
    files = {k: v for k, v in marker["files"].items()
             if k != name and not k.startswith(name + "/")}
    files[name] = {"type": "d"}
    files.update({f"{name}/{k}": v for k, v in _listing(d / name).items()})
    marker["files"] = files
    atomic_write(Path(d) / MARKER, (json.dumps(marker, indent=1) + "\n").encode())


def read_marker(d) -> dict | None:
    """The marker of directory ``d``, or None where it has none (or a damaged one)."""
    p = Path(d) / MARKER
    try:
        st = os.lstat(p)
        if not stat.S_ISREG(st.st_mode) or st.st_size > 64 << 20:
            return None
        m = json.loads(p.read_bytes().decode())
    except (OSError, ValueError, UnicodeDecodeError, RecursionError):
        return None
    if not (isinstance(m, dict) and m.get("baitball") == _MARKER_FORMAT
            and isinstance(m.get("command"), str) and isinstance(m.get("run_id"), str)
            and isinstance(m.get("files"), dict)
            and all(isinstance(v, dict) for v in m["files"].values())):
        return None
    return m


def _same_file(p: Path, st: os.stat_result, entry: dict) -> bool:
    if entry.get("type") != "f" or entry.get("size") != st.st_size:
        return False
    if entry.get("mtime_ns") == st.st_mtime_ns:
        return True  # untouched since written (a rename keeps the time)
    try:
        return _digest(p) == (entry.get("size"), entry.get("sha256"))
    except OSError:
        return False


def _sidecar(p: Path) -> Path:
    return p.parent / f".{_stem(p.name)}{SIDECAR}"


def output_is_ours(p: Path) -> bool:
    """Whether file ``p`` is the one baitball wrote there (its sidecar proves it)."""
    p = Path(p)
    try:
        st = os.lstat(p)
        raw = _sidecar(p).read_bytes()
        entry = json.loads(raw.decode())
    except (OSError, ValueError, UnicodeDecodeError, RecursionError):
        return False
    return (stat.S_ISREG(st.st_mode) and isinstance(entry, dict)
            and entry.get("baitball") == _MARKER_FORMAT and entry.get("name") == p.name
            and _same_file(p, st, entry))


def _is_sidecar_of_ours(p: Path) -> bool:
    name = p.name
    if not (name.startswith(".") and name.endswith(SIDECAR)):
        return False
    try:
        entry = json.loads(p.read_bytes().decode())
    except (OSError, ValueError, UnicodeDecodeError, RecursionError):
        return False
    if not (isinstance(entry, dict) and entry.get("baitball") == _MARKER_FORMAT
            and isinstance(entry.get("name"), str) and "/" not in entry["name"]
            and entry["name"] not in ("", ".", "..")):
        return False
    target = p.parent / entry["name"]
    if _sidecar(target).name != name:
        return False
    return not os.path.lexists(target) or output_is_ours(target)


def _foreign(d: Path, entries: dict[str, dict]) -> str | None:
    """The first entry under ``d`` not proven baitball's, relative to ``d``; None if none."""
    own = read_marker(d)
    if own is not None:
        entries = {**entries, **own["files"]}
    try:
        names = sorted(os.listdir(d))
    except OSError as exc:
        raise UsageError(f"{d}: cannot list ({exc.strerror or exc})") from None
    for name in names:
        p = d / name
        if name == MARKER and own is not None:
            continue
        try:
            st = os.lstat(p)
        except FileNotFoundError:
            continue
        if stat.S_ISDIR(st.st_mode):
            sub = {k[len(name) + 1:]: v for k, v in entries.items()
                   if k.startswith(name + "/")}
            if entries.get(name, {}).get("type") != "d" and read_marker(p) is None:
                return name
            inner = _foreign(p, sub)
            if inner is not None:
                return f"{name}/{inner}"
        elif stat.S_ISREG(st.st_mode):
            e = entries.get(name)
            if e is not None and _same_file(p, st, e):
                continue
            if output_is_ours(p) or _is_sidecar_of_ours(p):
                continue
            return name
        else:
            return name  # a link, a pipe: never baitball's
    return None


def replace_problem(target, command: str | None, name: str | None = None) -> str | None:
    """Why directory ``target`` may not be replaced by ``command``, or None if it may.

    It may when it does not exist, is empty, or carries the marker of ``command``
    (any command's for None: a part of a directory, e.g. ``figures/``) and everything
    in it is proven baitball's: each file as the marker (or the marker of its
    subdirectory, or its sidecar) lists it, unchanged since. ``name`` is the name the
    directory has in its parent's marker (default: its own).
    """
    target = Path(target)
    name = name or target.name
    if not os.path.lexists(target):
        return None
    if not _is_real_dir(target):
        return "exists and is not a directory"
    marker = read_marker(target)
    inherited: dict[str, dict] = {}
    if command is not None:
        if marker is not None and marker["command"] != command:
            return (f"is a directory of baitball {marker['command']}, not of "
                    f"baitball {command}")
    else:
        parent = read_marker(target.parent)
        if parent is not None:
            inherited = {k[len(name) + 1:]: v for k, v in parent["files"].items()
                         if k.startswith(name + "/")}
            if parent["files"].get(name, {}).get("type") == "d" and marker is None:
                marker = {"files": {}}
    bad = _foreign(target, inherited)
    if bad is None:
        return None
    if marker is None:
        return (f"holds {bad!r}, which this command did not write (the directory has no "
                f"{MARKER} marker of baitball's)")
    return (f"holds {bad!r}, which this command did not write (or which changed since "
            "it was written)")


def check_marked_files(d, names) -> dict | None:
    """Check that the files ``names`` of directory ``d`` are those its marker lists
    (one run's); returns the marker, or None for a directory without one.

    Raises
    ------
    UsageError
        A file differs from the marker's record: the files are of different runs.
    """
    d = Path(d)
    marker = read_marker(d)
    if marker is None:
        return None
    for name in names:
        p = d / name
        entry = marker["files"].get(name)
        try:
            ok = entry is not None and _same_file(p, os.stat(p), entry)
        except OSError:
            ok = False
        if not ok:
            raise UsageError(f"{p}: not the file of run {marker['run_id']} that "
                             f"{d / MARKER} lists: the files are of different runs")
    return marker


# -- staging ----------------------------------------------------------------------------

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
        fd = os.open(path, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError as exc:
        if exc.errno not in (errno.EINVAL, errno.ENOTSUP, errno.EBADF):
            raise
    finally:
        os.close(fd)


def _fsync_tree(d: Path) -> None:
    """Flush every file and directory under ``d`` (a transaction is only as good)."""
    for root, dirs, names in os.walk(d, topdown=False):
        for name in names:
            p = os.path.join(root, name)
            if stat.S_ISREG(os.lstat(p).st_mode):
                fd = os.open(p, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
                try:
                    os.fsync(fd)
                finally:
                    os.close(fd)
        _fsync_dir(Path(root))


def _new_dir(lock: DirLock, kind: str, target: Path) -> Path:
    """A new directory of a unique name beside ``target``, recorded in the lock file
    before it exists: a holder killed at any moment leaves nothing unrecorded."""
    for _ in range(100):
        p = target.parent / f".{_stem(target.name)}.{kind[:-1]}-{secrets.token_hex(4)}"
        lock.note(kind, p, target if kind == "olds" else None)
        try:
            os.mkdir(p, 0o700)
            return p
        except FileExistsError:
            lock.forget(kind, p)  # someone else's name: never ours to remove
        except BaseException:
            lock.forget(kind, p)
            raise
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(target.parent))


def _late(target: Path, problem: str) -> UsageError:
    return UsageError(f"{target}: {problem}; it appeared while the command ran, so "
                      "nothing was replaced: move it away or choose another directory")


def _commit(stage: Path, target: Path, command: str | None, lock: DirLock,
            ground: Ground) -> None:
    ground.check()
    problem = replace_problem(target, command)
    if problem is not None:
        raise _late(target, problem)
    if not os.path.lexists(target):
        os.rename(stage, target)
    elif _exchange(stage, target):
        # the old directory is now at the staging name: one last look, in case a file
        # was put there between the check and the switch
        problem = replace_problem(stage, command, target.name)
        if problem is not None:
            _exchange(stage, target)
            raise _late(target, problem)
        shutil.rmtree(stage, ignore_errors=True)
    else:
        old = _new_dir(lock, "olds", target)
        os.rename(target, old)  # onto the empty directory just made: ours
        os.rename(stage, target)
        shutil.rmtree(old, ignore_errors=True)
        lock.forget("olds", old)
    _fsync_dir(target.parent)


@contextmanager
def staged_dir(target, command: str | None = "") -> Iterator[Path]:
    """A staging directory that replaces ``target`` whole when the block ends.

    The caller holds ``DirLock(target)`` (or the lock of a directory above it); without
    one, the target's own lock is taken for the block. The staging directory gets the
    marker of the lock's command; an existing ``target``
    keeps its permissions and is replaced only if :func:`replace_problem` finds nothing
    of someone else's in it, at the moment of the switch. On an exception (or an
    interrupt) the staging directory is removed and ``target`` is left as it was.

    Parameters
    ----------
    command : str or None
        Whose marker an existing ``target`` must carry: the lock's command by default;
        None for any baitball command's (a part of a directory, e.g. ``figures/``).
    """
    target = Path(target)
    lock, own = held_lock(target), None
    if lock is None:  # a library call: the target's own lock, for the block
        lock = own = DirLock(target, "baitball").acquire()
        command = None if command == "" else command
    elif command == "":
        command = lock.command if _key(lock.target) == _key(target) else None
    try:
        with _staged(target, command, lock) as stage:
            yield stage
    finally:
        if own is not None:
            own.release()


@contextmanager
def _staged(target: Path, command: str | None, lock: DirLock) -> Iterator[Path]:
    # the lock made the directory it is in; a directory missing now was lost since,
    # and is never made again (the results would land where nobody holds the lock)
    with lock.ground(within=target.parent) as ground:
        ground.check()
        ground.add(target.parent)
        # a part of a marked directory (figures/ of a run) is listed in the directory's
        # marker; anything else carries its own
        part_of = read_marker(target.parent) is not None and command is None
        stage = _new_dir(lock, "stages", target)
        try:
            ground.add(stage)  # removed under the writer: a half-written stage
            if _is_real_dir(target):
                os.chmod(stage, stat.S_IMODE(os.lstat(target).st_mode))
            else:
                os.chmod(stage, file_mode(directory=True))
            yield stage
            ground.check()
            if not part_of:
                write_marker(stage, lock.command)
            _fsync_tree(stage)
            _commit(stage, target, command, lock, ground)
            if part_of:
                _relist(target.parent, target.name)
        except BaseException as exc:
            try:
                if isinstance(exc, OSError):
                    ground.check()  # a write that failed for a lost directory names it
            finally:
                shutil.rmtree(stage, ignore_errors=True)
            if isinstance(exc, OSError):
                raise named(exc, target, stage) from None
            raise
        finally:
            if lock.fd >= 0:
                try:
                    lock.forget("stages", stage)
                except OSError:
                    pass


@contextmanager
def single_output(path, command: str, force: bool = False,
                  option: str = "--out") -> Iterator[Path]:
    """A temporary file (a unique name beside ``path``) that becomes ``path`` when the
    block ends, with its sidecar.

    An existing ``path`` is replaced only if it is the file baitball wrote there (its
    sidecar proves it, :func:`output_is_ours`) or ``force``: checked before the block
    and again at the end. On any failure the temporary file goes and ``path`` stays.
    """
    path = Path(path)
    check_single_output(path, command, force, option)
    lock = held_lock(path.parent)
    with (lock.ground(within=path.parent) if lock is not None else Ground()) as ground:
        ground.check()
        ground.add(path.parent)
        with _single(path, command, force, option, ground) as tmp:
            yield tmp


@contextmanager
def _single(path: Path, command: str, force: bool, option: str,
            ground: Ground) -> Iterator[Path]:
    fd, tmp = _temp_file(path.parent, path.name, suffix=f".tmp{path.suffix}")
    os.close(fd)
    try:
        yield tmp
        ground.check()
        check_single_output(path, command, force, option)
        fd = os.open(tmp, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        try:
            st = os.stat(path)
            os.chmod(tmp, stat.S_IMODE(st.st_mode))
        except FileNotFoundError:
            os.chmod(tmp, file_mode())
        size, sha = _digest(tmp)
        mtime = os.stat(tmp).st_mtime_ns
        os.replace(tmp, path)
        from . import __version__
        atomic_write(_sidecar(path), (json.dumps(
            {"baitball": _MARKER_FORMAT, "command": command, "version": __version__,
             "name": path.name, "type": "f", "size": size, "sha256": sha,
             "mtime_ns": mtime}) + "\n").encode())
    except BaseException as exc:
        try:
            if isinstance(exc, OSError):
                ground.check()  # a write that failed for a lost directory names it
        finally:
            _unlink(tmp)
        if isinstance(exc, OSError):
            raise named(exc, path, tmp) from None
        raise


def check_single_output(path: Path, command: str, force: bool, option: str = "--out") -> None:
    """Refuse an existing ``path`` baitball did not write there, unless ``force``."""
    if force or not os.path.lexists(path) or output_is_ours(path):
        return
    raise UsageError(f"{option} {path}: exists and is not a file baitball wrote there; "
                     "--force to replace it, or choose another name")
