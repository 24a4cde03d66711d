"""Gear rattle from the command line and the API: the paper's trends, maps on Dask."""

from __future__ import annotations

import json

import pandas as pd
import pytest

import clutchfit as cf
from clutchfit.rattle import Gearbox, simulate_rattle
from clutchfit.rattle.studies import rattle_map

from ..helpers import ROOT


@pytest.fixture(scope="module")
def table2(tmp_path_factory):
    from clutchfit.cli import main

    out = tmp_path_factory.mktemp("t2") / "t2.csv"
    assert main(["rattle", "--study", "table2", "-o", str(out)]) == 0
    return pd.read_csv(out)


def test_table2_has_the_issue_columns(table2):
    assert list(table2.columns) == [
        "clutch",
        "frequency_hz",
        "rel_disp_deg",
        "energy_nm_rad",
        "max_rel_gear_acc_m_s2",
        "rattle",
        "impacts_per_s",
    ]
    assert sorted(set(table2.clutch)) == ["A", "D", "static"]
    assert sorted(set(table2.frequency_hz)) == [25.0, 50.0, 75.0, 100.0]


def _by(t, metric):
    return t.pivot(index="frequency_hz", columns="clutch", values=metric)


def test_table2_paper_trends(table2):
    """Gaillard & Singh (2000) §7, Table 2, in trend."""
    disp, energy = _by(table2, "rel_disp_deg"), _by(table2, "energy_nm_rad")
    rattle = _by(table2, "rattle").astype(bool)
    # static: the largest flywheel–hub displacement and energy at every frequency
    assert (disp["static"] > disp[["A", "D"]].max(axis=1)).all()
    assert (energy["static"] > energy[["A", "D"]].max(axis=1)).all()
    # model D: the smallest displacement
    assert (disp["D"] < disp[["A", "static"]].min(axis=1)).all()
    # model D rattles at 25 and 50 Hz, not at 75 and 100 Hz
    assert rattle["D"].tolist() == [True, True, False, False]
    assert (_by(table2, "impacts_per_s")["D"].loc[[75.0, 100.0]] == 0).all()
    # the static clutch rattles wherever D does (and more)
    assert (rattle["static"] >= rattle["D"]).all()


def test_table3_keeps_the_single_harmonic_ordering(run_cli, tmp_path, table2):
    out = tmp_path / "t3.csv"
    r = run_cli("rattle", "--study", "table3", "-o", out)
    assert r.status == 0, r
    t3 = pd.read_csv(out).set_index("clutch")
    t2 = table2[table2.frequency_hz == 25.0].set_index("clutch")  # the fundamental
    for metric in ("rel_disp_deg", "energy_nm_rad"):
        assert t3[metric].idxmax() == "static" == t2[metric].idxmax()
    assert t3["rel_disp_deg"].idxmin() == "D" == t2["rel_disp_deg"].idxmin()
    assert t3["rattle"].all()


def test_study_clutches_are_the_shipped_fits():
    for name in ("static", "A", "D"):
        packaged = ROOT / "clutchfit" / "rattle" / "clutches" / f"{name}.json"
        shipped = ROOT / "fits" / f"idle_stage_spectrum_{name}.json"
        assert packaged.read_bytes() == shipped.read_bytes()
        assert json.loads(shipped.read_text())["success"] is True


def test_rattle_run_writes_time_histories_and_plot(run_cli, tmp_path):
    out, png = tmp_path / "run.csv", tmp_path / "run.png"
    r = run_cli(
        "rattle",
        "--clutch",
        "D",
        "--rpm",
        750,
        "--harmonic",
        "2:300",
        "-o",
        out,
        "--plot",
        png,
        "--transient",
        0.3,
        "--duration",
        0.2,
    )
    assert r.status == 0, r
    assert "rattle" in r.out and png.stat().st_size > 10_000
    head = [ln for ln in out.read_text().splitlines() if ln.startswith("#")]
    assert any(ln.startswith("# impacts_per_s:") for ln in head)
    df = pd.read_csv(out, comment="#")
    assert {"time_s", "clutch_angle_deg", "clutch_torque_nm", "mesh_deflection_um"} <= set(df)
    assert df.time_s.iloc[-1] == pytest.approx(0.5, abs=1e-3)


def test_rattle_with_a_fit_file_and_gearbox_overrides(run_cli, tmp_path):
    gfile = tmp_path / "gb.json"
    gfile.write_text(json.dumps({"J1": 0.5, "drag4": 0.5}))
    fit = ROOT / "fits" / "idle_stage_spectrum_A.json"
    r = run_cli(
        "rattle",
        "--clutch",
        fit,
        "--gearbox",
        gfile,
        "--set",
        "backlash=2e-4",
        "--harmonic",
        "3:300",
        "--transient",
        0.3,
        "--duration",
        0.3,
    )
    assert r.status == 0, r
    # a strong loose-gear drag keeps the gear on its flank: no rattle
    assert "rattle                 False" in r.out
    r = run_cli("rattle", "--gearbox", gfile, "--show-gearbox")
    assert r.status == 0 and "J1" in r.out and "0.5" in r.out.splitlines()[0]


@pytest.mark.parametrize(
    "args, message",
    [
        (["--study", "table9"], "did you mean 'table3' or 'table2'"),
        (["--harmonic", "2x"], "--harmonic '2x'"),
        (["--set", "J9=1"], "unknown gearbox parameter 'J9'"),
        (["--set", "J1=-1"], "J1 must be >= 0"),
        (["--set", "J1=0"], "J1 must be > 0"),
        (["--clutch", "nofile.json"], "nofile.json"),
        (["--clutch", "static", "--rpm", "-5"], "rpm must be > 0"),
        (["--study", "table2", "--harmonic", "1:3"], "drop --harmonic"),
        (["--clutch", str(ROOT / "fits" / "friction_damper_loops_static.json")], "translational"),
        (
            [
                "--clutch",
                str(ROOT / "fits" / "friction_damper_loops_static.json").replace(
                    "friction_damper_loops_static", "paper_clutch_spectrum_E"
                ),
                "--set",
                "J4=x",
            ],
            "J4 needs a number",
        ),
    ],
)
def test_bad_rattle_input_is_one_line_exit_2(run_cli, tmp_path, args, message):
    out = tmp_path / "keep.csv"
    out.write_text("precious\n")
    r = run_cli("rattle", *args, "-o", out)
    assert r.status == 2, r
    assert message in r.err and len(r.err.strip().splitlines()) == 1
    assert out.read_text() == "precious\n"


def test_bad_gearbox_file_names_file_row_and_column(run_cli, tmp_path):
    g = tmp_path / "gb.json"
    g.write_text('{"J1": 0.3,\n "J2": }')
    r = run_cli("rattle", "--gearbox", g)
    assert r.status == 2 and str(g) in r.err and "row 2" in r.err and "column" in r.err


def test_clutch_without_static_stiffness_mean_free_or_parallel_spring():
    """Model D has no static stiffness: mean-free by default, or a parallel spring."""
    free = simulate_rattle("D", 750, ["3:300"], transient=0.3, duration=0.3)
    gb = Gearbox().updated({"parallel_stiffness": 3.0})
    spring = simulate_rattle("D", 750, ["3:300"], gearbox=gb, transient=0.3, duration=0.3)
    # a spring of 5 % of the clutch's stiffness barely changes the fluctuation
    assert spring.metrics["rel_disp_deg"] == pytest.approx(free.metrics["rel_disp_deg"], rel=0.02)
    # the relative angle does not creep in either (its moving mean stays put)
    for run in (free, spring):
        half = run.clutch_angle.size // 2
        drift = abs(run.clutch_angle[half:].mean() - run.clutch_angle[:half].mean())
        assert drift < 0.05 * run.metrics["rel_disp_deg"] * 3.14159 / 180


def test_map_on_dask_equals_the_serial_map():
    from clutchfit.rattle.studies import local_client

    kw = {"transient": 0.1, "duration": 0.1}
    serial = rattle_map("static", [600, 1500], [80, 300], **kw)
    client, cluster = local_client(2)
    try:
        assert all(a.startswith("tcp://127.0.0.1") for a in client.scheduler_info()["workers"])
        dask = rattle_map("static", [600, 1500], [80, 300], client=client, **kw)
        fit = cf.load_fit(ROOT / "fits" / "idle_stage_spectrum_D.json")
        dask_fit = rattle_map(fit, [900], [200], client=client, **kw)
    finally:
        client.close()
        cluster.close()
    pd.testing.assert_frame_equal(serial, dask, check_exact=True)
    pd.testing.assert_frame_equal(dask_fit, rattle_map(fit, [900], [200], **kw), check_exact=True)
    assert len(serial) == 4 and serial.rattle.any()


def test_rattle_map_cli_serial_with_plot(run_cli, tmp_path):
    out, png = tmp_path / "map.csv", tmp_path / "map.png"
    r = run_cli(
        "rattle-map",
        "--clutch",
        "A",
        "--rpm",
        "600,1200",
        "--torque",
        "100,300",
        "--serial",
        "--no-progress",
        "--transient",
        0.1,
        "--duration",
        0.1,
        "-o",
        out,
        "--plot",
        png,
    )
    assert r.status == 0, r
    df = pd.read_csv(out)
    assert list(df.columns[:2]) == ["rpm", "torque_nm"] and len(df) == 4
    assert png.stat().st_size > 5_000
    r = run_cli("rattle-map", "--metric", "loudness", "-o", out)
    assert r.status == 2 and "unknown map metric 'loudness'" in r.err and "valid" in r.err


@pytest.mark.parametrize("clutch", ["static", "D"])
def test_default_run_is_steady_and_converged_in_the_step(clutch):
    """After the default 1 s transient the window's halves agree, and halving the step
    changes the robust metrics by far less than the differences between the clutches."""
    a = simulate_rattle(clutch, 750, ["1:300"])
    assert a.info["halves_differ"] < 1e-2
    b = simulate_rattle(clutch, 750, ["1:300"], h=a.h / 2)
    assert b.metrics["rel_disp_deg"] == pytest.approx(a.metrics["rel_disp_deg"], rel=1e-3)
    assert b.metrics["energy_nm_rad"] == pytest.approx(a.metrics["energy_nm_rad"], rel=1e-3)
    assert b.metrics["rattle"] == a.metrics["rattle"]


def test_rattle_map_cli_on_a_local_cluster_and_an_existing_scheduler(run_cli, tmp_path):
    from distributed import LocalCluster

    grid = [
        "--clutch",
        "D",
        "--rpm",
        "700,1300",
        "--torque",
        "150,300",
        "--transient",
        0.1,
        "--duration",
        0.1,
    ]
    serial, local, remote = tmp_path / "s.csv", tmp_path / "l.csv", tmp_path / "r.csv"
    assert run_cli("rattle-map", *grid, "--serial", "-o", serial).status == 0
    r = run_cli("rattle-map", *grid, "--workers", 2, "-o", local)
    assert r.status == 0, r
    assert "] 4/4" in r.err  # the progress bar, on stderr
    with LocalCluster(
        n_workers=1, threads_per_worker=1, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        r = run_cli(
            "rattle-map",
            *grid,
            "--scheduler",
            cluster.scheduler_address,
            "--no-progress",
            "-o",
            remote,
        )
        assert r.status == 0, r
    assert serial.read_bytes() == local.read_bytes() == remote.read_bytes()
    r = run_cli("rattle-map", *grid, "--scheduler", "tcp://127.0.0.1:9", "-o", remote)
    assert r.status == 2 and "cannot connect" in r.err


def test_every_step_converges_in_the_studies():
    """The Newton iteration of each step reaches round-off in every study run."""
    for clutch in ("static", "A", "D"):
        for order in (1, 2, 3, 4):
            run = simulate_rattle(clutch, 750, [f"{order}:300"], transient=0.5, duration=0.5)
            assert run.info["unconverged_steps"] == 0, (clutch, order)
