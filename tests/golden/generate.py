"""Write golden.json: the fingerprints of every golden case (see cases.py).

    python tests/golden/generate.py

Run it only when a commit changes the model's numbers on purpose, and say so in that
commit with the statistics that show the outcomes unchanged (``scripts/outcomes.py``,
docs/architecture.md).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))

from cases import (BATCH_SEEDS, BATCHES, CASES, SEEDS, config, fingerprints,  # noqa: E402
                   platform)

from baitball.engine import init, step  # noqa: E402


def main() -> None:
    out = {}
    for name, over in CASES.items():
        cfg = config(over)
        out[name] = {str(s): fingerprints(init, step, cfg, [s])[0] for s in SEEDS}
        print(name, [out[name][str(s)]["killed"] for s in SEEDS], flush=True)
    for name, over in BATCHES.items():
        rows = fingerprints(init, step, config(over), BATCH_SEEDS)
        out[name] = {str(s): r for s, r in zip(BATCH_SEEDS, rows)}
        print(name, [r["killed"] for r in rows], flush=True)
    tmp = HERE / "golden.json.tmp"
    tmp.write_text(json.dumps({"platform": platform(), "runs": out}, sort_keys=True) + "\n")
    tmp.replace(HERE / "golden.json")


if __name__ == "__main__":
    main()
