"""Regenerate the reference fits of the shipped datasets (run from the repository root).

    python fits/regenerate.py

Each job is the command line a user would type; the fit files carry a fixed creation
date (SOURCE_DATE_EPOCH) so that regenerating unchanged inputs gives identical files.
tests/integration/test_reference_fits.py checks that the files here are current.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EPOCH = "1797120000"  # 2026-12-13T00:00:00Z

# (output file, command-line arguments after "clutchfit")
JOBS = [
    (
        "fits/paper_clutch_spectrum_E.json",
        ["fit", "datasets/paper_clutch_spectrum.csv", "--model", "E"],
    ),
    (
        "fits/knot_spectrum_D.json",
        [
            "fit",
            "datasets/knot_spectrum.csv",
            "--model",
            "D",
            "--no-inertia",
            "--amplitude-dependent",
            "k23",
            "--knot",
            "free",
        ],
    ),
    (
        "fits/friction_damper_loops_static.json",
        [
            "fit",
            "datasets/friction_damper_loops.csv",
            "--model",
            "static",
            "--friction",
            "backlash",
        ],
    ),
    # the three clutches of the gear-rattle studies, calibrated to the same data
    (
        "fits/idle_stage_spectrum_static.json",
        [
            "fit",
            "datasets/idle_stage_spectrum.csv",
            "--model",
            "static",
            "--friction",
            "jenkins",
            "--fix",
            "kf=1000",
            "--fix",
            "theta_t=1.0",
            "--fix",
            "k2=1000",
        ],
    ),
    (
        "fits/idle_stage_spectrum_A.json",
        [
            "fit",
            "datasets/idle_stage_spectrum.csv",
            "--model",
            "A",
            "--no-inertia",
            "--friction",
            "jenkins",
            "--fix",
            "kf=1000",
        ],
    ),
    (
        "fits/idle_stage_spectrum_D.json",
        [
            "fit",
            "datasets/idle_stage_spectrum.csv",
            "--model",
            "D",
            "--no-inertia",
            "--friction",
            "jenkins",
            "--fix",
            "kf=1000",
        ],
    ),
]
# the study clutches travel with the package (clutchfit.rattle.clutches)
STUDY_COPIES = {
    "fits/idle_stage_spectrum_static.json": "clutchfit/rattle/clutches/static.json",
    "fits/idle_stage_spectrum_A.json": "clutchfit/rattle/clutches/A.json",
    "fits/idle_stage_spectrum_D.json": "clutchfit/rattle/clutches/D.json",
}


def main() -> int:
    os.environ["SOURCE_DATE_EPOCH"] = EPOCH
    os.chdir(ROOT)
    from clutchfit.cli import main as cli

    for out, args in JOBS:
        status = cli([*args, "-o", out, "--force", "--quiet"])
        if status != 0:
            print(f"failed: clutchfit {' '.join(args)}", file=sys.stderr)
            return status
    for src, dst in STUDY_COPIES.items():
        (ROOT / dst).parent.mkdir(parents=True, exist_ok=True)
        (ROOT / dst).write_bytes((ROOT / src).read_bytes())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
