"""``python -m baitball.bench --case JSON``: one case in this process, its row on stdout
(the harness starts one such process a case)."""

import sys

from .harness import child

sys.exit(child())
