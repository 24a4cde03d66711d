r"""Time domain: a clutch model on the rig under a prescribed angle θ(t) = θm + Θ cos ωt.

The visco-elastic network gives, for its internal nodes q (node 1 prescribed, node 3 held),

.. math:: M\dot v + C v + K q = -K_{i1}\theta_1 - C_{i1}\dot\theta_1, \qquad \dot q = v,

a descriptor (DAE) system where a node has no inertia. It is integrated by the trapezoidal
rule (A-stable, second order), started consistent with the constraints of the massless
nodes, so that their algebraic equations hold at every step. The step is linear and time
invariant, :math:`z_{n+1} = \Phi z_n + \Gamma(u_n + u_{n+1})`; it is run in the
eigenvector coordinates of Φ as first-order recursive filters (``scipy.signal.lfilter``).

The friction element lies between node 1 and node 3, so it sees the prescribed angle
itself: its torque is the play operator of θ1 (the paper's stick / positive slip / negative
slip states), exactly. The run goes through the transient, cycle by cycle, until two
consecutive cycles agree (``rtol``), and returns whole steady cycles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import linalg
from scipy.signal import lfilter

from . import units
from .errors import OptionError
from .models import Model, get_model
from .models.friction import backlash_jenkins_torque, play_operator, slip_torque


@dataclass
class Loop:
    """Steady cycles of a simulated (or measured) loop, SI."""

    time: np.ndarray
    angle: np.ndarray
    torque: np.ndarray
    freq_hz: float
    amplitude: float
    mean: float
    cycles_run: int = 0
    converged: bool = True

    def to_pandas(self) -> pd.DataFrame:
        return pd.DataFrame(
            {
                "time_s": self.time,
                "angle_deg": units.rad_to_deg(self.angle),
                "torque_nm": self.torque,
            }
        )


class NetworkStepper:
    """The trapezoidal step of a network's equations, for one parameter set.

    State x = [q (every internal node), v (the nodes with inertia)]. A massless node's
    velocity is not a state: its force balance C_mm v_m = −K_m q − C_mI v_I − K_m1 θ1 − C_m1 θ̇1
    gives it from the state and the input, which turns the descriptor system into an
    ordinary one, ẋ = A x + B u with u = [θ1, θ̇1].
    """

    def __init__(self, model: Model, values: dict, h: float):
        net = model.network
        K, C, M = net.matrices(values)
        inner = list(range(2, K.shape[0]))
        n = len(inner)
        self.n = n
        self.rows_out = (K[1], C[1])  # node 3
        self.rows_in = (K[0], C[0])  # node 1
        self.torque_at = model.options.torque_at
        if n == 0:
            self.nx = 0
            return
        Kii, Cii, Mii = K[np.ix_(inner, inner)], C[np.ix_(inner, inner)], M[np.ix_(inner, inner)]
        Ki1, Ci1 = K[inner, 0], C[inner, 0]
        inert = [i for i in range(n) if Mii[i, i] > 0]
        m = [i for i in range(n) if Mii[i, i] == 0]
        nI = len(inert)
        self.nx = nx = n + nI
        # velocity of every internal node: v = Sv x + Tv u
        Sv, Tv = np.zeros((n, nx)), np.zeros((n, 2))
        for j, i in enumerate(inert):
            Sv[i, n + j] = 1.0
        if m:
            Cmm = Cii[np.ix_(m, m)]
            if np.linalg.matrix_rank(Cmm) < len(m):
                raise OptionError(
                    f"model {model.name}: a massless node without a dashpot has no dynamics;"
                    " give it an inertia"
                )
            rhs_x = np.zeros((len(m), nx))
            rhs_x[:, :n] = -Kii[m]
            rhs_x -= Cii[np.ix_(m, inert)] @ Sv[inert] if inert else 0.0
            rhs_u = np.zeros((len(m), 2))
            rhs_u[:, 0] = -Ki1[m]
            rhs_u[:, 1] = -Ci1[m]
            Sv[m] = np.linalg.solve(Cmm, rhs_x)
            Tv[m] = np.linalg.solve(Cmm, rhs_u)
        A = np.zeros((nx, nx))
        B = np.zeros((nx, 2))
        A[:n], B[:n] = Sv, Tv
        if inert:
            MI = np.diag(1.0 / np.diag(Mii)[inert])
            A[n:, :n] = -MI @ Kii[inert]
            A[n:] += -MI @ Cii[inert] @ Sv
            B[n:, 0] = -MI @ Ki1[inert]
            B[n:, 1] = -MI @ Ci1[inert]
            B[n:] += -MI @ Cii[inert] @ Tv
        self.A, self.B, self.Sv, self.Tv = A, B, Sv, Tv
        self.Kii, self.Ki1 = Kii, Ki1
        L = np.eye(nx) - 0.5 * h * A
        lu = linalg.lu_factor(L)
        self.Phi = linalg.lu_solve(lu, np.eye(nx) + 0.5 * h * A)
        self.Gam = linalg.lu_solve(lu, 0.5 * h * B)
        lam, V = linalg.eig(self.Phi)
        self.modal = np.linalg.cond(V) < 1e8
        if self.modal:
            self.lam, self.V, self.Vinv = lam, V, linalg.inv(V)

    def consistent_state(self, th1, dth1):
        """Rest at the static equilibrium of θ1."""
        x = np.zeros(self.nx)
        try:
            x[: self.n] = np.linalg.solve(self.Kii, -self.Ki1 * th1)
        except np.linalg.LinAlgError:
            pass
        return x

    def run(self, x0, u):
        """States x_0 … x_N for inputs u (N+1, 2) from x0."""
        N = u.shape[0] - 1
        w = (u[:-1] + u[1:]) @ self.Gam.T  # (N, nx): input of step k -> k+1
        if self.modal:
            xi0 = self.Vinv @ x0
            wm = w @ self.Vinv.T
            xi = np.empty((N + 1, self.nx), complex)
            xi[0] = xi0
            for j in range(self.nx):
                lam = self.lam[j]
                y, _ = lfilter([1.0], [1.0, -lam], wm[:, j], zi=[lam * xi0[j]])
                xi[1:, j] = y
            return (xi @ self.V.T).real
        x = np.empty((N + 1, self.nx))
        x[0] = x0
        for k in range(N):
            x[k + 1] = self.Phi @ x[k] + w[k]
        return x

    def torque(self, x, th1, dth1):
        """Network torque at the sensor for states x and input angle/rate."""
        n = self.n
        Krow, Crow = self.rows_in if self.torque_at == "input" else self.rows_out
        t = Krow[0] * th1 + Crow[0] * dth1
        if n:
            u = np.column_stack([th1, dth1])
            v = x @ self.Sv.T + u @ self.Tv.T
            t = t + x[:, :n] @ Krow[2:] + v @ Crow[2:]
        return t if self.torque_at == "input" else -t


def _resolve(source, params):
    """(model, params dict, fit or None) from a FitResult, a path, a Model or a name."""
    if isinstance(source, Model):
        return source, params if params is not None else source.defaults(), None
    if isinstance(source, str) and source.upper() in ("A", "B", "C", "D", "E", "STATIC"):
        m = get_model(source)
        return m, params if params is not None else m.defaults(), None
    if not hasattr(source, "model"):
        from .fit.result import load_fit

        source = load_fit(source)
    return source.model, params if params is not None else source.params, source


def simulate(
    source,
    params=None,
    freq_hz=1.0,
    amplitude_deg=1.0,
    mean_deg=0.0,
    samples_per_cycle=1000,
    cycles=1,
    transient=True,
    rtol=1e-9,
    max_cycles=20000,
) -> Loop:
    """Steady-state loop of a clutch model under θ(t) = θm + Θ cos ωt.

    Parameters
    ----------
    source : FitResult, path, Model or model name
    params : dict, optional
        SI values (default: the fit's or the model's defaults).
    freq_hz, amplitude_deg, mean_deg : float
    samples_per_cycle, cycles : int
        Sampling of the returned steady cycles, and how many.
    transient : bool
        Run from rest through the transient until consecutive cycles agree to ``rtol``
        (default); False starts the network at its discrete periodic steady state.
    """
    model, values, fit = _resolve(source, params)
    if not (freq_hz > 0 and amplitude_deg > 0) or not math.isfinite(mean_deg):
        raise OptionError("simulate needs frequency > 0 Hz, amplitude > 0 deg, finite mean")
    if int(samples_per_cycle) < 8 or int(cycles) < 1:
        raise OptionError("samples_per_cycle must be >= 8 and cycles >= 1")
    spc, cycles = int(samples_per_cycle), int(cycles)
    w = float(units.hz_to_rad_s(freq_hz))
    amp = float(units.deg_to_rad(amplitude_deg))
    mean = float(units.deg_to_rad(mean_deg))
    if fit is not None and getattr(fit, "amplitude_law", None) is not None:
        vec = fit.param_matrix(np.array([amp]), values)[:, 0]
        values = dict(zip(model.param_names, vec))
    period = 1.0 / float(freq_hz)
    h = period / spc
    stepper = NetworkStepper(model, values, h)
    opts = model.options
    Tf = kf = 0.0
    if opts.friction != "none":
        Tf = values["Tf"]
        if opts.friction_law == "centrifugal":
            Tf = slip_torque(Tf, values["muf_m_R"], amp, w)
        elif opts.friction_law == "centrifugal-torque":
            Tf = slip_torque(Tf, values["muf_m_R2"], amp, w)
        kf = values["kf"] if opts.friction in ("jenkins", "backlash") else math.inf
    gap = values.get("gap", 0.0) if opts.friction == "backlash" else None

    def friction_torque(path, state):
        if Tf <= 0:
            return 0.0 * path, state
        if gap is not None:
            return backlash_jenkins_torque(path, Tf, kf, gap, state)
        return play_operator(path, Tf, kf, 0.0 if state is None else state)

    # the input repeats exactly from one sampled cycle to the next, so the trapezoidal
    # steps of one cycle compose into a cycle map z -> P z + g (exact, not an approximation)
    ph = w * h * np.arange(spc + 1)
    th1, dth1 = mean + amp * np.cos(ph), -amp * w * np.sin(ph)
    u1 = np.column_stack([th1, dth1])
    done, converged = 0, True
    if stepper.n:
        g = stepper.run(np.zeros(stepper.nx), u1)[-1]
        P = np.linalg.matrix_power(stepper.Phi, spc)
        if transient:
            z = stepper.consistent_state(mean + amp, 0.0)
            converged = False
            scale = np.abs(np.linalg.solve(np.eye(P.shape[0]) - P, g)) + 1e-300
            while done < max_cycles:
                z_new = P @ z + g
                done += 1
                if np.all(np.abs(z_new - z) <= rtol * np.maximum(np.abs(z_new), scale)):
                    z = z_new
                    converged = True
                    break
                z = z_new
        else:
            z = np.linalg.solve(np.eye(P.shape[0]) - P, g)
    # friction: a play operator on θ1 from rest, steady after its first reversal
    _, fstate = friction_torque(th1, None)
    _, fstate = friction_torque(th1, fstate)
    done = max(done, 2)
    # the steady cycles to return
    ph = w * h * np.arange(cycles * spc + 1)
    th, dth = mean + amp * np.cos(ph), -amp * w * np.sin(ph)
    u = np.column_stack([th, dth])
    zs = stepper.run(z, u) if stepper.n else np.zeros((th.size, 0))
    tf_, _ = friction_torque(th, fstate)
    torque = (stepper.torque(zs, th, dth) + tf_ + model.network.nonlinear_torque(th, values))[:-1]
    t = h * np.arange(cycles * spc)
    return Loop(
        time=t,
        angle=th[:-1],
        torque=torque,
        freq_hz=float(freq_hz),
        amplitude=amp,
        mean=mean,
        cycles_run=done,
        converged=converged,
    )


def first_harmonic(loop: Loop):
    """(k′, k″, mean torque) of a loop over its whole cycles (N·m/rad, N·m)."""
    n = loop.time.size
    ph = units.hz_to_rad_s(loop.freq_hz) * loop.time
    c, s = np.cos(ph), np.sin(ph)
    a = 2.0 / n * np.sum(loop.torque * c)
    b = 2.0 / n * np.sum(loop.torque * s)
    return a / loop.amplitude, -b / loop.amplitude, float(np.mean(loop.torque))


def loop_area(loop: Loop) -> float:
    """∮ T dθ over the loop's whole cycles, divided by their number (N·m·rad per cycle)."""
    th = np.append(loop.angle, loop.angle[0])
    tq = np.append(loop.torque, loop.torque[0])
    cycles = max(1, round(loop.time.size * (loop.time[1] - loop.time[0]) * loop.freq_hz))
    return float(np.sum(0.5 * (tq[1:] + tq[:-1]) * np.diff(th))) / cycles


def simulate_loop(
    fit,
    freq_hz,
    amplitude_deg,
    mean_deg=0.0,
    cycles=1,
    samples_per_cycle=1000,
    params=None,
    **options,
) -> pd.DataFrame:
    """Whole steady cycles as a DataFrame ``time_s, angle_deg, torque_nm``.

    ``fit`` is a FitResult, a fit file path, or a Model (with ``params``).
    """
    loop = simulate(
        fit,
        params,
        freq_hz,
        amplitude_deg,
        mean_deg,
        samples_per_cycle=samples_per_cycle,
        cycles=cycles,
        **options,
    )
    return loop.to_pandas()


def simulate_path(source, params=None, time=None, angle=None, amplitude=None):
    """Torque (N·m) of a clutch model driven along a sampled angle path (rad), from rest.

    ``time`` must be uniformly sampled. The angle rate for the dashpots is the central
    difference of the path. ``amplitude`` (rad) picks the parameter values of a fit with an
    amplitude law (default: half the path's peak-to-peak).
    """
    model, values, fit = _resolve(source, params)
    t = np.asarray(time, float)
    th = np.asarray(angle, float)
    h = float(np.median(np.diff(t)))
    if np.max(np.abs(np.diff(t) - h)) > 1e-2 * h:
        raise OptionError("simulate_path needs uniformly sampled time (resample the record)")
    amp = float(amplitude) if amplitude is not None else 0.5 * float(np.ptp(th))
    if fit is not None and getattr(fit, "amplitude_law", None) is not None:
        vec = fit.param_matrix(np.array([amp]), values)[:, 0]
        values = dict(zip(model.param_names, vec))
    dth = np.gradient(th, h)
    stepper = NetworkStepper(model, values, h)
    u = np.column_stack([th, dth])
    if stepper.n:
        xs = stepper.run(stepper.consistent_state(th[0], 0.0), u)
    else:
        xs = np.zeros((th.size, 0))
    torque = stepper.torque(xs, th, dth) + model.network.nonlinear_torque(th, values)
    opts = model.options
    if opts.friction != "none":
        if opts.friction_law != "constant":
            raise OptionError("simulate_path: a frequency-dependent slip torque needs a harmonic")
        kf = values["kf"] if opts.friction in ("jenkins", "backlash") else math.inf
        if opts.friction == "backlash":
            torque = torque + backlash_jenkins_torque(th, values["Tf"], kf, values["gap"])[0]
        else:
            torque = torque + play_operator(th, values["Tf"], kf, 0.0)[0]
    return torque


def harmonic_balance(
    source, params=None, freq_hz=1.0, amplitude_deg=1.0, mean_deg=0.0, samples_per_cycle=4000
) -> complex:
    """First-harmonic stiffness k′ + i k″ (N·m/rad) of the steady time-domain loop.

    The frequency view of any model, the nonlinear (static) one included, at any mean
    angle: a numerical harmonic balance of :func:`simulate`.
    """
    loop = simulate(
        source, params, freq_hz, amplitude_deg, mean_deg, samples_per_cycle=samples_per_cycle
    )
    k1, k2, _ = first_harmonic(loop)
    return complex(k1, k2)
