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
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Any, Callable

from ..errors import SweepError, UsageError
from .spec import RunSpec

POOL_RESTARTS = 3
KILLED_RESUBMITS = 2
TASK_RETRIES = 1


@dataclass(frozen=True)
class Task:
    """A batch: runs of one point, simulated in one call."""

    id: int
    point: int
    config: dict[str, Any]
    runs: tuple[RunSpec, ...]
    record: bool
    engine: str = "auto"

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
              engine: str = "auto") -> Payload:
    """Simulate one batch (runs on a worker): ``(cpu_s, [(summary, trajectory), ...])``.

    The configuration travels as plain data and is validated here, so a worker needs
    only baitball itself, at the version that wrote the summaries' ``version``.
    """
    from ..config import validate
    from ..recorder import simulate

    t0 = time.thread_time()  # this thread's CPU: a Dask worker may run several
    runs = simulate(validate(config), list(seeds), record=record, backend=engine)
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

    def execute(self, tasks: list[Task], on_done: OnDone) -> None:
        if self.workers == 1:  # no pool: the same code, in this process
            for t in tasks:
                try:
                    payload = run_chunk(t.config, t.seeds, t.record, t.engine)
                except Exception as exc:
                    raise SweepError(f"{t.describe()}: {type(exc).__name__}: {exc}") from None
                on_done(t, payload)
            return
        pending = {t.id: t for t in tasks}
        restarts = 0
        while pending:
            ex = ProcessPoolExecutor(max_workers=min(self.workers, len(pending)),
                                     mp_context=mp.get_context("spawn"),
                                     initializer=_worker_init, initargs=(os.getpid(),))
            try:
                futs = {ex.submit(run_chunk, t.config, t.seeds, t.record, t.engine): t
                        for t in pending.values()}
                while futs:
                    finished, _ = wait(futs, return_when=FIRST_COMPLETED)
                    for f in finished:
                        t = futs.pop(f)
                        on_done(t, _result(t, f))
                        del pending[t.id]
            except BrokenProcessPool:
                restarts += 1
                if restarts > POOL_RESTARTS:
                    raise SweepError(f"worker processes died {restarts} times; "
                                     f"{len(pending)} batches left (rerun with --resume)")
                logging.getLogger(__name__).warning(
                    "a worker process died; restarting the pool for %d batches", len(pending))
            finally:
                _stop_pool(ex)


# -- dask -------------------------------------------------------------------------------

class DaskBackend:
    """A Dask distributed cluster: an existing scheduler, or a LocalCluster."""

    name = "dask"

    def __init__(self, workers: int | None = None, scheduler: str | None = None,
                 timeout: str = "10s"):
        self.workers = max(1, workers or os.cpu_count() or 1)
        self.scheduler = scheduler
        self.timeout = timeout
        self.client = None
        self.cluster = None

    def __enter__(self) -> "DaskBackend":
        try:
            from distributed import Client, LocalCluster
        except ImportError:
            raise UsageError("--backend dask needs dask[distributed] "
                             "(pip install 'baitball[sweep]')") from None
        if self.scheduler:
            try:
                self.client = Client(self.scheduler, timeout=self.timeout,
                                     set_as_default=False)
            except (OSError, TimeoutError, ValueError) as exc:
                raise UsageError(f"--scheduler {self.scheduler}: cannot connect "
                                 f"({str(exc).splitlines()[0] if str(exc) else exc!r})") \
                    from None
        else:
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

    def execute(self, tasks: list[Task], on_done: OnDone) -> None:
        from distributed import as_completed
        from distributed.scheduler import KilledWorker

        token = uuid.uuid4().hex[:10]

        def submit(t: Task, attempt: int):
            return self.client.submit(run_chunk, t.config, t.seeds, t.record, t.engine,
                                      key=f"baitball-sweep-{token}-{t.id}-{attempt}",
                                      retries=TASK_RETRIES)

        futs = {submit(t, 0): (t, 0) for t in tasks}
        ac = as_completed(list(futs), loop=self.client.loop)
        try:
            for f in ac:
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


def make_backend(name: str, workers: int | None = None, scheduler: str | None = None):
    """The backend called ``name`` (``local`` or ``dask``)."""
    if name == "local":
        return LocalBackend(workers)
    if name == "dask":
        return DaskBackend(workers, scheduler)
    raise ValueError(f"unknown backend {name!r}")
