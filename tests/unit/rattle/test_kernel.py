"""The gearbox time step: element work against closed forms, the energy balance, and the
linear system against its frequency response."""

from __future__ import annotations

import math

import numpy as np
import pytest

import clutchfit as cf
from clutchfit.models.friction import play_operator
from clutchfit.rattle import Gearbox
from clutchfit.rattle.kernel import FRICTION, POTENTIAL, _element
from clutchfit.rattle.run import Integrator, simulate_rattle, stored_energy
from clutchfit.rattle.system import assemble, static_state

from ...helpers import ROOT

rng = np.random.default_rng(20261213)


def _V(s, k1, k2, t):
    a = abs(s)
    return (
        0.5 * k1 * a * a
        if a <= t
        else 0.5 * k1 * t * t + k1 * t * (a - t) + 0.5 * k2 * (a - t) ** 2
    )


@pytest.mark.parametrize("trial", range(40))
def test_potential_element_work_is_the_potential_change_plus_contact_damping(trial):
    k1, k2, t, c, h = 0.0 if trial % 2 else 50.0, 2e8, 5e-5, 600.0, 1e-5
    s0, ds = rng.uniform(-2e-4, 2e-4), rng.uniform(-2e-4, 2e-4)
    fb, _, W, dV, _ = _element(POTENTIAL, np.array([k1, k2, t, c]), s0, ds, 0.0, h)
    assert dV == pytest.approx(_V(s0 + ds, k1, k2, t) - _V(s0, k1, k2, t), rel=1e-12, abs=1e-18)
    # damping c·(ds/h) over the part of the straight path outside |s| <= t (fine quadrature)
    path = np.linspace(s0, s0 + ds, 200001)
    outside = np.mean(np.abs(0.5 * (path[1:] + path[:-1])) > t)
    assert W - dV == pytest.approx(c * ds * ds / h * outside, rel=1e-4, abs=1e-16)
    assert fb * ds == pytest.approx(W, rel=1e-12, abs=1e-18)


@pytest.mark.parametrize("trial", range(40))
def test_friction_element_work_is_the_play_operator_integral(trial):
    Tf, kf = 0.6, 1000.0
    T0 = rng.uniform(-Tf, Tf)
    ds = rng.uniform(-3e-3, 3e-3)
    fb, dfb, W, dV, T1 = _element(FRICTION, np.array([Tf, kf, 0.0, 0.0]), 0.1, ds, T0, 1e-5)
    path = np.linspace(0.0, ds, 100001)
    torque, _ = play_operator(path, Tf, kf, T0 / Tf)
    assert T1 == pytest.approx(torque[-1], abs=1e-12)
    assert W == pytest.approx(np.trapezoid(torque, path), rel=1e-6, abs=1e-12)
    assert dV == pytest.approx((T1**2 - T0**2) / (2 * kf), abs=1e-15)
    assert W - dV >= -1e-15  # the slider only dissipates


CLUTCHES = {
    "static": lambda: "static",
    "A": lambda: "A",
    "D (mean-free)": lambda: "D",
    "E, inertias as DOFs": lambda: cf.load_fit(ROOT / "fits" / "paper_clutch_spectrum_E.json"),
}


@pytest.mark.parametrize("name", list(CLUTCHES))
@pytest.mark.parametrize("harmonics", [["1:300"], ["1:150", "2:75", "3:40", "4:20"]])
def test_energy_balance(name, harmonics):
    """Input work = dissipated + change of stored energy over a whole run, to 1e-3.

    The stored energy is evaluated from the states (kinetic, springs, elements), the input
    work and the dissipation are summed step by step: a scheme that gains or loses energy at
    the contact events, or a wrong element force, breaks the balance.
    """
    r = simulate_rattle(CLUTCHES[name](), 750, harmonics, transient=0.2, duration=0.3)
    b = r.energy["balance"]
    assert r.metrics["rattle"]  # impacts happen in every one of these runs
    assert b["dissipated"] > 0
    assert abs(b["residual"]) <= 1e-3 * abs(b["dissipated"])
    assert abs(b["input_work"] - b["dissipated"] - b["stored_change"]) <= 1e-3 * b["dissipated"]


def test_energy_balance_detects_a_scheme_that_is_not_energy_consistent():
    """Control: explicit Euler on the same system breaks the balance by far more than 1e-3."""
    sys = assemble(cf.get_model("A", friction="none"), {"k13": 60.0, "c13": 0.05}, Gearbox(), 750)
    h = 2e-6
    x, v = static_state(sys), np.zeros(4)
    e0 = stored_energy(sys, x, v, np.zeros(1))
    w = float(2 * math.pi * 25)
    work = diss = 0.0
    M = sys.M
    for n in range(20000):
        t = n * h
        f = sys.fconst.copy()
        f[0] += 300.0 * math.cos(w * t)
        force = f - sys.K @ x - sys.C @ v
        for i, b in enumerate(sys.B):
            k1, k2, tt, c = sys.eprm[i]
            s, sd = b @ x, b @ v
            fe = np.sign(s) * max(abs(s) - tt, 0.0) * k2 + (c * sd if abs(s) > tt else 0.0)
            force -= b * fe
            diss += (c * sd * sd if abs(s) > tt else 0.0) * h
        diss += float(v @ sys.C @ v) * h
        work += float(f @ v) * h
        x, v = x + h * v, v + h * force / M
    stored = stored_energy(sys, x, v, np.zeros(1)) - e0
    assert abs(work - diss - stored) > 1e-3 * diss


def test_linear_gearbox_follows_its_frequency_response():
    """No backlash, no friction: the run stays on the closed-form forced response."""
    gb = Gearbox().updated({"backlash": 0.0})
    model = cf.get_model("A", friction="none")
    p = {"k13": 60.0, "c13": 0.05}
    sys = assemble(model, p, gb, 750)
    # the same system written out by hand (nodes: flywheel, hub, input gear, loose gear)
    M = np.diag([gb.J1, gb.J2, gb.J3, gb.J4])
    b = np.array([0.0, 0.0, gb.r3, -gb.r4])
    K = np.zeros((4, 4))
    C = np.zeros((4, 4))
    for (i, j), k, c in (((0, 1), p["k13"], p["c13"]), ((1, 2), gb.k_shaft, gb.c_shaft)):
        for a, bb, sg in ((i, i, 1), (j, j, 1), (i, j, -1), (j, i, -1)):
            K[a, bb] += sg * k
            C[a, bb] += sg * c
    K += gb.k_mesh * np.outer(b, b)
    C += gb.c_mesh * np.outer(b, b)
    C[2, 2] += gb.cdrag3
    C[3, 3] += gb.cdrag4
    # the assembly keeps the mesh as its element (here a linear spring-dashpot on b)
    mesh = sys.names.index("mesh")
    assert np.allclose(sys.B[mesh], b) and np.allclose(sys.eprm[mesh], [0, gb.k_mesh, 0, gb.c_mesh])
    lin_K = sys.K + gb.k_mesh * np.outer(b, b)
    lin_C = sys.C + gb.c_mesh * np.outer(b, b)
    assert np.allclose(K, lin_K) and np.allclose(C, lin_C) and np.allclose(np.diag(M), sys.M)
    for f_hz in (25.0, 50.0, 100.0):
        w = 2 * math.pi * f_hz
        X = np.linalg.solve(K - w * w * M + 1j * w * C, np.array([300.0, 0, 0, 0]))
        xs = static_state(sys)
        x0, v0 = xs + X.real, (1j * w * X).real
        h = 2e-6
        integ = Integrator(sys, h, [w], [300.0], [0.0])
        x, v = x0.copy(), v0.copy()
        rec = integ.advance(x, v, np.zeros(1), 50000, 0.0, integ.accumulator(), stride=10)
        t = h * 10 * np.arange(1, rec.shape[0] + 1)
        exact = xs[None, :] + (X[None, :] * np.exp(1j * w * t)[:, None]).real
        rel = rec[:, 0] - rec[:, 1]
        rel_exact = exact[:, 0] - exact[:, 1]
        mesh = rec[:, :4] @ b
        mesh_exact = exact @ b
        amp = np.abs(X[0] - X[1])
        assert np.max(np.abs(rel - rel_exact)) <= 1e-4 * amp
        assert np.max(np.abs(mesh - mesh_exact)) <= 1e-4 * (np.abs(X @ b) + 1e-30)
