"""The behaviours' tests share their hand-built neighbour lists (neighbour_lists.py)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
