"""The environment tests import their helpers from ``envhelpers`` beside this file."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
