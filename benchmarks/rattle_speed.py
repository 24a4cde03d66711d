"""One second of gear rattle: clutchfit.rattle against scipy.integrate.solve_ivp, same run.

The Table 2 system (750 rpm, one 300 N·m harmonic at 25 Hz, where every clutch rattles)
with the static clutch and with model D. The baseline integrates the same equations (the
assembled matrices of clutchfit.rattle.system; the mesh dead zone with damping in contact;
the Jenkins friction in rate form, dT/dt = kf ds/dt while it sticks; a massless node's
velocity from its force balance) with solve_ivp RK45.

Matched accuracy: both start from the same state after a 0.5 s transient and run 20 ms
(about three impacts); their error is the largest deviation of the flywheel–hub angle
(relative to its amplitude) and of the mesh deflection (relative to the backlash) from a
reference, clutchfit at h/32 (checked against solve_ivp DOP853 at rtol 1e-10). The
baseline's rtol is tightened until it is at least as accurate as clutchfit at its default
step. Then both simulate 1 s; the ratio of wall times is printed, and clutchfit's simulated
seconds per second of wall time.

Run: ``python benchmarks/rattle_speed.py``.
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import solve_ivp

from clutchfit import units
from clutchfit.rattle import Gearbox
from clutchfit.rattle.kernel import FRICTION
from clutchfit.rattle.run import Integrator, default_step, resolve_clutch
from clutchfit.rattle.system import assemble, static_state

RPM, ORDER, AMP = 750.0, 1, 300.0
HORIZON = 0.02


def setup(name):
    gb = Gearbox()
    _, model, values = resolve_clutch(name)
    sys = assemble(model, values, gb, RPM)
    w = float(units.hz_to_rad_s(units.rpm_to_hz(RPM) * gb.cylinders / 2.0 * ORDER))
    return gb, sys, w


def clutchfit_run(sys, w, h, x, v, est, t0, steps, stride):
    integ = Integrator(sys, h, [w], [AMP], [0.0])
    x, v, est = x.copy(), v.copy(), est.copy()
    rec = integ.advance(x, v, est, steps, t0, integ.accumulator(), stride=stride)
    return rec, (x, v, est)


def rhs_factory(sys, w):
    N = sys.K.shape[0]
    inert = np.flatnonzero(sys.M > 0)
    mless = np.flatnonzero(sys.M == 0)
    nI = inert.size
    C = sys.C
    fr = [i for i, k in enumerate(sys.kinds) if k == FRICTION]
    pot = [i for i, k in enumerate(sys.kinds) if k != FRICTION]
    Cmm = C[np.ix_(mless, mless)]

    def element_forces(x, vel, T):
        f = np.zeros(len(sys.kinds))
        for i in pot:
            k1, k2, t, c = sys.eprm[i]
            s = sys.B[i] @ x
            a = abs(s)
            if a <= t:
                f[i] = k1 * s
            else:
                f[i] = math.copysign(k1 * t + k2 * (a - t), s) + c * (sys.B[i] @ vel)
        for j, i in enumerate(fr):
            f[i] = T[j]
        return f

    def rhs(t, y):
        x = y[:N]
        vel = np.zeros(N)
        vel[inert] = y[N : N + nI]
        T = y[N + nI :]
        F = sys.fconst.copy()
        F[0] += AMP * math.cos(w * t)
        if mless.size:  # massless nodes: their force balance gives their velocity
            # (no nonlinear element acts on them in these clutches)
            r = F[mless] - sys.K[mless] @ x - C[np.ix_(mless, inert)] @ vel[inert]
            vel[mless] = np.linalg.solve(Cmm, r)
        fe = element_forces(x, vel, T)
        force = F - sys.K @ x - C @ vel - sys.B.T @ fe
        acc = force[inert] / sys.M[inert]
        dT = np.zeros(len(fr))
        for j, i in enumerate(fr):
            Tf, kf = sys.eprm[i, 0], sys.eprm[i, 1]
            sd = sys.B[i] @ vel
            stuck = not ((T[j] >= Tf and sd > 0) or (T[j] <= -Tf and sd < 0))
            dT[j] = kf * sd if stuck else 0.0
        return np.concatenate([vel, acc, dT])

    def pack(x, v, est):
        return np.concatenate([x, v[inert], est[fr]])

    return rhs, pack


def errors(sys, gb, rec_x, ref_x):
    rel = rec_x[:, 0] - rec_x[:, 1]
    rref = ref_x[:, 0] - ref_x[:, 1]
    mesh = rec_x @ sys.B[sys.mesh]
    mref = ref_x @ sys.B[sys.mesh]
    e_rel = np.max(np.abs(rel - rref)) / (0.5 * np.ptp(rref))
    e_mesh = np.max(np.abs(mesh - mref)) / gb.backlash
    return max(e_rel, e_mesh), e_rel, e_mesh


def bench(name):
    gb, sys, w = setup(name)
    h = default_step(gb)
    N = sys.K.shape[0]
    x0 = static_state(sys)
    v0 = np.zeros(N)
    v0[sys.M > 0] = 0.0
    est0 = np.zeros(len(sys.kinds))
    # the common start: after 0.5 s of transient (fine steps)
    href = h / 32
    n05 = int(round(0.5 / href))
    _, (xs, vs, es) = clutchfit_run(sys, w, href, x0, v0, est0, 0.0, n05, 0)
    t0 = n05 * href
    nh = int(round(HORIZON / h))
    ref, _ = clutchfit_run(sys, w, href, xs, vs, es, t0, nh * 32, 32)
    rec, _ = clutchfit_run(sys, w, h, xs, vs, es, t0, nh, 1)
    t_eval = t0 + h * np.arange(1, nh + 1)
    e_cf = errors(sys, gb, rec[:, :N], ref[:, :N])
    rhs, pack = rhs_factory(sys, w)
    y0 = pack(xs, vs, es)
    scale = np.abs(y0) + 1e-6
    check = solve_ivp(
        rhs, (t0, t_eval[-1]), y0, method="DOP853", rtol=1e-10, atol=1e-13 * scale, t_eval=t_eval
    )
    e_check = errors(sys, gb, check.y[:N].T, ref[:, :N])
    print(
        f"\n{name}: step {h:.3g} s; clutchfit error {e_cf[0]:.2e} (angle {e_cf[1]:.1e}, "
        f"mesh {e_cf[2]:.1e}); DOP853 rtol 1e-10 vs reference {e_check[0]:.1e}"
    )
    matched = None
    for rtol in (1e-3, 3e-4, 1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, 1e-8, 1e-9):
        sol = solve_ivp(
            rhs,
            (t0, t_eval[-1]),
            y0,
            method="RK45",
            rtol=rtol,
            atol=rtol * 1e-3 * scale,
            t_eval=t_eval,
        )
        e = errors(sys, gb, sol.y[:N].T, ref[:, :N])
        print(f"  RK45 rtol {rtol:.0e}: error {e[0]:.2e}, {sol.nfev} evaluations")
        if e[0] <= e_cf[0]:
            matched = rtol
            break
    if matched is None:
        matched = 1e-9
        print("  RK45 did not reach clutchfit's accuracy; timing at rtol 1e-9")
    # 1 s of simulated time, both
    steps = int(round(1.0 / h))
    times = []
    for _ in range(5):
        t = time.perf_counter()
        clutchfit_run(sys, w, h, x0, v0, est0, 0.0, steps, 0)
        times.append(time.perf_counter() - t)
    t_cf = float(np.median(times))
    t = time.perf_counter()
    sol = solve_ivp(
        rhs,
        (0.0, 1.0),
        pack(x0, v0, est0),
        method="RK45",
        rtol=matched,
        atol=matched * 1e-3 * scale,
    )
    t_ivp = time.perf_counter() - t
    print(
        f"  1 s simulated: clutchfit {t_cf:.3f} s ({1.0 / t_cf:.1f} s simulated per s), "
        f"solve_ivp RK45 rtol {matched:.0e} {t_ivp:.1f} s ({sol.nfev} evaluations, "
        f"status {sol.status})  ratio {t_ivp / t_cf:.0f}x"
    )
    return t_cf, t_ivp


def main():
    # compile once outside the timings
    gb, sys, w = setup("static")
    clutchfit_run(
        sys,
        w,
        1e-5,
        static_state(sys),
        np.zeros(sys.K.shape[0]),
        np.zeros(len(sys.kinds)),
        0.0,
        10,
        0,
    )
    rows = [(name, *bench(name)) for name in ("static", "D")]
    print("\nclutch  clutchfit s  solve_ivp s  ratio  simulated s per wall s")
    for name, a, b in rows:
        print(f"{name:<7} {a:11.3f} {b:12.1f} {b / a:6.0f}x {1.0 / a:10.1f}")


if __name__ == "__main__":
    main()
