"""clutchfit: dynamic models of automotive clutch dampers, identified from rig data.

After C.L. Gaillard and R. Singh, "Dynamic analysis of automotive clutch dampers",
Applied Acoustics 60 (2000) 399–424.
"""

from importlib.metadata import PackageNotFoundError, version

from . import export, fit
from .data import read_data
from .errors import ClutchfitError, FitError, InputError, OptionError
from .fit import FitResult, load_fit
from .models import MODEL_NAMES, Model, get_model
from .simulate import simulate_loop
from .spectra import Spectra, dynamic_stiffness, spectra

try:
    __version__ = version("clutchfit")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0.0.0"


def __getattr__(name):  # clutchfit.rattle on first use (it compiles its time step)
    if name == "rattle":
        import importlib

        return importlib.import_module(".rattle", __name__)
    raise AttributeError(f"module 'clutchfit' has no attribute {name!r}")


__all__ = [
    "MODEL_NAMES",
    "ClutchfitError",
    "FitError",
    "FitResult",
    "InputError",
    "Model",
    "OptionError",
    "Spectra",
    "__version__",
    "dynamic_stiffness",
    "export",
    "fit",
    "get_model",
    "load_fit",
    "rattle",
    "read_data",
    "simulate_loop",
    "spectra",
]
