"""docs/config.md documents every configuration key (it is generated from the code)."""

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_config_doc_is_current():
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "config_doc.py"), "--check"])
    assert r.returncode == 0, "docs/config.md is stale: run `python scripts/config_doc.py`"
