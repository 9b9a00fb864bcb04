"""``baitball sweep``: a Monte Carlo study over seeds and config keys, resumable."""

from __future__ import annotations

from pathlib import Path

from ..errors import StoreError, SweepError, UsageError
from ._common import output_dir, positive_float, positive_int, small_count

NAME = "sweep"
HELP = "run a parameter sweep (grid and/or random ranges x seeds) locally or on Dask"


def add_arguments(p):
    p.add_argument("spec", metavar="SPEC", help="sweep spec, YAML or TOML (docs/sweeps.md)")
    p.add_argument("--out", metavar="DIR",
                   help="sweep directory (default out/sweeps/<spec name>)")
    p.add_argument("--backend", choices=("local", "dask"), default=None,
                   help="local: a process pool (default); dask: a Dask distributed cluster")
    p.add_argument("--workers", type=small_count, metavar="N",
                   help="local processes or LocalCluster workers (default: one per core; "
                        "a --scheduler brings its own workers)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="a running Dask scheduler, tcp://HOST:PORT (implies dask)")
    p.add_argument("--resume", action="store_true",
                   help="finish the sweep in DIR, skipping the runs already in its table")
    p.add_argument("--keep-runs", action="store_true",
                   help="also write each run's summary.json, trajectory.npz and config.yaml")
    p.add_argument("--batch", type=small_count, metavar="N",
                   help="episodes per simulate call (default: automatic, at most 64); "
                        "results do not depend on it")
    from ..recorder import MAX_RECORD_MB, MAX_STEPS
    p.add_argument("--max-steps", type=positive_int, default=MAX_STEPS, metavar="N",
                   help=f"refuse a point whose runs may take more than N steps, t_max / dt "
                   f"(default {MAX_STEPS:,})")
    p.add_argument("--max-record-mb", type=positive_float, default=MAX_RECORD_MB,
                   metavar="MB", help="with --keep-runs: refuse a run whose trajectory "
                   "takes more than MB in memory, and make batches no larger than fit "
                   f"(default {MAX_RECORD_MB:,})")
    p.add_argument("--timeout", type=positive_float, default=10.0, metavar="S",
                   help="seconds to wait for a Dask scheduler and its first worker "
                   "(default 10)")
    p.add_argument("--dry-run", action="store_true",
                   help="check the spec and print its size (points, runs, steps); run nothing")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def main(args) -> int:
    from ..sweep.runner import run_sweep
    from ..sweep.spec import parse_spec

    from ..sweep.backends import check_address
    backend = args.backend or ("dask" if args.scheduler else "local")
    if args.scheduler and backend != "dask":
        raise UsageError("--scheduler needs --backend dask")
    if args.scheduler:
        check_address(args.scheduler)
    spec = parse_spec(args.spec)  # every problem of the spec is refused here, before a run
    if args.dry_run:
        import math

        from ..recorder import check_budget
        worst = max(math.ceil(p.config.sim.t_max / p.config.sim.dt) for p in spec.points)
        for p in spec.points:
            check_budget(p.config, 1, args.keep_runs, args.max_steps, args.max_record_mb)
        print(f"{len(spec.points):,} points x {spec.seeds:,} seeds = {spec.n_runs:,} runs, "
              f"each at most {worst:,} steps")
        return 0
    out = output_dir(args.out or Path("out") / "sweeps" / Path(args.spec).stem)
    try:
        res = run_sweep(spec, out, backend=backend, workers=args.workers,
                        scheduler=args.scheduler, resume=args.resume,
                        keep_runs=args.keep_runs, batch=args.batch, quiet=args.quiet,
                        max_steps=args.max_steps, timeout=args.timeout,
                        max_record_mb=args.max_record_mb)
    except StoreError as exc:
        raise UsageError(str(exc)) from None
    except SweepError as exc:
        print(f"baitball sweep: failed: {exc} (finished runs are kept; --resume goes on)",
              file=__import__("sys").stderr)
        return 1
    rate = f", {res.new / res.elapsed:.1f} run/s, {res.cpu:.1f} CPU s" \
        if res.new and res.elapsed > 0 else ""
    print(f"{res.done}/{res.total} runs ({res.new} new in {res.elapsed:.1f} s{rate}, "
          f"{res.backend}) -> {out}")
    return 0
