"""The golden cases are imported by the test and by generate.py alike."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
