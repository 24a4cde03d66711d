"""Exceptions of clutchfit.

Every error a user can cause derives from :class:`ClutchfitError`; the command line turns
it into one line and exit status 2. :class:`FitError` (a fit or validation that failed)
gives exit status 1.
"""

from __future__ import annotations

import difflib


class ClutchfitError(Exception):
    """Base class: bad usage or bad input (exit status 2 on the command line)."""

    exit_status = 2


class InputError(ClutchfitError):
    """Bad data in a file; the message names the file, row and column."""

    def __init__(self, message: str, path=None, row: int | None = None, column=None):
        where = []
        if path is not None:
            where.append(str(path))
        if row is not None:
            where.append(f"row {row}")
        if column is not None:
            where.append(f"column '{column}'")
        prefix = ", ".join(where)
        super().__init__(f"{prefix}: {message}" if prefix else message)
        self.path, self.row, self.column = path, row, column


class OptionError(ClutchfitError, ValueError):
    """An unknown name or option; the message lists the valid ones."""


class FitError(ClutchfitError):
    """A fit or validation that did not succeed (exit status 1)."""

    exit_status = 1


def unknown(kind: str, name, valid) -> OptionError:
    """An :class:`OptionError` for an unknown ``name``, suggesting the closest valid ones."""
    valid = [str(v) for v in valid]
    close = difflib.get_close_matches(str(name), valid, n=2, cutoff=0.5)
    hint = f" (did you mean {' or '.join(repr(c) for c in close)}?)" if close else ""
    return OptionError(f"unknown {kind} {name!r}{hint}; valid: {', '.join(valid)}")
