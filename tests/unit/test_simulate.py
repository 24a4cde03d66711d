"""Time domain vs frequency domain: one network, two views that must agree."""

from __future__ import annotations

import numpy as np
import pytest

import clutchfit as cf
from clutchfit.models.friction import energy_per_cycle, play_operator
from clutchfit.simulate import first_harmonic, loop_area, simulate

RTOL = 1e-4


@pytest.mark.parametrize("name", cf.MODEL_NAMES)
@pytest.mark.parametrize("friction", ["none", "coulomb", "jenkins"])
@pytest.mark.parametrize("inertia", [True, False])
def test_steady_loop_matches_frequency_view(name, friction, inertia):
    model = cf.get_model(name, friction=friction, inertia=inertia)
    p = model.defaults()
    f, a_deg, mean_deg = 50.0, 1.0, 3.0
    # Coulomb's torque jumps at the reversals: its sampled first harmonic converges as 1/N
    spc = 8000 if friction == "coulomb" else 2000
    loop = simulate(model, p, f, a_deg, mean_deg=mean_deg, samples_per_cycle=spc)
    assert loop.converged
    k = cf.dynamic_stiffness(model, p, f, a_deg)
    k1, k2, _ = first_harmonic(loop)
    assert k1 == pytest.approx(k.real, rel=RTOL)
    assert k2 == pytest.approx(k.imag, rel=RTOL)
    th = np.radians(a_deg)
    ve = k - (model.evaluate(2 * np.pi * f, th, model.param_vector(p))["friction"][0])
    fric = 0.0
    if friction != "none":
        fric = energy_per_cycle(p["Tf"], p.get("kf", np.inf), th)
    assert loop_area(loop) == pytest.approx(np.pi * ve.imag * th**2 + fric, rel=RTOL)


def three_state(theta, Tf, kf):
    """The paper's §3.2 logic written out: stick, positive slip, negative slip."""
    state, theta_f = "stick", theta[0]  # slider position; relaxed at the first sample
    previous = theta[0]
    out = []
    for th in theta:
        T = kf * (th - theta_f)
        if state == "stick":
            if T > Tf:
                state = "positive"
            elif T < -Tf:
                state = "negative"
        elif state == "positive" and th < previous:
            state = "stick"
        elif state == "negative" and th > previous:
            state = "stick"
        if state == "positive":
            theta_f = th - Tf / kf
        elif state == "negative":
            theta_f = th + Tf / kf
        out.append(kf * (th - theta_f))
        previous = th
    return np.array(out)


def test_three_state_logic_equals_play_operator():
    t = np.linspace(0, 6 * np.pi, 6001)
    theta = 0.01 * np.cos(t) + 0.003 * np.sin(3.3 * t)
    for Tf, kf in ((2.0, 2000.0), (1.0, 5e4), (3.0, 600.0)):
        torque, _ = play_operator(theta, Tf, kf, 0.0)
        np.testing.assert_allclose(torque, three_state(theta, Tf, kf), rtol=0, atol=1e-12 * Tf)


def test_transient_run_reaches_the_periodic_state():
    m = cf.get_model("E", friction="jenkins")
    a = simulate(m, m.defaults(), 20.0, 0.5, transient=True)
    b = simulate(m, m.defaults(), 20.0, 0.5, transient=False)
    assert a.converged and a.cycles_run > 2
    np.testing.assert_allclose(a.torque, b.torque, rtol=0, atol=1e-7 * np.abs(b.torque).max())


def test_simulate_loop_dataframe_and_fit_source(tmp_path):
    from clutchfit.data.synthetic import synthetic_spectrum

    m = cf.get_model("D")
    data = synthetic_spectrum(m, m.defaults(), np.geomspace(1, 200, 30), [0.5, 1.0])
    res = cf.fit(data, m)
    path = res.to_json(tmp_path / "d.json")
    df = cf.simulate_loop(path, 50.0, 1.0, mean_deg=3.0, cycles=2, samples_per_cycle=500)
    assert list(df.columns) == ["time_s", "angle_deg", "torque_nm"] and len(df) == 1000
    assert df.angle_deg.max() == pytest.approx(4.0) and df.angle_deg.min() == pytest.approx(2.0)
    assert df.time_s.iloc[-1] == pytest.approx(2 / 50 - 1 / (50 * 500))
