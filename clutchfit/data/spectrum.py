r"""Spectrum files (DESIGN §2.1): one row per measured (frequency, amplitude) point.

Loss data may come as k″, Δd, ψ or η. The first three are exact linear transforms of
each other at known amplitude, :math:`k'' = \Delta_d/(\pi\Theta^2) = \psi/(\pi\Theta)`, and
are held as k″; η is kept as η.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .. import units
from ..errors import InputError
from .table import Table, read_table

LOSS_QUANTITIES = ("loss_stiffness", "energy_per_cycle", "energy_per_amplitude", "loss_factor")
REQUIRED = ("frequency", "amplitude", "storage_stiffness")
OPTIONAL = ("mean", "loop_id")
TORQUE_AT = ("output", "input")


@dataclass
class Spectrum:
    """Measured spectrum points, SI.

    Attributes
    ----------
    omega, amplitude, mean : ndarray
        rad/s, rad (Θ, half peak-to-peak), rad.
    storage, storage_std : ndarray, ndarray or None
        k′ (N·m/rad) and its standard deviation (weights).
    loss, loss_std : ndarray, ndarray or None
        k″ (N·m/rad) when ``loss_kind == "loss"``, η when ``"eta"``.
    loss_source : str
        Which column the loss data came from.
    metadata : dict
        The file's ``# key: value`` lines.
    """

    omega: np.ndarray
    amplitude: np.ndarray
    storage: np.ndarray
    loss: np.ndarray
    loss_kind: str = "loss"
    loss_source: str = "loss_stiffness"
    mean: np.ndarray | None = None
    storage_std: np.ndarray | None = None
    loss_std: np.ndarray | None = None
    loop_id: np.ndarray | None = None
    metadata: dict = field(default_factory=dict)
    path: str | None = None
    sha256: str | None = None

    @property
    def n_points(self) -> int:
        return int(self.omega.size)

    @property
    def n_residuals(self) -> int:
        return 2 * self.n_points

    @property
    def amplitude_levels(self) -> np.ndarray:
        """Distinct amplitudes (rad), rounded to 1e-9 rad."""
        return np.unique(np.round(self.amplitude, 12))

    @property
    def torque_at(self) -> str | None:
        return self.metadata.get("torque_at")

    @property
    def freq_hz(self) -> np.ndarray:
        return units.rad_s_to_hz(self.omega)

    def to_pandas(self) -> pd.DataFrame:
        """The spectrum in file units (frequency_hz, amplitude_deg, N·m/deg, ...)."""
        df = pd.DataFrame(
            {
                "frequency_hz": self.freq_hz,
                "amplitude_deg": units.rad_to_deg(self.amplitude),
                "storage_stiffness_nm_per_deg": units.per_rad_to_per_deg(self.storage),
            }
        )
        if self.loss_kind == "eta":
            df["loss_factor"] = self.loss
        else:
            df["loss_stiffness_nm_per_deg"] = units.per_rad_to_per_deg(self.loss)
            df["energy_per_cycle_nm_rad"] = np.pi * self.loss * self.amplitude**2
            df["energy_per_amplitude_nm"] = np.pi * self.loss * self.amplitude
        if self.mean is not None:
            df["mean_deg"] = units.rad_to_deg(self.mean)
        return df


def _find(table: Table, quantity: str):
    """The one column holding ``quantity`` (any unit suffix), or None."""
    hits = []
    for c in table.columns:
        parsed = units.split_column(c)
        if parsed and parsed[0] == quantity and not parsed[3]:
            hits.append((c, parsed[2]))
    if len(hits) > 1:
        raise InputError(
            f"{quantity} is given twice ({hits[0][0]} and {hits[1][0]}); keep one",
            table.path,
            column=hits[1][0],
        )
    return hits[0] if hits else None


def _std(table: Table, column: str, factor: float):
    name = f"{column}_std"
    if name not in table.columns:
        return None
    values = table.numeric(name) * factor
    bad = np.flatnonzero(values <= 0)
    if bad.size:
        raise InputError("standard deviation must be > 0", table.path, table.where(bad[0]), name)
    return values


def _missing(table: Table, quantity: str, example: str) -> InputError:
    close = difflib.get_close_matches(example, table.columns, n=1, cutoff=0.6)
    hint = f" (is {close[0]!r} a misspelling?)" if close else ""
    return InputError(
        f"missing column for {quantity} (e.g. {example!r}){hint}", table.path, column=example
    )


def read_spectrum(path, table: Table | None = None) -> Spectrum:
    """Read and validate a spectrum CSV (DESIGN §2.1). Errors name file, row and column."""
    table = table if table is not None else read_table(path)
    found = {}
    examples = {
        "frequency": "frequency_hz",
        "amplitude": "amplitude_deg",
        "storage_stiffness": "storage_stiffness_nm_per_deg",
    }
    for q in REQUIRED:
        hit = _find(table, q)
        if hit is None:
            raise _missing(table, q, examples[q])
        found[q] = hit
    loss_hit = None
    for q in LOSS_QUANTITIES:
        hit = _find(table, q)
        if hit is not None:
            loss_hit = (q, *hit)
            break
    if loss_hit is None:
        raise _missing(table, "loss (one of k″, Δd, ψ, η)", "loss_stiffness_nm_per_deg")

    def col(q):
        name, factor = found[q]
        return table.numeric(name) * factor, name, factor

    omega, fname, _ = col("frequency")
    amp, aname, _ = col("amplitude")
    storage, sname, sfac = col("storage_stiffness")
    for values, name, what in ((omega, fname, "frequency"), (amp, aname, "amplitude")):
        bad = np.flatnonzero(values <= 0)
        if bad.size:
            raise InputError(
                f"{what} must be > 0, got {table.frame[name].iloc[bad[0]]}",
                table.path,
                table.where(bad[0]),
                name,
            )
    lq, lname, lfac = loss_hit
    loss = table.numeric(lname) * lfac
    loss_std = _std(table, lname, lfac)
    kind = "eta" if lq == "loss_factor" else "loss"
    if lq == "energy_per_cycle":
        scale = 1.0 / (np.pi * amp**2)
    elif lq == "energy_per_amplitude":
        scale = 1.0 / (np.pi * amp)
    else:
        scale = 1.0
    loss = loss * scale
    if loss_std is not None:
        loss_std = loss_std * scale
    mean = None
    mhit = _find(table, "mean")
    if mhit is not None:
        mean = table.numeric(mhit[0]) * mhit[1]
    loop_id = table.frame["loop_id"].to_numpy(dtype=str) if "loop_id" in table.columns else None

    key = pd.DataFrame(
        {
            "f": np.round(omega, 9),
            "a": np.round(amp, 12),
            "m": np.round(mean, 12) if mean is not None else 0.0,
            "l": loop_id if loop_id is not None else "",
        }
    )
    dup = key.duplicated(keep=False).to_numpy()
    if dup.any():
        rows = np.flatnonzero(dup)
        first = rows[0]
        twin = next(r for r in rows[1:] if key.iloc[r].equals(key.iloc[first]))
        raise InputError(
            f"duplicated point (same frequency and amplitude as row {table.where(first)})",
            table.path,
            table.where(twin),
            fname,
        )
    torque_at = table.metadata.get("torque_at")
    if torque_at is not None and torque_at not in TORQUE_AT:
        raise InputError(
            f"metadata torque_at must be one of {', '.join(TORQUE_AT)}, got {torque_at!r}",
            table.path,
        )
    return Spectrum(
        omega=omega,
        amplitude=amp,
        storage=storage,
        loss=loss,
        loss_kind=kind,
        loss_source=lq,
        mean=mean,
        storage_std=_std(table, sname, sfac),
        loss_std=loss_std,
        loop_id=loop_id,
        metadata=dict(table.metadata),
        path=str(Path(table.path)),
        sha256=table.sha256,
    )
