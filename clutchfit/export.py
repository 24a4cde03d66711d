"""Taking a fit to other tools: the JSON parameter set (with its schema), tabulated dynamic
stiffness for frequency-domain tools, and an FMI 2.0 co-simulation FMU for system simulators.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from ._files import atomic_write
from .errors import ClutchfitError, InputError, unknown

FORMATS = ("json", "csv", "fmu")
SCHEMA_PATH = Path(__file__).resolve().parent / "schema" / "fit-1.json"


def schema() -> dict:
    """The JSON Schema of fit files (``clutchfit.fit/1``)."""
    return json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))


def schema_errors(document: dict) -> list[str]:
    """Schema violations of a fit document (needs the ``jsonschema`` package)."""
    try:
        import jsonschema
    except ImportError as exc:  # pragma: no cover - jsonschema is a test dependency
        raise ClutchfitError("checking against the schema needs the jsonschema package") from exc
    validator = jsonschema.Draft202012Validator(schema())
    return [
        f"{'/'.join(map(str, e.path)) or '(top)'}: {e.message}"
        for e in sorted(validator.iter_errors(document), key=lambda e: list(e.path))
    ]


def export_json(fit, path, force=False) -> Path:
    """The parameter-set file itself, checked against the schema when jsonschema is there."""
    from .fit.result import _clean

    doc = _clean(fit.to_dict())
    try:
        errors = schema_errors(doc)
    except ClutchfitError:
        errors = []
    if errors:
        raise ClutchfitError(f"fit does not match its schema: {errors[0]}")
    return atomic_write(path, json.dumps(doc, indent=2, ensure_ascii=False) + "\n", force=force)


def export_csv(fit, path, freq_hz, amplitude_deg, source=None, force=False) -> Path:
    """k′, k″, η, Δd, ψ over a frequency × amplitude grid, in the spectrum file's units."""
    from .spectra import spectra

    f = np.asarray(freq_hz, float)
    a = np.asarray(amplitude_deg, float)
    spec = spectra(fit, None, f[:, None], a[None, :])
    table = spec.to_pandas().sort_values(["amplitude_deg", "frequency_hz"])
    lines = [f"# model: {fit.model.name}"]
    if source is not None:
        digest = hashlib.sha256(Path(source).read_bytes()).hexdigest()
        lines += [f"# fit: {Path(source).name}", f"# fit_sha256: {digest}"]
    lines += [f"# torque_at: {fit.model.options.torque_at}", "# convention: signed"]
    text = "\n".join(lines) + "\n" + table.to_csv(index=False, float_format="%.10g")
    return atomic_write(path, text, force=force)


def export(
    fit, path, fmt, source=None, freq_hz=None, amplitude_deg=None, internal_step=1e-4, force=False
) -> Path:
    """Write ``fit`` in format ``fmt`` (json, csv or fmu)."""
    if fmt not in FORMATS:
        raise unknown("export format", fmt, FORMATS)
    if fmt == "json":
        return export_json(fit, path, force=force)
    if fmt == "csv":
        if freq_hz is None:
            freq_hz = np.geomspace(1, 200, 100)
        if amplitude_deg is None:
            amplitude_deg = fit.data.get("amplitudes_deg") or [1.0]
        return export_csv(fit, path, freq_hz, amplitude_deg, source=source, force=force)
    from .fmu import build_fmu

    return build_fmu(fit, path, internal_step=internal_step, force=force)


def load_checked(path):
    """load_fit, then the schema (when jsonschema is there): bad files fail with one line."""
    from .fit.result import load_fit

    fit = load_fit(path)
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
        errors = schema_errors(doc)
    except ClutchfitError:
        errors = []
    if errors:
        raise InputError(f"does not match the fit schema: {errors[0]}", path)
    return fit
