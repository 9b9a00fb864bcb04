"""The learning tests import their helpers from ``learnhelpers`` beside this file."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))
