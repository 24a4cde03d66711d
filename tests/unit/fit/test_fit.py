"""Fitting from defaults: recovery, the global optimum, uncertainty, reproducibility."""

from __future__ import annotations

import json

import numpy as np
import pytest

import clutchfit as cf
from clutchfit.data.synthetic import random_parameters, synthetic_spectrum
from clutchfit.errors import InputError, OptionError

from ...helpers import AMPS, FREQ, TRUTH


@pytest.mark.parametrize("name", cf.MODEL_NAMES)
def test_recovers_known_parameters_from_defaults(name):
    model = cf.get_model(name)
    truth = TRUTH[name]
    data = synthetic_spectrum(model, truth, FREQ, AMPS, noise=0.01, seed=7)
    res = cf.fit(data, name)
    assert res.success and res.solver["status"] == "Solve_Succeeded"
    for n, v in truth.items():
        err = abs(res.params[n] - v)
        assert err < 4 * res.stderr[n] + 1e-12, (n, res.params[n], v, res.stderr[n])
        assert err < 0.05 * v, (n, res.params[n], v)
        lo, hi = res.ci95[n]
        assert lo < res.params[n] < hi
    # 1 % noise on both quantities: the weighted residual RMS is about 0.01
    assert 0.007 < res.metrics["rms_storage"] < 0.013
    assert 0.007 < res.metrics["rms_loss"] < 0.013


@pytest.mark.parametrize("name", cf.MODEL_NAMES)
def test_reaches_the_global_optimum_on_random_truths(name):
    """The default fit is never worse than a fit started at the truth itself."""
    rng = np.random.default_rng(100 + ord(name))
    model = cf.get_model(name)
    for i in range(3):
        truth = random_parameters(name, rng)
        data = synthetic_spectrum(model, truth, FREQ, AMPS, noise=0.01, seed=i)
        oracle = cf.fit(data, model, starts=1, start=truth)
        res = cf.fit(data, model)
        assert oracle.success and res.success
        assert res.metrics["cost"] <= oracle.metrics["cost"] * (1 + 1e-6) + 1e-12


def test_covariance_matches_finite_difference_hessian():
    """Gauss–Newton covariance vs s²·(½∇²cost)⁻¹ from central differences of the cost."""
    model = cf.get_model("D")
    data = synthetic_spectrum(model, TRUTH["D"], FREQ, AMPS, noise=0.002, seed=11)
    res = cf.fit(data, model)
    free = res.free
    x0 = np.log([res.params[n] for n in free])
    ws, wl = cf.fit.default_weights(data)

    def cost(x):
        p = dict(res.params)
        p.update({n: float(np.exp(v)) for n, v in zip(free, x)})
        k = model.evaluate(data.omega, data.amplitude, model.param_vector(p))["total"]
        r = np.concatenate([(k.real - data.storage) * ws, (k.imag - data.loss) * wl])
        return 0.5 * r @ r

    h = 1e-4
    n = len(free)
    H = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            e_i, e_j = np.eye(n)[i] * h, np.eye(n)[j] * h
            H[i, j] = (
                cost(x0 + e_i + e_j)
                - cost(x0 + e_i - e_j)
                - cost(x0 - e_i + e_j)
                + cost(x0 - e_i - e_j)
            ) / (4 * h * h)
    s2 = res.metrics["residual_variance"]
    cov_log = s2 * np.linalg.inv(H)
    val = np.array([res.params[k] for k in free])
    se_fd = np.sqrt(np.diag(cov_log)) * val
    se = np.array([res.stderr[k] for k in free])
    np.testing.assert_allclose(se, se_fd, rtol=0.03)


def test_same_seed_same_json(tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1797120000")
    data = synthetic_spectrum(cf.get_model("E"), TRUTH["E"], FREQ, AMPS, noise=0.01, seed=3)
    a = cf.fit(data, "E", seed=5).to_json(tmp_path / "a.json")
    b = cf.fit(data, "E", seed=5).to_json(tmp_path / "b.json")
    assert a.read_bytes() == b.read_bytes()
    assert json.loads(a.read_text())["created"] == "2026-12-13T00:00:00Z"


def test_json_round_trip_is_exact(tmp_path):
    data = synthetic_spectrum(cf.get_model("C"), TRUTH["C"], FREQ, AMPS, noise=0.01, seed=3)
    res = cf.fit(data, "C", fix={"Tf": 2.0})
    path = res.to_json(tmp_path / "c.json")
    back = cf.load_fit(path)
    assert back.params == res.params and back.free == res.free
    assert back.to_dict() == json.loads(path.read_text())
    np.testing.assert_array_equal(
        cf.dynamic_stiffness(back, freq_hz=FREQ, amplitude_deg=0.5),
        cf.dynamic_stiffness(res, freq_hz=FREQ, amplitude_deg=0.5),
    )
    with pytest.raises(Exception, match="exists; use --force"):
        res.to_json(path)


def test_fixed_and_bounded_parameters():
    data = synthetic_spectrum(cf.get_model("E"), TRUTH["E"], FREQ, AMPS, noise=0.01, seed=3)
    res = cf.fit(data, "E", fix={"J4": 0.0}, bounds={"c23": (1.0, 4.0)})
    assert res.params["J4"] == 0.0 and "J4" not in res.free
    assert 1.0 <= res.params["c23"] <= 4.0
    assert res.to_dict()["parameters"]["J4"]["fixed"] is True


def test_not_converged_is_not_success():
    data = synthetic_spectrum(cf.get_model("E"), TRUTH["E"], FREQ, AMPS, noise=0.01, seed=3)
    res = cf.fit(data, "E", ipopt_options={"max_iter": 1})
    assert not res.success
    assert res.solver["status"] == "Maximum_Iterations_Exceeded"
    assert "did not converge" in res.message


def test_too_few_points_and_bad_options():
    model = cf.get_model("E")
    data = synthetic_spectrum(model, TRUTH["E"], [10.0, 20.0, 30.0], [1.0])
    with pytest.raises(InputError, match="not more than the 7 free parameters"):
        cf.fit(data, "E")
    big = synthetic_spectrum(model, TRUTH["E"], FREQ, [1.0])
    with pytest.raises(OptionError, match="did you mean 'J4'"):
        cf.fit(big, "E", fix={"J5": 0.0})
    with pytest.raises(OptionError, match="need 0 < min < max"):
        cf.fit(big, "E", bounds={"c23": (4.0, 1.0)})


def test_gauss_newton_hessian_reaches_the_same_optimum():
    data = synthetic_spectrum(cf.get_model("D"), TRUTH["D"], FREQ, AMPS, noise=0.01, seed=8)
    exact = cf.fit(data, "D")
    gn = cf.fit(data, "D", hessian="gauss-newton")
    assert gn.success and gn.solver["hessian"] == "gauss-newton"
    assert gn.metrics["cost"] == pytest.approx(exact.metrics["cost"], rel=1e-8)
    for n in exact.params:
        assert gn.params[n] == pytest.approx(exact.params[n], rel=1e-5)


def test_written_fits_match_the_schema(tmp_path):
    from clutchfit.export import schema_errors

    for name in cf.MODEL_NAMES:
        data = synthetic_spectrum(cf.get_model(name), TRUTH[name], FREQ, AMPS, noise=0.01)
        path = cf.fit(data, name, starts=8).to_json(tmp_path / f"{name}.json")
        assert schema_errors(json.loads(path.read_text())) == []
