"""sphmovie's Python package: read run directories and snapshot files, and draw figures.

>>> from sphmovie import Run, read_snapshot
>>> run = Run("out/dam_break")
>>> run.metrics["front_x"], run.info["status"], run.snapshot(-1).x

``python3 -m sphmovie.plot`` draws sweeps and runs (``python3 -m sphmovie`` for the usage).
"""

from .run import Run, SnapshotEntry
from .snapshot import Snapshot, read_snapshot, write_snapshot

__all__ = ["Run", "SnapshotEntry", "Snapshot", "read_snapshot", "write_snapshot"]
__version__ = "0.1.0"
