r"""One gear-rattle run: the gearbox from rest at its static deflection, through the transient,
then a measured window, with the metrics of Gaillard & Singh (2000) §7.

Engine torque :math:`T_e(t) = T_{em} + \sum_n T_n \cos(n\,\omega_f t + \phi_n)`, with the
firing frequency :math:`\omega_f = \Omega\,z/2` (z cylinders, four-stroke): at 750 rpm the
harmonics n = 1, 2, 3, 4 are the paper's 25, 50, 75 and 100 Hz.

Metrics over the window (1 s by default, the paper's "time period (1 s)"):

* ``rel_disp_deg``: amplitude of the flywheel–hub relative angle about its moving mean (the
  mean over one period of the excitation's fundamental), half its peak-to-peak;
* ``energy_nm_rad``: energy dissipated in 1 s by the clutch (dashpots and friction), the
  shaft damping and the mesh damping;
* ``max_rel_gear_acc_m_s2``: the largest relative acceleration of the gears along the line
  of action, :math:`|r_3\ddot\theta_3 - r_4\ddot\theta_4|`;
* ``rattle``: the mesh lost contact and re-impacted in the window; ``impacts_per_s``: the
  number of contact onsets (either flank) per second.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .. import units
from ..errors import OptionError
from ..models import Model
from . import kernel
from .gearbox import Gearbox
from .system import System, assemble, static_state


@dataclass(frozen=True)
class Harmonic:
    """One engine-torque harmonic: ``order`` of the firing frequency, amplitude (N·m), phase."""

    order: float
    amplitude: float
    phase: float = 0.0  # rad

    @classmethod
    def parse(cls, text: str) -> Harmonic:
        """``ORDER:AMPLITUDE[:PHASE_DEG]`` (e.g. ``2:300``)."""
        parts = str(text).split(":")
        if len(parts) not in (2, 3):
            raise OptionError(f"--harmonic {text!r}: expected ORDER:AMPLITUDE[:PHASE_DEG]")
        try:
            vals = [float(p) for p in parts]
        except ValueError:
            raise OptionError(
                f"--harmonic {text!r}: expected numbers ORDER:AMPLITUDE[:PHASE_DEG]"
            ) from None
        if not (vals[0] > 0 and math.isfinite(vals[1]) and all(map(math.isfinite, vals))):
            raise OptionError(f"--harmonic {text!r}: order must be > 0, values finite")
        phase = float(units.deg_to_rad(vals[2])) if len(vals) == 3 else 0.0
        return cls(vals[0], vals[1], phase)


@dataclass
class RattleRun:
    """A rattle run: time histories of the window (SI) and its metrics."""

    time: np.ndarray
    angles: np.ndarray  # (samples, 4): flywheel, hub, input gear, loose gear deviations
    clutch_angle: np.ndarray  # flywheel − hub (rad)
    clutch_torque: np.ndarray  # torque the clutch passes to the hub (N·m)
    mesh_deflection: np.ndarray  # r3 x3 − r4 x4 (m)
    backlash: float  # total (m)
    metrics: dict
    energy: dict  # window energies by element (N·m·rad) and the whole-run balance
    clutch: str
    rpm: float
    harmonics: tuple
    gearbox: Gearbox
    h: float
    info: dict = field(default_factory=dict)

    def to_pandas(self) -> pd.DataFrame:
        """Time histories: degrees for angles, µm for the mesh deflection."""
        return pd.DataFrame(
            {
                "time_s": self.time,
                "flywheel_deg": units.rad_to_deg(self.angles[:, 0]),
                "hub_deg": units.rad_to_deg(self.angles[:, 1]),
                "input_gear_deg": units.rad_to_deg(self.angles[:, 2]),
                "loose_gear_deg": units.rad_to_deg(self.angles[:, 3]),
                "clutch_angle_deg": units.rad_to_deg(self.clutch_angle),
                "clutch_torque_nm": self.clutch_torque,
                "mesh_deflection_um": units.m_to_um(self.mesh_deflection),
            }
        )


def resolve_clutch(clutch, params=None):
    """(label, Model, SI values) from a fit, a fit file, a Model, or a study clutch name."""
    from ..fit.result import FitResult, load_fit
    from .clutches import study_clutch

    if isinstance(clutch, Model):
        return clutch.name, clutch, dict(params if params is not None else clutch.defaults())
    if isinstance(clutch, str) and clutch.lower() in ("static", "a", "d"):
        clutch = study_clutch(clutch)
    if not isinstance(clutch, FitResult):
        clutch = load_fit(clutch)
    if (clutch.data or {}).get("kind") == "translational":
        raise OptionError(
            "rattle: this fit is of a translational rig (N/m, N); the gearbox needs a"
            " rotational clutch fit (N·m/rad)"
        )
    values = dict(clutch.params if params is None else params)
    if clutch.amplitude_law is not None:
        law = clutch.amplitude_law
        values[law.parameter] = float(law.at(np.array([law.theta_ref]), warn=False)[0])
    if not clutch.success:
        raise OptionError("rattle: the clutch fit did not converge; refit before simulating")
    return clutch.model.name, clutch.model, values


def default_step(gb: Gearbox) -> float:
    """Step size: 30 steps per period of the mesh mode (the stiffest), at most 20 µs."""
    meq = 1.0 / (gb.r3**2 / gb.J3 + gb.r4**2 / gb.J4)
    f_mesh = float(units.rad_s_to_hz(math.sqrt(gb.k_mesh / meq)))
    return min(2e-5, 1.0 / (30.0 * f_mesh))


def _potential(k1, k2, t, s):
    a = np.abs(s)
    d = np.maximum(a - t, 0.0)
    inner = np.minimum(a, t)
    return 0.5 * k1 * inner**2 + k1 * t * d + 0.5 * k2 * d**2


def stored_energy(sys: System, x, v, est) -> float:
    """Kinetic + spring + element energy of a state (deviation coordinates, SI)."""
    e = 0.5 * float(np.sum(sys.M * v * v)) + 0.5 * float(x @ sys.K @ x)
    for i, kind in enumerate(sys.kinds):
        s = float(sys.B[i] @ x)
        k1, k2, t, _ = sys.eprm[i]
        if kind == kernel.POTENTIAL:
            e += float(_potential(k1, k2, t, s))
        else:
            e += est[i] ** 2 / (2.0 * sys.eprm[i, 1])
    return e


def simulate_rattle(
    clutch="static",
    rpm: float = 750.0,
    harmonics=(Harmonic(2, 300.0),),
    gearbox: Gearbox | None = None,
    params=None,
    transient: float = 1.0,
    duration: float = 1.0,
    h: float | None = None,
    samples_per_period: int = 1000,
) -> RattleRun:
    """Run the 4-DOF gearbox with a clutch and return the window and its metrics.

    Parameters
    ----------
    clutch : "static" | "A" | "D" | FitResult | path | Model
        The study clutches by name, any fit (file), or a model with ``params``.
    rpm : float
        Engine speed.
    harmonics : sequence of Harmonic or "ORDER:AMP[:PHASE]" strings
        Orders of the firing frequency.
    gearbox : Gearbox, optional
        Default: the documented passenger-car set.
    transient, duration : float
        Seconds run before the window, and the window's length (s).
    h : float, optional
        Step size (default :func:`default_step`).
    """
    gb = gearbox or Gearbox()
    hs = tuple(x if isinstance(x, Harmonic) else Harmonic.parse(x) for x in harmonics)
    if not (rpm > 0 and math.isfinite(rpm)):
        raise OptionError(f"rpm must be > 0, got {rpm}")
    if not (transient >= 0 and duration > 0):
        raise OptionError("transient must be >= 0 s and duration > 0 s")
    label, model, values = resolve_clutch(clutch, params)
    sys = assemble(model, values, gb, rpm)
    h = float(h or default_step(gb))
    f_fire = units.rpm_to_hz(rpm) * gb.cylinders / 2.0
    homega = np.array([float(units.hz_to_rad_s(f_fire * x.order)) for x in hs], float)
    hamp = np.array([x.amplitude for x in hs], float)
    hphase = np.array([x.phase for x in hs], float)
    N = sys.K.shape[0]
    x = static_state(sys)
    # start on the rigid-body rotation the harmonics drive (so the mean speed does not drift)
    Jt = float(np.sum(sys.M))
    v = np.full(N, float(np.sum(hamp * np.sin(hphase) / np.where(homega > 0, homega, 1.0))) / Jt)
    v[sys.M == 0] = 0.0
    est = np.zeros(len(sys.kinds))  # the friction starts unloaded
    x0, v0, est0 = x.copy(), v.copy(), est.copy()
    nt = int(round(transient / h))
    nw = int(round(duration / h))
    f_low = f_fire * (min(x.order for x in hs) if hs else 1.0)
    stride = 1
    if hs:
        stride = max(1, int(2 * math.pi / (homega.max() * h * samples_per_period)))
    integ = Integrator(sys, h, homega, hamp, hphase)
    acc = integ.accumulator()
    integ.advance(x, v, est, nt, 0.0, acc, window=False)
    # the window: its accumulators from zero (the whole-run totals go on), recording on
    ng, m = len(sys.Cg), len(sys.kinds)
    acc_w = acc.copy()
    acc_w[: ng + 2 * m + 4] = 0.0
    rec = integ.advance(x, v, est, nw, nt * h, acc_w, window=True, stride=stride)
    nrec = rec.shape[0]
    t = nt * h + h * stride * np.arange(1, nrec + 1)
    X, V = rec[:, :N], rec[:, N : 2 * N]
    est_rec = rec[:, 2 * N : 2 * N + m]
    base = ng + 2 * m
    # energies of the window
    work = acc_w[ng : ng + m]
    dstore = acc_w[ng + m : ng + 2 * m]
    diss = {"clutch dashpots": acc_w[0], "shaft": acc_w[1], "drag": acc_w[2]}
    for i, name in enumerate(sys.names):
        diss[name] = work[i] - dstore[i]
    window = nw * h
    e_sum = diss["clutch dashpots"] + diss["shaft"] + diss.get("friction", 0.0) + diss["mesh"]
    # whole-run balance: input work = dissipated + stored change
    stored = stored_energy(sys, x, v, est) - stored_energy(sys, x0, v0, est0)
    inp, dtot, nltot = acc_w[base + 5], acc_w[base + 6], acc_w[base + 7]
    balance = {
        "input_work": inp,
        "dissipated": dtot + nltot,
        "stored_change": stored,
        "residual": inp - dtot - nltot - stored,
    }
    # relative angle about its moving mean over one period of the fundamental
    rel = X[:, 0] - X[:, 1]
    per = 1.0 / (f_low * h * stride)
    amp = _amplitude_about_moving_mean(rel, per)
    # steady state: the window's two halves give the same amplitude
    halves = [_amplitude_about_moving_mean(y, per) for y in np.array_split(rel, 2)]
    steady = abs(halves[0] - halves[1]) / max(amp, 1e-300)
    # clutch torque on the hub
    Kc = sys.Kgroups["clutch"]
    tau = -(X @ Kc[1] + V @ sys.Cg[0][1])
    if sys.mean_free:  # the mean torque the network does not carry
        tau = tau + sys.mean_torque
    for i, name in enumerate(sys.names):
        s = X @ sys.B[i]
        if name == "friction":
            tau = tau + est_rec[:, i]
        elif name == "clutch spring":
            k1, k2, tt, _ = sys.eprm[i]
            from ..models.network import two_stage_torque

            tau = tau + two_stage_torque(s, k1, k2, tt)
    mesh = X @ sys.B[sys.mesh]
    impacts = acc_w[base + 2]
    metrics = {
        "rel_disp_deg": float(units.rad_to_deg(amp)),
        "energy_nm_rad": float(e_sum / window),
        "max_rel_gear_acc_m_s2": float(acc_w[base + 1]),
        "rattle": bool(impacts > 0),
        "impacts_per_s": float(impacts / window),
    }
    return RattleRun(
        time=t,
        angles=X[:, :4],
        clutch_angle=rel,
        clutch_torque=tau,
        mesh_deflection=mesh,
        backlash=gb.backlash,
        metrics=metrics,
        energy={"window": diss, "balance": balance},
        clutch=label,
        rpm=float(rpm),
        harmonics=hs,
        gearbox=gb,
        h=h,
        info={
            "mean_torque_nm": sys.mean_torque,
            "steps": nt + nw,
            "stride": stride,
            "halves_differ": float(steady),
            "unconverged_steps": int(acc_w[base + 4]),
        },
    )


class Integrator:
    """The compiled time step (:mod:`clutchfit.rattle.kernel`) of one assembled system."""

    def __init__(self, sys: System, h: float, homega=(), hamp=(), hphase=()):
        self.sys, self.h = sys, float(h)
        self.homega = np.asarray(homega, float)
        self.hamp = np.asarray(hamp, float)
        self.hphase = np.asarray(hphase, float)
        self.Linv = np.linalg.inv(2.0 * np.diag(sys.M) / h + sys.C + 0.5 * h * sys.K)
        self.coords, self.ecoord = sys.coordinates
        self.P = self.coords @ self.Linv
        self.Q = self.h * self.P @ self.coords.T

    def accumulator(self) -> np.ndarray:
        return kernel.accumulator(len(self.sys.Cg), len(self.sys.kinds))

    def advance(self, x, v, est, nsteps, t0, acc, window=True, stride=0):
        """Advance the state (x, v, est, in place) ``nsteps`` steps from time ``t0``.

        ``acc`` collects the energies (see :func:`clutchfit.rattle.kernel.run`), the window
        quantities only when ``window``. Returns the states recorded every ``stride`` steps,
        rows ``[x (N), v (N), element states (m), coordinate mean forces]``.
        """
        sys = self.sys
        N, m = sys.K.shape[0], len(sys.kinds)
        rows = nsteps // stride if stride > 0 else 0
        rec = np.zeros((max(rows, 1), 2 * N + m + self.coords.shape[0]))
        n = kernel.run(
            self.Linv,
            self.P,
            self.Q,
            sys.M,
            sys.K,
            sys.Cg,
            self.coords,
            self.ecoord,
            sys.kinds,
            sys.eprm,
            x,
            v,
            est,
            self.h,
            int(nsteps),
            float(t0),
            0,
            sys.fconst,
            self.hamp,
            self.homega,
            self.hphase,
            int(stride),
            0 if window else int(nsteps),
            sys.mesh,
            rec,
            acc,
        )
        return rec[:n]


def _amplitude_about_moving_mean(y, period_samples: float) -> float:
    """Half the peak-to-peak of ``y`` about its moving mean (over one period of the
    fundamental), averaged over the window's whole periods (robust to rattle's scatter)."""
    n = max(1, int(round(period_samples)))
    if y.size <= 2 * n:
        return 0.5 * float(np.ptp(y))
    c = np.concatenate([[0.0], np.cumsum(y)])
    mean = (c[n:] - c[:-n]) / n  # mean over [i, i+n)
    half = n // 2
    core = y[half : half + mean.size] - mean
    k = core.size // n
    seg = core[: k * n].reshape(k, n)
    return 0.5 * float(np.mean(seg.max(axis=1) - seg.min(axis=1)))
