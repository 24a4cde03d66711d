"""Make the synthetic datasets of this folder (seeded; run from the repository root).

    python datasets/make_datasets.py

Every file is a spectrum CSV in the format of the README (one row per frequency and
amplitude, `# key: value` metadata on top). See datasets/README.md for what each file
honours of the paper and what was assumed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import clutchfit as cf
from clutchfit.data.synthetic import synthetic_spectrum

HERE = Path(__file__).resolve().parent

# Model E (double Maxwell, both inertias) with Coulomb friction. Values chosen so that the
# transmitted storage stiffness at Θ = 1° is the paper's measured 20.3, 22.11, 19.4 and
# 18.9 N·m/deg at 1, 50, 75 and 100 Hz (§2), the friction's energy per unit amplitude is
# the paper's 11.46 N·m (4·Tf, §5.3), and ψ(f) has its minimum between 20 and 100 Hz.
# The values were found by least squares on those four stiffnesses; the large J4 is what
# a double-Maxwell network needs to bring k′ at 75–100 Hz below its 1 Hz level: read it
# as an effective inertia of the rig and damper, not as a disk.
E_PAPER = {
    "k12": 3659.24,  # N·m/rad
    "c23": 2.04742,  # N·m·s/rad
    "J2": 6.04e-4,  # kg·m²
    "k14": 1573.07,  # N·m/rad
    "c43": 413.108,  # N·m·s/rad
    "J4": 0.808889,  # kg·m²
    "Tf": 2.865,  # N·m  (4·Tf = 11.46 N·m)
}
FREQ_HZ = np.geomspace(1.0, 200.0, 40)
AMPLITUDES_DEG = [0.1, 0.25, 0.5, 1.0, 1.5]
MEAN_DEG = 3.0
NOISE = 0.01


def write_spectrum(path: Path, spec, metadata: dict, mean_deg: float = MEAN_DEG) -> None:
    df = spec.to_pandas()
    df.insert(2, "mean_deg", mean_deg)
    df = df[
        [
            "frequency_hz",
            "amplitude_deg",
            "mean_deg",
            "storage_stiffness_nm_per_deg",
            "energy_per_cycle_nm_rad",
        ]
    ]
    header = "".join(f"# {k}: {v}\n" for k, v in metadata.items())
    path.write_text(header + df.to_csv(index=False, float_format="%.8g"), encoding="utf-8")
    print(f"wrote {path.relative_to(HERE.parent)} ({len(df)} rows)")


def make_paper_spectrum() -> None:
    model = cf.get_model("E", friction="coulomb")
    spec = synthetic_spectrum(model, E_PAPER, FREQ_HZ, AMPLITUDES_DEG, noise=NOISE, seed=2000)
    write_spectrum(
        HERE / "paper_clutch_spectrum.csv",
        spec,
        {
            "clutch": "synthetic, after Gaillard & Singh (2000)",
            "torque_at": "output",
            "generator": "datasets/make_datasets.py, model E + Coulomb friction, seed 2000",
            "truth": ", ".join(f"{k}={v:g}" for k, v in E_PAPER.items()),
            "noise": "1 % relative, Gaussian, on k' and on the loop area",
        },
    )


# Inertialess model D with Coulomb friction and k23 depending on the amplitude through the
# paper's Eq. (8), so that every amplitude's ψ(f) passes through the knot (55 Hz, 28.1 N·m).
KNOT = {"freq_hz": 55.0, "psi_nm": 28.1}
D_KNOT = {"c12": 15.0, "c23": 0.5, "Tf": 2.865}  # N·m·s/rad, N·m·s/rad, N·m
KNOT_AMPLITUDES_DEG = [0.1, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5]


def make_knot_spectrum() -> None:
    from clutchfit import units
    from clutchfit.models.amplitude import AmplitudeLaw, knot_k23

    model = cf.get_model("D", friction="coulomb", inertia=False)
    theta_ref = float(units.deg_to_rad(1.0))
    amps = units.deg_to_rad(np.array(KNOT_AMPLITUDES_DEG))
    k23 = knot_k23(
        D_KNOT["c12"],
        D_KNOT["c23"],
        D_KNOT["Tf"],
        float(units.hz_to_rad_s(KNOT["freq_hz"])),
        KNOT["psi_nm"],
        amps,
        theta_ref,
    )
    law = AmplitudeLaw("k23", "free", theta_ref, levels=amps, values=k23)
    params = {**D_KNOT, "k23": float(k23[KNOT_AMPLITUDES_DEG.index(1.0)])}
    spec = synthetic_spectrum(
        model, params, FREQ_HZ, KNOT_AMPLITUDES_DEG, noise=NOISE, seed=2001, amplitude_law=law
    )
    write_spectrum(
        HERE / "knot_spectrum.csv",
        spec,
        {
            "clutch": "synthetic, after Gaillard & Singh (2000) §6.2",
            "torque_at": "output",
            "generator": "datasets/make_datasets.py, model D (no inertia) + Coulomb, seed 2001",
            "truth": ", ".join(f"{k}={v:g}" for k, v in D_KNOT.items())
            + "; k23 by Eq. 8: "
            + ", ".join(f"{a:g}deg={v:.6g}" for a, v in zip(KNOT_AMPLITUDES_DEG, k23)),
            "knot": f"{KNOT['freq_hz']:g} Hz, {KNOT['psi_nm']:g} N·m",
            "noise": "1 % relative, Gaussian, on k' and on the loop area",
        },
    )


# The first (idle) stage of a passenger-car clutch damper, for the gear-rattle studies:
# inertialess model D with Jenkins friction. A soft spring (k23 = 60 N·m/rad, 1.05 N·m/deg)
# puts the clutch mode near 12 Hz, below the 25 Hz excitation (isolation, as in neutral
# idle); c12 is large enough that the storage stiffness is flat over the rattle band (corner
# k23/c12 ≈ 1 Hz), and its series damping, falling as 1/ω, is what model A cannot follow
# exactly. The hysteresis is shared between dry friction (Tf = 0.2 N·m, its
# washers' shear stiffness kf = 1000 N·m/rad) and viscous damping (c23 = 0.06 N·m·s/rad,
# as much again as the friction at 50 Hz and 1°). Measured over the band and the travel the
# gearbox works the idle stage in: 20–120 Hz, 2–10° (the stage's travel).
D_IDLE = {"c12": 10.0, "k23": 60.0, "c23": 0.06, "Tf": 0.2, "kf": 1000.0}
IDLE_FREQ_HZ = np.geomspace(20.0, 120.0, 24)
IDLE_AMPLITUDES_DEG = [2.0, 4.0, 6.0, 8.0, 10.0]


def make_idle_spectrum() -> None:
    model = cf.get_model("D", friction="jenkins", inertia=False)
    spec = synthetic_spectrum(
        model, D_IDLE, IDLE_FREQ_HZ, IDLE_AMPLITUDES_DEG, noise=NOISE, seed=2002
    )
    write_spectrum(
        HERE / "idle_stage_spectrum.csv",
        spec,
        {
            "clutch": "synthetic idle (first) stage of a passenger-car clutch damper",
            "torque_at": "output",
            "generator": "datasets/make_datasets.py, model D (no inertia) + Jenkins, seed 2002",
            "truth": ", ".join(f"{k}={v:g}" for k, v in D_IDLE.items()),
            "noise": "1 % relative, Gaussian, on k' and on the loop area",
        },
        mean_deg=0.0,
    )


if __name__ == "__main__":
    make_paper_spectrum()
    make_knot_spectrum()
    make_idle_spectrum()
