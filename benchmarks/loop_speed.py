"""One steady-state loop: clutchfit.simulate against scipy.integrate.solve_ivp, same run.

Model E with Jenkins friction (defaults), 50 Hz, Θ = 1°, θm = 3°, 1000 samples per
cycle, started from rest so that the transient is included. The baseline integrates the
same equations (the network's ẋ = A x + B u from clutchfit's own matrices, and the
friction element in rate form: ż = θ̇ while it sticks, 0 while it slips) through the same
number of cycles with solve_ivp, tightening rtol until its loop area is as accurate as
clutchfit's (reference: the closed form π k″_ve Θ² + 4Tf(Θ − Tf/kf)). Prints both times
and the ratio.

Run: ``python benchmarks/loop_speed.py``.
"""

from __future__ import annotations

import math
import time

import numpy as np
from scipy.integrate import solve_ivp

import clutchfit as cf
from clutchfit.models.friction import energy_per_cycle
from clutchfit.simulate import NetworkStepper, loop_area, simulate

F_HZ, A_DEG, M_DEG, SPC = 50.0, 1.0, 3.0, 1000


def reference_area(model, p):
    th = math.radians(A_DEG)
    parts = model.evaluate(2 * math.pi * F_HZ, th, model.param_vector(p))
    return math.pi * parts["viscoelastic"][0].imag * th**2 + float(
        energy_per_cycle(p["Tf"], p["kf"], th)
    )


def baseline(model, p, cycles, rtol):
    w = 2 * math.pi * F_HZ
    amp, mean = math.radians(A_DEG), math.radians(M_DEG)
    st = NetworkStepper(model, p, 1.0 / (F_HZ * SPC))
    A, B, nx = st.A, st.B, st.nx
    Tf, kf = p["Tf"], p["kf"]
    a = Tf / kf

    def rhs(t, y):
        th, dth = mean + amp * math.cos(w * t), -amp * w * math.sin(w * t)
        x, z = y[:nx], y[nx]
        dz = dth if (abs(z) < a or z * dth < 0) else 0.0
        return np.concatenate([A @ x + B @ np.array([th, dth]), [dz]])

    y0 = np.concatenate([st.consistent_state(mean + amp, 0.0), [0.0]])
    T = 1.0 / F_HZ
    t_eval = (cycles - 1) * T + np.arange(SPC + 1) * T / SPC
    sol = solve_ivp(
        rhs, (0.0, cycles * T), y0, method="RK45", rtol=rtol, atol=rtol * 1e-3, t_eval=t_eval
    )
    th = mean + amp * np.cos(w * sol.t)
    dth = -amp * w * np.sin(w * sol.t)
    torque = st.torque(sol.y[:nx].T, th, dth) + kf * np.clip(sol.y[nx], -a, a)
    return float(np.sum(0.5 * (torque[1:] + torque[:-1]) * np.diff(th)))


def main():
    model = cf.get_model("E", friction="jenkins")
    p = model.defaults()
    ref = reference_area(model, p)
    simulate(model, p, F_HZ, A_DEG, M_DEG, samples_per_cycle=SPC)  # warm-up
    times = []
    for _ in range(20):
        t = time.perf_counter()
        loop = simulate(model, p, F_HZ, A_DEG, M_DEG, samples_per_cycle=SPC)
        times.append(time.perf_counter() - t)
    t_cf = float(np.median(times))
    err_cf = abs(loop_area(loop) / ref - 1)
    print(
        f"model E + Jenkins, {F_HZ:g} Hz, Θ = {A_DEG:g}°, θm = {M_DEG:g}°, {SPC} samples/cycle,"
        f" from rest ({loop.cycles_run} cycles to steady state)"
    )
    print(
        f"clutchfit.simulate: {t_cf * 1e3:.2f} ms per loop (median of 20), "
        f"loop-area error {err_cf:.1e}"
    )
    chosen = None
    for rtol in (1e-4, 1e-6, 1e-8, 1e-10):
        t = time.perf_counter()
        area = baseline(model, p, loop.cycles_run, rtol)
        dt = time.perf_counter() - t
        err = abs(area / ref - 1)
        print(f"solve_ivp RK45 rtol {rtol:.0e}: {dt * 1e3:9.1f} ms, loop-area error {err:.1e}")
        chosen = (rtol, dt, err)
        # both loop areas come from the same 1000-sample quadrature, whose own error
        # (about 5e-6 here) is the floor: within 10 % of clutchfit's error is a match
        if err <= 1.1 * err_cf:
            break
    rtol, dt, err = chosen
    match = "matched" if err <= 1.1 * err_cf else "best reached (still less accurate)"
    print(
        f"ratio at {match} accuracy (rtol {rtol:.0e}): {dt / t_cf:.0f}x faster "
        f"(target >= 20x, and < 20 ms per loop: {t_cf * 1e3:.2f} ms)"
    )


if __name__ == "__main__":
    main()
