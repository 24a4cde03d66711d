"""The three clutches of the rattle studies, calibrated to the same data.

Copies of ``fits/idle_stage_spectrum_{static,A,D}.json`` (written by ``python
fits/regenerate.py``): the static clutch (linear spring + dry friction, which must carry all
of the measured hysteresis), and the inertialess dynamic models A and D, all fitted to
``datasets/idle_stage_spectrum.csv`` (the clutch's idle stage, 20–120 Hz, 0.5–4°).
"""

from __future__ import annotations

from importlib import resources

from ...errors import unknown

STUDY_CLUTCHES = ("static", "A", "D")


def study_clutch(name: str):
    """The study clutch ``static``, ``A`` or ``D`` as a FitResult."""
    from ...fit.result import FitResult

    key = {"static": "static", "a": "A", "d": "D"}.get(str(name).lower())
    if key is None:
        raise unknown("study clutch", name, STUDY_CLUTCHES)
    import json

    text = resources.files(__package__).joinpath(f"{key}.json").read_text(encoding="utf-8")
    return FitResult.from_dict(json.loads(text), path=f"clutchfit/rattle/clutches/{key}.json")
