"""FitResult: parameters, uncertainty, metrics, report, JSON round trip."""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .. import units
from .._files import atomic_write
from ..errors import InputError
from ..models import get_model

SCHEMA = "clutchfit.fit/1"


def _now() -> str:
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    t = (
        _dt.datetime.fromtimestamp(int(epoch), _dt.UTC)
        if epoch
        else _dt.datetime.now(_dt.UTC).replace(microsecond=0)
    )
    return t.isoformat().replace("+00:00", "Z")


@dataclass
class FitResult:
    """The outcome of :func:`clutchfit.fit`.

    Attributes
    ----------
    success : bool
        True only when IPOPT converged at the best start.
    params : dict
        SI values of every model parameter (free and fixed).
    stderr, ci95 : dict
        Standard errors and 95 % intervals of the free parameters (Gauss–Newton
        covariance scaled by the residual variance); None for fixed ones.
    correlation : pandas.DataFrame
        Correlation matrix of the free parameters.
    identifiable : dict
        False (with a reason in ``notes``) where the data cannot pin a parameter down.
    metrics : dict
        Residual metrics per quantity, cost, AIC, BIC.
    solver : dict
        ``status``, ``success``, ``iterations``, ``starts``, ``starts_at_best``, ...
    """

    model: object
    params: dict
    free: list
    stderr: dict
    ci95: dict
    correlation: pd.DataFrame
    identifiable: dict
    notes: list
    metrics: dict
    solver: dict
    options: dict
    data: dict
    success: bool
    message: str = ""
    created: str = field(default_factory=_now)
    version: str = ""
    estimates: dict | None = None
    units: dict | None = None
    amplitude_law: object = None
    amplitude_stderr: dict | None = None
    knot: dict | None = None

    def __post_init__(self):
        if self.estimates is None:
            self.estimates = {n: self.params[n] for n in self.free}
        if self.units is None:
            self.units = {n: self.model.parameter(n).unit for n in self.free}

    @property
    def amplitude_dependent(self) -> dict | None:
        """The amplitude law as in the fit file, or None."""
        if self.amplitude_law is None:
            return None
        return self.amplitude_law.to_dict(self.amplitude_stderr)

    # -- evaluation ------------------------------------------------------------------------
    def param_matrix(self, amp, params=None):
        """Parameter vector, or with an amplitude law a matrix with a column per amplitude."""
        params = self.params if params is None else params
        vec = self.model.param_vector(params)
        if self.amplitude_law is None:
            return vec
        amp = np.atleast_1d(np.asarray(amp, float))
        P = np.repeat(vec[:, None], amp.size, axis=1)
        P[self.model.param_names.index(self.amplitude_law.parameter)] = self.amplitude_law.at(amp)
        return P

    def predict_grid(self, freq_hz, amplitude_deg) -> dict:
        """Model k′, k″, η at frequencies (Hz) for one amplitude (deg), SI."""
        omega = units.hz_to_rad_s(np.asarray(freq_hz, float))
        amp = np.full(omega.shape, float(units.deg_to_rad(amplitude_deg)))
        k = self.model.evaluate(omega, amp, self.param_matrix(amp))["total"]
        return {"storage": k.real, "loss": k.imag, "eta": k.imag / k.real}

    def predict(self, data) -> dict:
        """Model values and weighted residuals at the points of a spectrum."""
        from .core import default_weights

        k = self.model.evaluate(data.omega, data.amplitude, self.param_matrix(data.amplitude))
        k = k["total"]
        q = k.imag if data.loss_kind == "loss" else k.imag / k.real
        ws, wl = default_weights(data)
        return {
            "storage": k.real,
            "loss": q,
            "r_storage": (k.real - data.storage) * ws,
            "r_loss": (q - data.loss) * wl,
        }

    # -- text --------------------------------------------------------------------------
    def fit_report(self) -> str:
        """A human-readable report: parameters with units, intervals, metrics, solver."""
        o = self.options
        lines = [
            f"[[Model]] {self.model.name}: {self.model.network.structure}",
            f"    friction={o.get('friction')}, inertia={o.get('inertia')}, "
            f"torque_at={o.get('torque_at')}",
            "[[Fit]]",
            f"    success: {self.success}" + (f" ({self.message})" if self.message else ""),
            f"    data: {self.data.get('path')} ({self.data.get('n_points')} points)",
            f"    starts: {self.solver.get('starts')}, reached best: "
            f"{self.solver.get('starts_at_best')}, iterations at best: "
            f"{self.solver.get('iterations')}"
            + (f", time {self.solver['time_s']:.3f} s" if "time_s" in self.solver else ""),
            f"    cost: {self.metrics['cost']:.6g}, AIC: {self.metrics['aic']:.2f}, "
            f"BIC: {self.metrics['bic']:.2f}",
            f"    rms weighted residual: k′ {self.metrics['rms_storage']:.4g}, "
            f"loss {self.metrics['rms_loss']:.4g}",
            "[[Parameters]]",
            f"    {'name':<11}{'value (SI)':>14} {'unit':<10}{'± stderr':>12}"
            f"{'95 % interval':>28}   {'display':>14}",
        ]
        law = self.amplitude_law
        kind = self.data.get("kind", "rotational")

        def display(v, unit):
            if kind == "translational":
                return v, units.unit_label(unit, kind)
            return units.param_to_display(v, unit)

        for name in self.free:
            v = self.estimates[name]
            unit = self.units[name]
            dv, du = display(v, unit)
            se = self.stderr.get(name)
            lo, hi = self.ci95.get(name) or (math.nan, math.nan)
            flag = "" if self.identifiable.get(name, True) else "  (not identifiable)"
            lines.append(
                f"    {name:<11}{v:>14.6g} {unit:<10}{se:>12.3g}"
                f"   [{lo:>11.5g}, {hi:>11.5g}]   {dv:>10.5g} {du}{flag}"
            )
        for name in self.model.param_names:
            if name in self.free or (law is not None and name == law.parameter):
                continue
            v = self.params[name]
            unit = units.unit_label(self.model.parameter(name).unit, kind)
            dv, du = display(v, unit)
            lines.append(
                f"    {name:<11}{v:>14.6g} {unit:<10}{'(fixed)':>12}{'':>31}{dv:>10.5g} {du}"
            )
        if law is not None:
            lines.append(
                f"[[Amplitude law]] {law.parameter}: {law.law}, θref = "
                f"{float(units.rad_to_deg(law.theta_ref)):g}°; value at θref "
                f"{law.reference_value():.6g} {self.model.parameter(law.parameter).unit}"
            )
        if self.knot is not None:
            k = self.knot
            lines.append(
                f"[[Knot]] {k['freq_hz']:.6g} Hz, ψk = {k['psi_nm']:.6g} N·m "
                f"({'fixed' if k['fixed'] else 'fitted'}; largest relative miss "
                f"{k['max_relative_miss']:.2g})"
            )
        if len(self.free) > 1:
            corr = self.correlation
            pairs = [
                (a, b, corr.loc[a, b])
                for i, a in enumerate(self.free)
                for b in self.free[i + 1 :]
                if abs(corr.loc[a, b]) > 0.9
            ]
            if pairs:
                lines.append("[[Correlations]] (|ρ| > 0.9)")
                lines += [f"    C({a}, {b}) = {c:+.4f}" for a, b, c in pairs]
        for n in self.notes:
            lines.append(f"    note: {n}")
        return "\n".join(lines)

    # -- JSON ------------------------------------------------------------------------
    def to_dict(self) -> dict:
        params = {}
        law_param = self.amplitude_law.parameter if self.amplitude_law is not None else None
        for name in self.model.param_names:
            prm = self.model.parameter(name)
            free = name in self.free
            params[name] = {
                "value": self.params[name],
                "unit": units.unit_label(prm.unit, self.data.get("kind", "rotational")),
                "stderr": self.stderr.get(name) if free else None,
                "ci95": list(self.ci95[name]) if free and self.ci95.get(name) else None,
                "fixed": not free and name != law_param,
                "identifiable": bool(self.identifiable.get(name, True)) if free else None,
            }
            if name == law_param:
                params[name]["amplitude_dependent"] = True
        estimates = {
            n: {
                "value": self.estimates[n],
                "unit": self.units[n],
                "stderr": self.stderr.get(n),
                "ci95": list(self.ci95[n]) if self.ci95.get(n) else None,
                "identifiable": bool(self.identifiable.get(n, True)),
            }
            for n in self.free
        }
        out = {
            "schema": SCHEMA,
            "model": self.model.name,
            "options": self.options,
            "parameters": params,
            "estimates": estimates,
            "correlation": {
                "names": list(self.free),
                "matrix": [[_f(x) for x in row] for row in self.correlation.to_numpy()],
            },
            "metrics": self.metrics,
            # wall time is in the report, not in the file: same inputs, same file
            "solver": {k: v for k, v in self.solver.items() if k != "time_s"},
            "success": self.success,
            "message": self.message,
            "notes": self.notes,
            "data": self.data,
            "clutchfit_version": self.version,
            "created": self.created,
        }
        if self.amplitude_dependent is not None:
            out["amplitude_dependent"] = self.amplitude_dependent
        if self.knot is not None:
            out["knot"] = self.knot
        return out

    def to_json(self, path, force: bool = False) -> Path:
        """Write the fit file atomically; an existing file needs ``force=True``."""
        text = json.dumps(_clean(self.to_dict()), indent=2, ensure_ascii=False) + "\n"
        return atomic_write(path, text, force=force)

    @classmethod
    def from_dict(cls, d: dict, path="<dict>") -> FitResult:
        try:
            if d.get("schema") != SCHEMA:
                raise InputError(
                    f"schema is {d.get('schema')!r}, expected {SCHEMA!r}", path, column="schema"
                )
            opts = dict(d["options"])
            model = get_model(d["model"], **{k: opts[k] for k in _MODEL_OPTION_KEYS if k in opts})
            prm = d["parameters"]
            params = {n: float(prm[n]["value"]) for n in model.param_names}
            est = d.get("estimates")
            if est is None:  # written before the estimates section existed
                est = {n: prm[n] for n in model.param_names if not prm[n]["fixed"]}
            free = list(est)
            stderr = {n: _nf(est[n]["stderr"]) for n in free}
            ci95 = {
                n: tuple(_nf(x) for x in est[n]["ci95"]) if est[n]["ci95"] else None for n in free
            }
            ident = {n: bool(est[n].get("identifiable", True)) for n in free}
            law = None
            if d.get("amplitude_dependent"):
                from ..models.amplitude import AmplitudeLaw

                law = AmplitudeLaw.from_dict(d["amplitude_dependent"])
            corr = d["correlation"]
            corr_df = pd.DataFrame(
                np.array([[_nf(x) for x in r] for r in corr["matrix"]], float).reshape(
                    len(corr["names"]), len(corr["names"])
                ),
                index=corr["names"],
                columns=corr["names"],
            )
            return cls(
                model=model,
                params=params,
                free=free,
                stderr=stderr,
                ci95=ci95,
                correlation=corr_df,
                identifiable=ident,
                notes=list(d.get("notes", [])),
                metrics=dict(d["metrics"]),
                solver=dict(d["solver"]),
                options=opts,
                data=dict(d["data"]),
                success=bool(d["success"]),
                message=d.get("message", ""),
                created=d.get("created", ""),
                version=d.get("clutchfit_version", ""),
                estimates={n: float(est[n]["value"]) for n in free},
                units={n: est[n].get("unit", "") for n in free},
                amplitude_law=law,
                amplitude_stderr=(d.get("amplitude_dependent") or {}).get("stderr"),
                knot=d.get("knot"),
            )
        except InputError:
            raise
        except KeyError as exc:
            raise InputError(f"missing key {exc.args[0]!r} in fit file", path) from None
        except (TypeError, ValueError, AttributeError) as exc:
            raise InputError(f"malformed fit file ({exc})", path) from None


_MODEL_OPTION_KEYS = ("friction", "inertia", "torque_at", "friction_storage", "friction_law")


def _f(x):
    x = float(x)
    return x if math.isfinite(x) else None


def _nf(x):
    return math.nan if x is None else float(x)


def _clean(obj):
    """JSON-safe: numpy scalars to Python, non-finite floats to null."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.bool_ | bool):
        return bool(obj)
    if isinstance(obj, np.integer | int):
        return int(obj)
    if isinstance(obj, np.floating | float):
        return _f(obj)
    return obj


def load_fit(path) -> FitResult:
    """Read a fit file written by :meth:`FitResult.to_json`."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("no such file", path) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read fit file ({exc})", path) from None
    try:
        d = json.loads(text)
    except json.JSONDecodeError as exc:
        raise InputError(
            f"not JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})", path
        ) from None
    if not isinstance(d, dict):
        raise InputError("a fit file holds a JSON object", path)
    return FitResult.from_dict(d, path)
