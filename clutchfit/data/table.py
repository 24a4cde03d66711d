"""Low-level CSV reading with metadata lines and precise error locations."""

from __future__ import annotations

import hashlib
import io
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import InputError


@dataclass
class Table:
    """A CSV file's numeric columns, its ``# key: value`` metadata and where rows came from."""

    path: Path
    columns: list[str]
    frame: pd.DataFrame
    lines: np.ndarray  # file line number (1-based) of every data row
    metadata: dict[str, str] = field(default_factory=dict)
    sha256: str = ""

    def where(self, i: int) -> int:
        """Row number (1-based data row) of frame index ``i``."""
        return int(i) + 1

    def numeric(self, column: str) -> np.ndarray:
        """A column as finite floats; the first bad cell raises with row and column."""
        raw = self.frame[column]
        values = pd.to_numeric(raw, errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            i = bad[0]
            cell = raw.iloc[i]
            kind = (
                "is empty"
                if str(cell).strip() in ("", "nan")
                else ("is not finite" if _is_number(cell) else "is not a number")
            )
            raise InputError(
                f"value {str(cell).strip()!r} {kind} (line {self.lines[i]})",
                self.path,
                self.where(i),
                column,
            )
        return values


def _is_number(text) -> bool:
    try:
        float(str(text))
    except ValueError:
        return False
    return True


def read_table(path) -> Table:
    """Read a CSV data file; unreadable, binary or malformed files raise :class:`InputError`."""
    path = Path(path)
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise InputError("no such file", path) from None
    except IsADirectoryError:
        raise InputError("is a folder, not a data file", path) from None
    except OSError as exc:
        raise InputError(f"cannot read ({exc.strerror})", path) from None
    if b"\x00" in raw[:65536]:
        raise InputError("binary file, not a CSV data file", path)
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise InputError("not UTF-8 text, not a CSV data file", path) from None
    metadata: dict[str, str] = {}
    body, lines = [], []
    for n, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            key, sep, value = stripped.lstrip("#").partition(":")
            if sep and key.strip():
                metadata[key.strip()] = value.strip()
            continue
        body.append(line)
        lines.append(n)
    if not body:
        raise InputError("no header and no data rows", path)
    header = [c.strip() for c in body[0].split(",")]
    if len(set(header)) != len(header):
        dup = next(c for c in header if header.count(c) > 1)
        raise InputError("column appears twice in the header", path, column=dup)
    ncol = len(header)
    for k, line in enumerate(body[1:]):
        if line.count(",") + 1 != ncol:
            raise InputError(
                f"has {line.count(',') + 1} fields, the header has {ncol} (line {lines[k + 1]})",
                path,
                k + 1,
            )
    frame = pd.read_csv(
        io.StringIO("\n".join(body)), dtype=str, keep_default_na=False, skipinitialspace=True
    )
    frame.columns = header
    if frame.empty:
        raise InputError("header but no data rows", path)
    return Table(
        path=path,
        columns=header,
        frame=frame,
        lines=np.asarray(lines[1:]),
        metadata=metadata,
        sha256=hashlib.sha256(raw).hexdigest(),
    )
