"""Monte Carlo studies: parameter sweeps over seeds and config keys, resumable.

``spec`` parses a sweep spec (grid and seeded random ranges over any config keys, seeds
per point, one root seed); ``backends`` runs batches of episodes on local processes or a
Dask distributed cluster; ``store`` keeps the manifest and the append-only table of a
sweep directory; ``runner`` ties them together; ``report`` aggregates the table.
Dask and pandas are imported only where they are used.
"""

from .spec import Spec, parse_spec, run_seed
from .store import read_rows, read_runs

__all__ = ["Spec", "parse_spec", "run_seed", "read_rows", "read_runs", "run_sweep"]


def run_sweep(*args, **kwargs):
    """See :func:`baitball.sweep.runner.run_sweep`."""
    from .runner import run_sweep as _run

    return _run(*args, **kwargs)
