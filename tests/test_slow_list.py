"""tests/slow.txt names tests that exist: a test renamed or removed would otherwise drop
out of the list without a word, and run again in the quick lane."""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_every_test_listed_slow_exists():
    listed = [line.strip() for line in (ROOT / "tests" / "slow.txt").read_text().splitlines()
              if line.strip() and not line.startswith("#")]  # as tests/conftest.py reads it
    assert listed
    missing = []
    for entry in listed:
        path, _, name = entry.partition("::")
        file = ROOT / path
        if not file.is_file() or f"def {name}(" not in file.read_text():
            missing.append(entry)
    assert not missing, f"tests/slow.txt names tests that are not there: {missing}"
