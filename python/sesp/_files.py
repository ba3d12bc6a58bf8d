"""Files written atomically: a reader (or a rerun after kill -9) sees the old file or
the whole new one, never a partial write."""

from __future__ import annotations

import os
import threading
from pathlib import Path


def temporary(path: Path) -> Path:
    """A temporary sibling of ``path``, unique per process and thread (``*.tmp-*``)."""
    return path.with_name(f"{path.name}.tmp-{os.getpid()}-{threading.get_ident()}")


def atomic_write(path: str | Path, data: bytes) -> Path:
    """Writes ``data`` to a temporary sibling, syncs it, then renames it over ``path``."""
    path = Path(path)
    tmp = temporary(path)
    try:
        with open(tmp, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path
