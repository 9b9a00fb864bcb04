"""The edge-case tests reuse the invariant checks of the property suite."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent.parent / "property"))
