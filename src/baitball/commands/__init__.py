"""One module per ``baitball`` command (discovered by :mod:`baitball.cli`)."""
