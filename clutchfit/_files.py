"""Atomic file writing: a temporary file beside the target, then a rename."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import ClutchfitError


def check_writable(path, force: bool = True) -> Path:
    """Refuse to overwrite ``path`` unless ``force``; check its folder exists."""
    path = Path(path)
    if path.exists() and not force:
        raise ClutchfitError(f"{path}: exists; use --force to overwrite")
    if path.parent and not path.parent.exists():
        raise ClutchfitError(f"{path}: folder {path.parent} does not exist")
    return path


def atomic_write(path, data: bytes | str, force: bool = True) -> Path:
    """Write ``data`` to ``path`` so that no half-written file is ever left behind."""
    path = check_writable(path, force)
    raw = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(raw)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
