"""The user cache folder ($SAMPLING_LAB_CACHE, else $XDG_CACHE_HOME or ~/.cache, /sampling_lab)."""

from __future__ import annotations

import os
from pathlib import Path


def cache_dir(kind: str) -> Path:
    root = os.environ.get("SAMPLING_LAB_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")), "sampling_lab")
    path = Path(root) / kind
    path.mkdir(parents=True, exist_ok=True)
    return path
