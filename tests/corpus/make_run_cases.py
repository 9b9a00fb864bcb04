"""Write the crafted run and sweep directories of the corpus (cases/run_*, cases/sweep_*).

Each is a real, tiny run (3 prey, 1 predator, 2 s, point-mass) or sweep (2 runs) with one
thing wrong in it, so that a reader must refuse it naming the file and the member.
Usage: ``python tests/corpus/make_run_cases.py`` (the directories are committed).
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

import numpy as np

from baitball.config import load_config
from baitball.recorder import npz_bytes, simulate, write_run
from baitball.storage import DirLock

CASES = Path(__file__).resolve().parent / "cases"
TINY = ["sim.mode=point-mass", "sim.t_max=2", "prey.count=3", "predators.count=1"]


def _run_dir(name: str) -> Path:
    d = CASES / name
    if d.exists():
        shutil.rmtree(d)
    run = simulate(load_config("paper", overrides=TINY), 0)[0]
    with DirLock(d, "corpus"):
        write_run(run, d)
    return d


def _edit_npz(d: Path, **changes) -> None:
    with np.load(d / "trajectory.npz") as z:
        arrays = {k: z[k] for k in z.files}
    for k, f in changes.items():
        arrays[k] = f(arrays[k])
    (d / "trajectory.npz").write_bytes(npz_bytes(arrays))


def _edit_summary(d: Path, edit) -> None:
    s = json.loads((d / "summary.json").read_text())
    edit(s)
    (d / "summary.json").write_text(json.dumps(s, indent=2) + "\n")


def _nan_at(a, i=4):
    a = a.copy()
    a.reshape(-1)[i] = np.nan
    return a


def main() -> int:
    _run_dir("run_ok")
    _edit_npz(_run_dir("run_bad_dtype"), pred_state=lambda a: a.astype(float))
    _edit_npz(_run_dir("run_nan"), prey_pos=_nan_at)
    _edit_npz(_run_dir("run_bad_shape"), pred_state=lambda a: a[:-1])
    _edit_npz(_run_dir("run_state_range"), pred_state=lambda a: np.full_like(a, 9))
    d = _run_dir("run_summary_nan")
    (d / "summary.json").write_text((d / "summary.json").read_text()
                                    .replace('"t_end": ', '"t_end": NaN, "t_was": ', 1))
    _edit_summary(_run_dir("run_summary_counts"), lambda s: s.update(killed=s["killed"] + 2))
    _edit_summary(_run_dir("run_mixed"), lambda s: s.update(n_prey=7, alive=s["alive"] + 4))

    from baitball.sweep.runner import run_sweep
    from baitball.sweep.spec import parse_spec
    spec = CASES / "sweep_ok.yaml"
    spec.write_text("base:\n  set: {" + ", ".join(f"{k.split('=')[0]}: {k.split('=')[1]}"
                                                   for k in TINY) + "}\nseeds: 2\n")
    for name in ("sweep_foreign_row", "sweep_bad_manifest"):
        d = CASES / name
        if d.exists():
            shutil.rmtree(d)
        run_sweep(parse_spec(spec), d, workers=1, quiet=True)
        (d / "runs.parquet").unlink(missing_ok=True)
    rows = (CASES / "sweep_foreign_row" / "runs.jsonl").read_text().splitlines()
    foreign = json.loads(rows[1])
    foreign["seed"] += 1  # a row of another sweep
    rows[1] = json.dumps(foreign, separators=(",", ":"))
    (CASES / "sweep_foreign_row" / "runs.jsonl").write_text("\n".join(rows) + "\n")
    m = json.loads((CASES / "sweep_bad_manifest" / "manifest.json").read_text())
    m["n_runs"] = "two"
    (CASES / "sweep_bad_manifest" / "manifest.json").write_text(json.dumps(m, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
