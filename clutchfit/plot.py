"""Figures. The only module of clutchfit that imports matplotlib."""

from __future__ import annotations

import io

import matplotlib.pyplot as plt
import numpy as np

from . import units
from ._files import atomic_write


def save_figure(fig, path, force: bool = True) -> None:
    """Save ``fig`` atomically as PNG (or the format of the suffix) and close it."""
    buf = io.BytesIO()
    fmt = str(path).rsplit(".", 1)[-1] if "." in str(path) else "png"
    fig.savefig(buf, format=fmt, dpi=120, bbox_inches="tight")
    plt.close(fig)
    atomic_write(path, buf.getvalue(), force=force)


def spectra_plot(spec, ax=None):
    """k′, Δd and η against frequency, one curve per amplitude. Returns the figure."""
    if ax is None:
        fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    else:
        fig = ax[0].figure
    df = spec.to_pandas()
    for amp, g in df.groupby("amplitude_deg"):
        label = f"Θ = {amp:g}°"
        ax[0].plot(g.frequency_hz, g.storage_stiffness_nm_per_deg, label=label)
        ax[1].plot(g.frequency_hz, g.energy_per_cycle_nm_rad, label=label)
        ax[2].plot(g.frequency_hz, g.loss_factor, label=label)
    ax[0].set_ylabel("k′ (N·m/deg)")
    ax[1].set_ylabel("Δd (N·m·rad)")
    ax[2].set_ylabel("η")
    ax[2].set_xlabel("frequency (Hz)")
    ax[0].set_title(f"model {spec.model} ({spec.convention} convention)")
    ax[0].legend(fontsize="small")
    for a in ax:
        a.grid(True, alpha=0.3)
    return fig


def fit_plot(result, data):
    """Data per amplitude against the fitted model: k′ and the loss quantity, residuals."""
    fig, ax = plt.subplots(
        3, 1, figsize=(7, 9), sharex=True, gridspec_kw={"height_ratios": [3, 3, 2]}
    )
    pred = result.predict(data)
    psi = data.loss_kind == "loss"  # show ψ = π k″ Θ (N·m); η data as η
    f_hz = units.rad_s_to_hz(data.omega)
    amp_deg = units.rad_to_deg(data.amplitude)
    fine = np.geomspace(f_hz.min(), f_hz.max(), 300)
    for i, level in enumerate(np.unique(amp_deg)):
        sel = np.isclose(amp_deg, level)
        color = f"C{i % 10}"
        curve = result.predict_grid(fine, level)
        ax[0].plot(f_hz[sel], units.per_rad_to_per_deg(data.storage[sel]), "o", ms=3, c=color)
        ax[0].plot(
            fine, units.per_rad_to_per_deg(curve["storage"]), "-", c=color, label=f"Θ = {level:g}°"
        )
        if psi:
            amp = float(units.deg_to_rad(level))
            ax[1].plot(f_hz[sel], np.pi * data.loss[sel] * amp, "o", ms=3, c=color)
            ax[1].plot(fine, np.pi * curve["loss"] * amp, "-", c=color)
        else:
            ax[1].plot(f_hz[sel], data.loss[sel], "o", ms=3, c=color)
            ax[1].plot(fine, curve["eta"], "-", c=color)
        ax[2].plot(f_hz[sel], pred["r_storage"][sel], "o", ms=3, c=color)
        ax[2].plot(f_hz[sel], pred["r_loss"][sel], "x", ms=3, c=color)
    ax[0].set_ylabel("k′ (N·m/deg)")
    ax[1].set_ylabel("ψ = Δd/Θ (N·m)" if psi else "η")
    if f_hz.max() > 10 * f_hz.min():
        ax[2].set_xscale("log")
    ax[2].set_ylabel("weighted residual\n(o k′, x loss)")
    ax[2].set_xlabel("frequency (Hz)")
    ax[0].set_title(f"model {result.model.name} fit: data (dots) vs model (lines)")
    ax[0].legend(fontsize="small")
    for a in ax:
        a.grid(True, alpha=0.3)
    return fig


def knot_plot(report):
    """ψ(f) of a fit per amplitude, its knot and the curves' crossings; the law below."""
    fig, ax = plt.subplots(2, 1, figsize=(7, 8), layout="constrained")
    df = report.curves
    for amp, g in df.groupby("amplitude_deg"):
        ax[0].plot(g.frequency_hz, g.energy_per_amplitude_nm, label=f"Θ = {amp:g}°")
    if report.knot:
        ax[0].plot(report.knot["freq_hz"], report.knot["psi_nm"], "k*", ms=14, label="knot")
    for f, p in report.crossings:
        ax[0].plot(f, p, "ko", mfc="none", ms=8)
    ax[0].set_xscale("log")
    ax[0].set_xlabel("frequency (Hz)")
    ax[0].set_ylabel("ψ = Δd/Θ (N·m)")
    ax[0].legend(fontsize="small")
    ax[0].grid(True, alpha=0.3)
    law = report.law
    if law:
        a = np.array([float(k) for k in law["values"]])
        v = np.array(list(law["values"].values()))
        ax[1].loglog(a / law["theta_ref_deg"], v, "o-")
        ax[1].set_xlabel("p = Θ/θref")
        ax[1].set_ylabel(f"{law['parameter']} (SI)")
        ax[1].set_title(f"amplitude law ({law['law']})")
        ax[1].grid(True, which="both", alpha=0.3)
    else:
        ax[1].set_axis_off()
    return fig


def knot_family_plot(model, params, table, parameter, knot):
    """ψ(f) for each amplitude with the parameter value that puts it through the knot."""
    from .spectra import spectra

    fig, ax = plt.subplots(2, 1, figsize=(7, 8), layout="constrained")
    f = np.geomspace(max(knot[0] / 50, 0.1), knot[0] * 20, 400)
    for _, row in table.iterrows():
        if not np.isfinite(row[parameter]):
            continue
        s = spectra(
            model, {**params, parameter: row[parameter]}, freq_hz=f, amplitude_deg=row.amplitude_deg
        )
        ax[0].plot(f, s.psi, label=f"Θ = {row.amplitude_deg:g}°")
    ax[0].plot(knot[0], knot[1], "k*", ms=14, label="knot")
    ax[0].set_xscale("log")
    ax[0].set_xlabel("frequency (Hz)")
    ax[0].set_ylabel("ψ = Δd/Θ (N·m)")
    ax[0].legend(fontsize="small")
    ax[0].grid(True, alpha=0.3)
    ax[1].loglog(table.p, table[parameter], "o-")
    ax[1].set_xlabel("p = Θ/θref")
    ax[1].set_ylabel(f"{parameter} (SI)")
    ax[1].grid(True, which="both", alpha=0.3)
    return fig


def validate_plot(validation, max_panels=12):
    """Measured (dots) and simulated (line) loops, torque against angle, one panel each."""
    pairs = (validation.loops or [])[:max_panels]
    n = max(len(pairs), 1)
    cols = min(4, n)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(
        rows, cols, figsize=(3.2 * cols, 2.8 * rows), squeeze=False, layout="constrained"
    )
    table = validation.table.set_index("loop_id")
    for ax, (lp, sim) in zip(axes.flat, pairs):
        s = lp.steady
        if validation.translational:
            x, xlabel, ylabel = lp.angle[s] * 1e3, "displacement (mm)", "force (N)"
        else:
            x, xlabel, ylabel = units.rad_to_deg(lp.angle[s]), "angle (deg)", "torque (N·m)"
        ax.plot(x, lp.torque[s], ".", ms=1.5, label="measured")
        ax.plot(x, sim[s], "-", lw=1, label="model")
        ax.set_xlabel(xlabel, fontsize="small")
        ax.set_ylabel(ylabel, fontsize="small")
        row = table.loc[lp.loop_id]
        flag = "ok" if row.passed else "FAIL"
        ax.set_title(
            f"loop {lp.loop_id}: {lp.freq_hz:.3g} Hz, NRMSE {row.nrmse:.3f} {flag}",
            fontsize="small",
        )
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(pairs) :]:
        ax.set_axis_off()
    axes.flat[0].legend(fontsize="x-small")
    return fig


def loop_plot(df):
    """A simulated loop (DataFrame time_s, angle_deg, torque_nm): torque against angle."""
    fig, ax = plt.subplots(figsize=(5, 4), layout="constrained")
    ax.plot(df.angle_deg, df.torque_nm)
    ax.set_xlabel("angle (deg)")
    ax.set_ylabel("torque (N·m)")
    ax.grid(True, alpha=0.3)
    return fig


def rattle_plot(run):
    """Time histories of a rattle run: mesh deflection against the backlash band, the
    flywheel–hub angle, and the clutch torque against its angle. Returns the figure."""
    fig, ax = plt.subplots(3, 1, figsize=(8, 9))
    t = run.time
    sel = t <= t[0] + min(0.2, t[-1] - t[0])  # the first 0.2 s of the window
    um = units.m_to_um(run.mesh_deflection)
    half = units.m_to_um(0.5 * run.backlash)
    ax[0].plot(t[sel], um[sel], lw=0.8)
    ax[0].axhspan(-half, half, color="0.85", label="backlash (no contact)")
    ax[0].set_ylabel("mesh deflection (µm)")
    m = run.metrics
    ax[0].set_title(
        f"clutch {run.clutch}, {run.rpm:g} rpm: "
        f"{'rattle' if m['rattle'] else 'no rattle'}, {m['impacts_per_s']:.0f} impacts/s"
    )
    ax[0].legend(fontsize="small", loc="upper right")
    ax[1].plot(t[sel], units.rad_to_deg(run.clutch_angle[sel]), lw=0.8)
    ax[1].set_ylabel("flywheel − hub (deg)")
    ax[1].set_xlabel("time (s)")
    ax[2].plot(units.rad_to_deg(run.clutch_angle), run.clutch_torque, lw=0.5)
    ax[2].set_xlabel("clutch angle (deg)")
    ax[2].set_ylabel("clutch torque (N·m)")
    fig.tight_layout()
    return fig


def rattle_study_plot(table, paper=None):
    """Bars of a rattle study (Table 2 or 3), one panel per metric. Returns the figure."""
    metrics = ["rel_disp_deg", "energy_nm_rad", "max_rel_gear_acc_m_s2", "impacts_per_s"]
    labels = [
        "rel. displacement (deg)",
        "energy in 1 s (N·m·rad)",
        "max rel. gear acc. (m/s²)",
        "impacts per s",
    ]
    fig, ax = plt.subplots(len(metrics), 1, figsize=(7, 10), sharex=True)
    clutches = list(dict.fromkeys(table["clutch"]))
    freqs = sorted(set(table["frequency_hz"]))
    width = 0.8 / len(clutches)
    x = np.arange(len(freqs))
    for k, c in enumerate(clutches):
        g = table[table["clutch"] == c].set_index("frequency_hz").reindex(freqs)
        for a, m in zip(ax, metrics):
            a.bar(x + k * width, g[m], width, label=c)
    for a, lab in zip(ax, labels):
        a.set_ylabel(lab, fontsize="small")
    ax[0].set_yscale("log")  # the displacement falls as 1/ω² above the clutch mode
    ax[1].set_yscale("log")
    ax[0].legend(fontsize="small")
    ax[-1].set_xticks(x + 0.4 - width / 2, [f"{f:g} Hz" for f in freqs])
    fig.tight_layout()
    return fig


def rattle_map_plot(table, metric="impacts_per_s"):
    """A rattle map: ``metric`` over engine speed and torque amplitude. Returns the figure."""
    piv = table.pivot(index="torque_nm", columns="rpm", values=metric).astype(float)
    fig, ax = plt.subplots(figsize=(7, 5))
    rpm, tq = piv.columns.to_numpy(float), piv.index.to_numpy(float)
    mesh = ax.pcolormesh(rpm, tq, piv.to_numpy(), shading="nearest", cmap="magma")
    fig.colorbar(mesh, ax=ax, label=metric)
    quiet = table[~table["rattle"].astype(bool)]
    ax.plot(quiet["rpm"], quiet["torque_nm"], "o", mfc="none", mec="c", ms=5, label="no rattle")
    ax.set_xlabel("engine speed (rpm)")
    ax.set_ylabel("harmonic torque (N·m)")
    if len(quiet):
        ax.legend(fontsize="small", loc="upper right")
    fig.tight_layout()
    return fig
