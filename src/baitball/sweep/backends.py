"""Where a sweep's batches run: local processes, or a Dask distributed cluster.

A batch (:class:`Task`) is a few runs of one point; :func:`run_chunk` simulates them
together in one :func:`baitball.recorder.simulate` call (a batch of B episodes gives
bit for bit the B single episodes, and costs much less than B calls). Both backends
hand each finished batch to the caller in the caller's process, which alone writes the
table: a batch is accepted once, whatever the retries.

``local``
    A :class:`concurrent.futures.ProcessPoolExecutor` of spawned processes (one per
    core by default). A worker process that dies breaks the pool: a new pool takes
    the batches not yet accepted, up to :data:`POOL_RESTARTS` times. Workers ignore
    SIGINT (the parent stops them) and exit by themselves when the parent dies.
``dask``
    A Dask distributed cluster: an existing scheduler (``--scheduler
    tcp://HOST:PORT``; its workers need the same baitball version installed) or a
    :class:`distributed.LocalCluster` of single-threaded worker processes started for
    the sweep. The scheduler reschedules the batches of a lost worker; a batch whose
    workers keep dying (``KilledWorker``) is resubmitted up to
    :data:`KILLED_RESUBMITS` times.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
import signal
import threading
import time
import uuid
import re
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any, Callable, Iterable

from ..errors import SweepError, UsageError
from .spec import RunSpec

POOL_RESTARTS = 3
KILLED_RESUBMITS = 2
TASK_RETRIES = 1
#: Batches in flight per worker slot: the tasks of a sweep are made as they are
#: submitted, so a sweep of 10^9 runs holds a few batches in memory, not 10^9
IN_FLIGHT_PER_SLOT = 2


@dataclass(frozen=True)
class Task:
    """A batch: runs of one point, simulated in one call."""

    id: int
    point: int
    config: dict[str, Any]
    runs: tuple[RunSpec, ...]
    record: bool
    engine: str = "auto"
    max_steps: int | None = None

    @property
    def seeds(self) -> list[int]:
        return [r.seed for r in self.runs]

    def describe(self) -> str:
        a, b = self.runs[0].index, self.runs[-1].index
        return f"point {self.point}, run{'s' if a != b else ''} {a}{f'-{b}' if a != b else ''}"


#: (CPU seconds the batch took on its worker, [(summary, trajectory or None), ...] in the
#: order of task.runs)
Payload = tuple
OnDone = Callable[[Task, Payload], None]


def run_chunk(config: dict[str, Any], seeds: list[int], record: bool,
              engine: str = "auto", max_steps: int | None = None) -> Payload:
    """Simulate one batch (runs on a worker): ``(cpu_s, [(summary, trajectory), ...])``.

    The configuration travels as plain data and is validated here, so a worker needs
    only baitball itself, at the version that wrote the summaries' ``version``.
    """
    from ..config import validate
    from ..recorder import simulate

    t0 = time.thread_time()  # this thread's CPU: a Dask worker may run several
    # the sweep checked every point's budget before it started
    runs = simulate(validate(config), list(seeds), record=record, backend=engine,
                    max_steps=max_steps, max_record_mb=float("inf"))
    return time.thread_time() - t0, [(r.summary, r.trajectory) for r in runs]


# -- local processes --------------------------------------------------------------------

def _watch_parent(parent: int) -> None:
    while True:
        time.sleep(0.5)
        if os.getppid() != parent:  # the sweep died (even by SIGKILL): stop too
            os._exit(1)


def _worker_init(parent: int) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


def quiet_resource_tracker() -> None:
    """Start multiprocessing's resource tracker with its stderr on the null device.

    The tracker is a process of its own that shares the terminal; when a worker is
    killed (SIGKILL, the OOM killer) it prints tracebacks about the worker's semaphores
    (``KeyError: '/mp-...'``) that say nothing to a user: the sweep reports the lost
    worker itself, in one line, and goes on.
    """
    from multiprocessing import resource_tracker
    tracker = resource_tracker._resource_tracker
    if getattr(tracker, "_pid", None) is not None:
        return  # already running: started by this function or by someone else
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
    except OSError:
        return
    saved = os.dup(2)
    try:
        os.dup2(devnull, 2)
        resource_tracker.ensure_running()
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(devnull)


def _stop_pool(ex: ProcessPoolExecutor) -> None:
    """Stop a pool now, busy workers included."""
    if hasattr(ex, "terminate_workers"):  # Python >= 3.14
        ex.terminate_workers()
        return
    procs = list((getattr(ex, "_processes", None) or {}).values())
    ex.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(timeout=5)


def _result(t: Task, f) -> Payload:
    try:
        return f.result()
    except BrokenProcessPool:
        raise
    except Exception as exc:
        raise SweepError(f"{t.describe()}: {type(exc).__name__}: {exc}") from None


class LocalBackend:
    """A pool of local worker processes."""

    name = "local"

    def __init__(self, workers: int | None = None):
        self.workers = max(1, workers or os.cpu_count() or 1)

    def __enter__(self) -> "LocalBackend":
        return self

    def __exit__(self, *exc) -> None:
        pass

    @property
    def slots(self) -> int:
        return self.workers

    def describe(self) -> str:
        return f"local x{self.workers}"

    def execute(self, tasks: Iterable[Task], on_done: OnDone) -> None:
        if self.workers == 1:  # no pool: the same code, in this process
            for t in tasks:
                try:
                    payload = run_chunk(t.config, t.seeds, t.record, t.engine, t.max_steps)
                except Exception as exc:
                    raise SweepError(f"{t.describe()}: {type(exc).__name__}: {exc}") from None
                on_done(t, payload)
            return
        source = iter(tasks)
        pending: dict[int, Task] = {}   # submitted, not yet accepted
        limit = IN_FLIGHT_PER_SLOT * self.workers
        restarts = 0
        first = next(source, None)
        if first is None:
            return
        retry = [first]
        quiet_resource_tracker()
        while retry or pending:
            ex = ProcessPoolExecutor(max_workers=self.workers,
                                     mp_context=mp.get_context("spawn"),
                                     initializer=_worker_init, initargs=(os.getpid(),))
            try:
                futs = {}

                def fill():
                    while len(futs) < limit:
                        t = retry.pop(0) if retry else next(source, None)
                        if t is None:
                            return
                        pending[t.id] = t
                        futs[ex.submit(run_chunk, t.config, t.seeds, t.record, t.engine,
                                       t.max_steps)] = t

                fill()
                while futs:
                    finished, _ = wait(futs, return_when=FIRST_COMPLETED)
                    for f in finished:
                        t = futs.pop(f)
                        on_done(t, _result(t, f))
                        del pending[t.id]
                    fill()
            except BrokenProcessPool:
                restarts += 1
                if restarts > POOL_RESTARTS:
                    raise SweepError(f"worker processes died {restarts} times; "
                                     f"{len(pending)} batches left (rerun with --resume)")
                logging.getLogger(__name__).warning(
                    "a worker process died; restarting the pool for %d batches", len(pending))
                retry = sorted(pending.values(), key=lambda t: t.id) + retry
                pending.clear()
            finally:
                _stop_pool(ex)


# -- dask -------------------------------------------------------------------------------

class DaskBackend:
    """A Dask distributed cluster: an existing scheduler, or a LocalCluster."""

    name = "dask"

    def __init__(self, workers: int | None = None, scheduler: str | None = None,
                 timeout: float = 10.0):
        self.workers = max(1, workers or os.cpu_count() or 1)
        self.scheduler = scheduler
        # seconds, or Dask's form "10s"
        self.timeout = float(str(timeout).removesuffix("s"))
        self.client = None
        self.cluster = None

    def __enter__(self) -> "DaskBackend":
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise UsageError("--backend dask needs dask[distributed] "
                             "(pip install 'baitball[sweep]')") from None
        if self.scheduler:
            check_address(self.scheduler)
            try:
                self.client = _within(self.timeout, lambda: Client(
                    self.scheduler, timeout=f"{self.timeout}s", set_as_default=False))
            except Exception as exc:  # noqa: BLE001 - any failure to connect is one line
                raise UsageError(f"--scheduler {self.scheduler}: cannot connect within "
                                 f"{self.timeout:g} s ({_first_line(exc)})") from None
            try:
                self.client.wait_for_workers(1, timeout=self.timeout)
            except Exception as exc:  # noqa: BLE001
                self.client.close()
                raise UsageError(f"--scheduler {self.scheduler}: no worker joined within "
                                 f"{self.timeout:g} s ({_first_line(exc)})") from None
        else:
            quiet_resource_tracker()
            self.cluster = LocalCluster(n_workers=self.workers, threads_per_worker=1,
                                        processes=True, host="127.0.0.1",
                                        # its HTTP server always starts: loopback, any port
                                        dashboard_address="127.0.0.1:0",
                                        silence_logs=logging.ERROR)
            self.client = Client(self.cluster, set_as_default=False)
        return self

    def __exit__(self, *exc) -> None:
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    @property
    def slots(self) -> int:
        return max(1, sum(self.client.nthreads().values()))

    def describe(self) -> str:
        where = self.scheduler or "LocalCluster"
        return f"dask {where} x{sum(self.client.nthreads().values())}"

    def execute(self, tasks: Iterable[Task], on_done: OnDone) -> None:
        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        token = uuid.uuid4().hex[:10]
        source = iter(tasks)
        limit = IN_FLIGHT_PER_SLOT * self.slots

        def submit(t: Task, attempt: int):
            return self.client.submit(run_chunk, t.config, t.seeds, t.record, t.engine,
                                      t.max_steps,
                                      key=f"baitball-sweep-{token}-{t.id}-{attempt}",
                                      retries=TASK_RETRIES)

        futs = {}
        for t in source:
            futs[submit(t, 0)] = (t, 0)
            if len(futs) >= limit:
                break
        if not futs:
            return
        ac = as_completed(list(futs), loop=self.client.loop)
        try:
            for f in ac:
                more = next(source, None)  # one in for one out: the queue stays short
                if more is not None:
                    nf = submit(more, 0)
                    futs[nf] = (more, 0)
                    ac.add(nf)
                t, attempt = futs.pop(f)
                try:
                    payload = f.result()
                except KilledWorker as exc:
                    if attempt >= KILLED_RESUBMITS:
                        raise SweepError(f"{t.describe()}: workers died running it "
                                         f"{attempt + 1} times ({exc})") from None
                    nf = submit(t, attempt + 1)
                    futs[nf] = (t, attempt + 1)
                    ac.add(nf)
                    continue
                except Exception as exc:
                    raise SweepError(f"{t.describe()}: {type(exc).__name__}: {exc}") from None
                finally:
                    f.release()
                on_done(t, payload)
        finally:
            if futs:
                self.client.cancel(list(futs), force=True)


_ADDRESS = re.compile(r"^(tcp|tls|ucx|ws|wss)://(\[[0-9a-fA-F:]+\]|[A-Za-z0-9.\-]+):(\d{1,5})$")


def check_address(address: str) -> None:
    """Refuse, before any wait, what is not a scheduler address ``PROTOCOL://HOST:PORT``."""
    m = _ADDRESS.match(address.strip()) if isinstance(address, str) else None
    if m is None or not 0 < int(m.group(3)) < 65536:
        raise UsageError(f"--scheduler {address!r}: expected PROTOCOL://HOST:PORT, e.g. "
                         "tcp://127.0.0.1:8786")


def _within(seconds: float, make):
    """``make()`` in a daemon thread, waited for at most ``seconds`` (plus a grace):
    Dask's own timeout does not cover a peer that accepts and then says nothing."""
    box: dict[str, Any] = {}

    def target():
        try:
            box["value"] = make()
        except BaseException as exc:  # noqa: BLE001 - handed to the caller
            box["error"] = exc

    th = threading.Thread(target=target, name="baitball-connect", daemon=True)
    th.start()
    th.join(seconds + 2.0)
    if th.is_alive():
        raise TimeoutError("no answer")
    if "error" in box:
        raise box["error"]
    return box["value"]


def _first_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text[:160]}" if text else type(exc).__name__


def make_backend(name: str, workers: int | None = None, scheduler: str | None = None,
                 timeout: float = 10.0):
    """The backend called ``name`` (``local`` or ``dask``); ``timeout`` bounds the wait
    for a Dask scheduler and for its first worker [s]."""
    if name == "local":
        return LocalBackend(workers)
    if name == "dask":
        return DaskBackend(workers, scheduler, timeout)
    raise ValueError(f"unknown backend {name!r}")
