r"""The compiled time step of the gearbox: an energy-consistent implicit midpoint scheme.

The system is :math:`M\ddot x + C\dot x + Kx + B^\mathsf{T} f(Bx, \dot{Bx}) = F(t)` with a
linear part (inertias, springs, dashpots; a node without inertia has a zero row of M) and a
few scalar nonlinear elements acting on relative coordinates :math:`s_e = b_e^\mathsf{T}x`:
a symmetric two-stage spring with damping outside its inner zone (the gear mesh: a dead zone
of half-width ``t`` with mesh damping only in contact; the static clutch's two stages) and the
Jenkins friction element (spring kf in series with a slider of slip torque Tf).

One step of length h, with :math:`\Delta = x_{n+1} - x_n` and :math:`\bar v = \Delta/h`,

.. math::
    M (v_{n+1} - v_n) = h\Big(\bar F - C\bar v - K\big(x_n + \tfrac{\Delta}{2}\big)
                      - \sum_e b_e \bar f_e\Big), \qquad v_{n+1} = 2\bar v - v_n,

where :math:`\bar F` is the exact mean of F over the step and :math:`\bar f_e` is the mean
force of element e along the straight path from :math:`s_e^n` to :math:`s_e^{n+1}`: the work
it absorbs divided by the path length (a discrete gradient). For a spring this is the secant
of its potential, for the friction element the exact integral of the play operator, for the
contact damping the damping force times the fraction of the path in contact. For linear
elements the scheme is the trapezoidal rule (A-stable, second order, no numerical damping).
Because every element's mean force is its exact work over the step, the discrete energy
balance holds to round-off: input work = kinetic + potential energy change + dissipation,
with no energy gained or lost at contact events however they fall inside a step.

Accuracy (tests and ``benchmarks/rattle_speed.py``): a linear gearbox (no backlash, no
friction) stays on its closed-form forced response to 1e-4 of the amplitude; over 20 ms of
rattle at the default step (30 steps per mesh period) the flywheel–hub angle is within
1e-5 of its amplitude and the mesh deflection within 0.4 % of the backlash of a 32× finer run
(the impact instants are resolved to a fraction of a step by the exact element work).

The step is solved as :math:`\Delta = L^{-1}(r - h B^\mathsf{T}\bar f(s))` with the constant
:math:`L = 2M/h + C + hK/2`, which leaves a Newton iteration in the few element
coordinates :math:`s = p - Q\bar f(s)` (monotone, hence a unique solution).
"""

from __future__ import annotations

import math

import numpy as np

try:  # pragma: no cover - exercised through both paths in the tests
    from numba import njit
except ImportError:  # pragma: no cover
    njit = None

POTENTIAL, FRICTION = 0, 1


def _twostage(s, k1, k2, t):
    a = abs(s)
    if a <= t:
        return k1 * s, 0.5 * k1 * s * s, k1
    sg = 1.0 if s > 0 else -1.0
    d = a - t
    return sg * (k1 * t + k2 * d), 0.5 * k1 * t * t + k1 * t * d + 0.5 * k2 * d * d, k2


def _contact_length(s0, s1, t):
    """Length of the straight path s0 → s1 that lies outside |s| <= t."""
    lo, hi = (s0, s1) if s0 <= s1 else (s1, s0)
    out = 0.0
    if hi > t:
        out += hi - max(lo, t)
    if lo < -t:
        out += min(hi, -t) - lo
    return out


def _element(kind, prm, s0, ds, state, h):
    """(mean force, d mean force / d ds, work, stored change, new state) of one element."""
    if kind == POTENTIAL:
        k1, k2, t, c = prm[0], prm[1], prm[2], prm[3]
        s1 = s0 + ds
        f0, v0, _ = _twostage(s0, k1, k2, t)
        f1, v1, kk1 = _twostage(s1, k1, k2, t)
        b0 = 0 if abs(s0) <= t else (1 if s0 > 0 else -1)
        b1 = 0 if abs(s1) <= t else (1 if s1 > 0 else -1)
        if b0 == b1:  # one linear piece: the mean force is exact, with no cancellation
            fb = 0.5 * (f0 + f1)
            dfb = 0.5 * kk1
            dv = fb * ds
        else:  # across a kink: the secant of the potential
            fb = (v1 - v0) / ds
            dfb = (f1 - fb) / ds
            dv = v1 - v0
        if c > 0.0:
            sg = 1.0 if ds >= 0 else -1.0
            if b0 == b1:
                L = abs(ds) if b0 != 0 else 0.0
            else:
                L = _contact_length(s0, s1, t)
            fb += c / h * sg * L
            if b1 != 0:
                dfb += c / h
        return fb, dfb, fb * ds, dv, state
    # Jenkins friction: torque T = kf (s - z), |T| <= Tf; state = T
    Tf, kf = prm[0], prm[1]
    T0 = state
    if Tf <= 0.0:
        return 0.0, 0.0, 0.0, 0.0, 0.0
    lim = Tf if ds >= 0 else -Tf
    dstar = (lim - T0) / kf  # path length until slip (same sign as ds, or zero)
    if abs(ds) <= abs(dstar):
        T1 = T0 + kf * ds
        W = T0 * ds + 0.5 * kf * ds * ds
    else:
        T1 = lim
        W = (lim * lim - T0 * T0) / (2.0 * kf) + lim * (ds - dstar)
    if abs(ds) > 1e-300 and abs(kf * ds) > 1e-12 * Tf:
        fb = W / ds
        dfb = (T1 - fb) / ds
    else:
        fb = T0 + 0.5 * kf * ds
        dfb = 0.5 * kf
    dv = (T1 * T1 - T0 * T0) / (2.0 * kf)
    return fb, dfb, W, dv, T1


def _residual(kinds, eprm, ec, s0, s, est, h, p, Q, fe, fb, dfb, W, dV, newst, g):
    """Element forces at coordinate increments ``s``, summed per coordinate into ``fb``;
    ``g`` = −(s − p + Q fbar); returns |g|²."""
    mc = s.shape[0]
    for c in range(mc):
        fb[c] = 0.0
        dfb[c] = 0.0
    for e in range(kinds.shape[0]):
        c = ec[e]
        fe[e], de, W[e], dV[e], newst[e] = _element(kinds[e], eprm[e], s0[c], s[c], est[e], h)
        fb[c] += fe[e]
        dfb[c] += de
    res = 0.0
    for c in range(mc):
        a = s[c] - p[c]
        for f in range(mc):
            a += Q[c, f] * fb[f]
        g[c] = -a
        res += a * a
    return res


def _solve_small(A, b, m):
    """Gaussian elimination with partial pivoting on an m×m system (m <= 4), in place."""
    for k in range(m):
        p = k
        for i in range(k + 1, m):
            if abs(A[i, k]) > abs(A[p, k]):
                p = i
        if p != k:
            for j in range(m):
                A[k, j], A[p, j] = A[p, j], A[k, j]
            b[k], b[p] = b[p], b[k]
        for i in range(k + 1, m):
            f = A[i, k] / A[k, k]
            for j in range(k, m):
                A[i, j] -= f * A[k, j]
            b[i] -= f * b[k]
    for k in range(m - 1, -1, -1):
        acc = b[k]
        for j in range(k + 1, m):
            acc -= A[k, j] * b[j]
        b[k] = acc / A[k, k]
    return b


def _run(
    Linv,
    P,
    Q,
    Mv,
    K,
    Cg,
    Bm,
    ec,
    kinds,
    eprm,
    x,
    v,
    est,
    h,
    nsteps,
    t0,
    fnode,
    fconst,
    hamp,
    homega,
    hphase,
    stride,
    wstart,
    mesh,
    rec,
    acc,
):
    """Advance ``nsteps`` steps in place; record every ``stride``-th state into ``rec``.

    ``Bm`` holds the distinct element coordinates (rows b), ``ec`` the coordinate of each
    element (elements on one coordinate, as the clutch's friction and spring, share one
    Newton unknown); ``Linv`` is :math:`L^{-1}`, ``P`` = B L⁻¹ and ``Q`` = h B L⁻¹ Bᵀ;
    ``mesh`` is the mesh's element index. ``rec`` rows: x, v, element states, coordinate
    mean forces.

    ``acc`` collects, from step ``wstart`` on: [0..ng) dissipation of the dashpot groups,
    [ng..ng+m) work into each nonlinear element, [ng+m..ng+2m) its stored-energy change,
    then input work, max |mesh acceleration|, impacts, steps in the window, steps whose
    Newton iteration did not converge, and the input work and dissipation since the start
    (for the energy balance).
    """
    N = x.shape[0]
    m = kinds.shape[0]  # elements
    mc = Bm.shape[0]  # their distinct coordinates
    ng = Cg.shape[0]
    r = np.zeros(N)
    dx = np.zeros(N)
    s0 = np.zeros(mc)
    s = np.zeros(mc)
    fb = np.zeros(mc)
    dfb = np.zeros(mc)
    J = np.zeros((mc, mc))
    g = np.zeros(mc)
    d = np.zeros(mc)
    strial = np.zeros(mc)
    p = np.zeros(mc)
    fe = np.zeros(m)
    W = np.zeros(m)
    dV = np.zeros(m)
    newst = np.zeros(m)
    nh = hamp.shape[0]
    ir = 0
    base = ng + 2 * m
    cm = ec[mesh] if mesh >= 0 else 0
    tm = eprm[mesh, 2] if mesh >= 0 else 0.0
    prev_contact = False
    if mesh >= 0:
        sm = 0.0
        for j in range(N):
            sm += Bm[cm, j] * x[j]
        prev_contact = abs(sm) > tm
    for n in range(nsteps):
        ta = t0 + n * h
        tb = ta + h
        # exact mean of the input over the step
        Fm = fconst[fnode]
        for k in range(nh):
            w = homega[k]
            Fm += hamp[k] * (math.sin(w * tb + hphase[k]) - math.sin(w * ta + hphase[k])) / (w * h)
        for i in range(N):
            a = 0.0
            for j in range(N):
                a += K[i, j] * x[j]
            fi = fconst[i] + (Fm - fconst[fnode] if i == fnode else 0.0)
            r[i] = 2.0 * Mv[i] * v[i] + h * (fi - a)
        for c in range(mc):
            a = 0.0
            b0 = 0.0
            for j in range(N):
                a += P[c, j] * r[j]
                b0 += Bm[c, j] * x[j]
            p[c] = a
            s0[c] = b0
        for c in range(mc):  # start: every coordinate carries its last step's mean force
            a = p[c]
            for f in range(mc):
                a -= Q[c, f] * fb[f]
            s[c] = a
        # Newton on s = p - Q fbar(s) (a monotone map), with a backtracking line search on
        # the residual: the contact damping makes fbar only piecewise smooth
        res = _residual(kinds, eprm, ec, s0, s, est, h, p, Q, fe, fb, dfb, W, dV, newst, g)
        conv = False
        for _it in range(60):
            big = 0.0
            for c in range(mc):
                big = max(big, abs(p[c]), abs(s[c]))
            if res <= (1e-13 * big) ** 2:
                conv = True
                break
            for c in range(mc):
                for f in range(mc):
                    J[c, f] = Q[c, f] * dfb[f] + (1.0 if c == f else 0.0)
            _solve_small(J, g, mc)
            small = True
            for c in range(mc):
                d[c] = g[c]
                strial[c] = s[c]
                if abs(d[c]) > 1e-15 * (abs(s0[c]) + abs(s[c])) + 1e-300:
                    small = False
            if small:  # the step is at round-off: as converged as it gets
                conv = True
                break
            lam = 1.0
            for _ls in range(30):
                for c in range(mc):
                    s[c] = strial[c] + lam * d[c]
                rt = _residual(kinds, eprm, ec, s0, s, est, h, p, Q, fe, fb, dfb, W, dV, newst, g)
                if rt < res:
                    break
                lam *= 0.5
            res = rt
        if not conv:
            acc[base + 4] += 1.0
        # (the element forces, works and states are those of the last evaluation, at s)
        for i in range(N):
            a = r[i]
            for c in range(mc):
                a -= h * Bm[c, i] * fb[c]
            r[i] = a
        for i in range(N):
            a = 0.0
            for j in range(N):
                a += Linv[i, j] * r[j]
            dx[i] = a
        inw = n >= wstart
        # energy bookkeeping (mean velocities dx / h)
        pin = Fm * dx[fnode]
        for i in range(N):
            if i != fnode:
                pin += fconst[i] * dx[i]
        for gi in range(ng):
            dd = 0.0
            for i in range(N):
                a = 0.0
                for j in range(N):
                    a += Cg[gi, i, j] * dx[j]
                dd += dx[i] * a
            dd /= h
            if inw:
                acc[gi] += dd
            acc[base + 6] += dd
        for e in range(m):
            if inw:
                acc[ng + e] += W[e]
                acc[ng + m + e] += dV[e]
            acc[base + 7] += W[e] - dV[e]
        acc[base + 5] += pin
        if inw:
            acc[base] += pin
        # the mesh: contact onsets and the relative acceleration of the gears
        if mesh >= 0:
            sm = 0.0
            am = 0.0
            for j in range(N):
                sm += Bm[cm, j] * (x[j] + dx[j])
                if Mv[j] > 0.0:
                    am += Bm[cm, j] * (2.0 * (dx[j] / h - v[j])) / h
            contact = abs(sm) > tm
            if inw:
                if abs(am) > acc[base + 1]:
                    acc[base + 1] = abs(am)
                if contact and not prev_contact:
                    acc[base + 2] += 1.0
                acc[base + 3] += 1.0
            prev_contact = contact
        for i in range(N):
            x[i] += dx[i]
            if Mv[i] > 0.0:
                v[i] = 2.0 * dx[i] / h - v[i]
            else:
                v[i] = dx[i] / h
        for e in range(m):
            est[e] = newst[e]
        if stride > 0 and (n + 1) % stride == 0 and ir < rec.shape[0]:
            for i in range(N):
                rec[ir, i] = x[i]
                rec[ir, N + i] = v[i]
            for e in range(m):
                rec[ir, 2 * N + e] = est[e]
            for c in range(mc):
                rec[ir, 2 * N + m + c] = fb[c]
            ir += 1
    return ir


if njit is not None:
    _twostage = njit(cache=True, inline="always")(_twostage)
    _contact_length = njit(cache=True, inline="always")(_contact_length)
    _element = njit(cache=True)(_element)
    _solve_small = njit(cache=True)(_solve_small)
    _residual = njit(cache=True)(_residual)
    run = njit(cache=True)(_run)
else:  # pragma: no cover
    run = _run

ACC_FIELDS = (
    "input",
    "max_acc",
    "impacts",
    "steps",
    "unconverged",
    "input_total",
    "damp_total",
    "nl_total",
)


def accumulator(ng: int, m: int) -> np.ndarray:
    return np.zeros(ng + 2 * m + len(ACC_FIELDS))
