"""Shared fixtures: seeded randomness, an in-process CLI runner, synthetic data files."""

from __future__ import annotations

import contextlib
import io

import pytest

import clutchfit as cf
from clutchfit.cli import main as cli_main
from clutchfit.data.synthetic import synthetic_spectrum

from .helpers import AMPS, FREQ, write_spectrum_csv


class Run:
    def __init__(self, status, out, err):
        self.status, self.out, self.err = status, out, err

    def __repr__(self):
        return f"Run(status={self.status}, out={self.out[-500:]!r}, err={self.err!r})"


@pytest.fixture
def run_cli():
    """Run ``clutchfit ARGS`` in-process; returns status, stdout, stderr."""

    def run(*args):
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                status = cli_main([str(a) for a in args])
            except SystemExit as exc:  # argparse
                status = exc.code
        return Run(status, out.getvalue(), err.getvalue())

    return run


@pytest.fixture
def spectrum_file(tmp_path):
    """A model-D spectrum file (defaults, 1 % noise)."""
    model = cf.get_model("D")
    spec = synthetic_spectrum(model, model.defaults(), FREQ, AMPS, noise=0.01, seed=3)
    return write_spectrum_csv(tmp_path / "clutch.csv", spec)
