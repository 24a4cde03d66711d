"""FMI 2.0 co-simulation FMUs of fitted clutches (C source + a compiled binary)."""

from .build import build_fmu

__all__ = ["build_fmu"]
