"""Fitting: the NLP, initialization and multi-start, results.

``clutchfit.fit`` is both this package and the fitting function: the module is callable,
``clutchfit.fit(data, model="E", ...)`` is :func:`clutchfit.fit.core.fit`.
"""

import sys
import types

from .core import default_weights, fit
from .result import FitResult, load_fit

__all__ = ["FitResult", "default_weights", "fit", "load_fit"]


class _CallableModule(types.ModuleType):
    def __call__(self, *args, **kwargs):
        return fit(*args, **kwargs)

    __call__.__doc__ = fit.__doc__


sys.modules[__name__].__class__ = _CallableModule
