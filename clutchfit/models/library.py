"""The paper's visco-elastic models A–E (Table 1) as lumped networks, with parameter specs.

Node 1 is the input (facings), node 3 the output (hub, fixed on the rig), nodes 2 and 4
internal. The closed forms below are the transmitted stiffness; the registry derives them
(and the driving-point stiffness) from the networks.
"""

from __future__ import annotations

from ..params import Parameter
from .network import Dashpot, Inertia, Network, Spring, TwoStageSpring

NETWORKS: dict[str, Network] = {
    "A": Network("A", "k13 ∥ c13 (Voigt)", (Spring("k13", "1", "3"), Dashpot("c13", "1", "3"))),
    "B": Network(
        "B",
        "k12 – [J2] – c23 (Maxwell)",
        (Spring("k12", "1", "2"), Dashpot("c23", "2", "3"), Inertia("J2", "2")),
    ),
    "C": Network(
        "C",
        "k12 – [J2] – (k23 ∥ c23)",
        (
            Spring("k12", "1", "2"),
            Spring("k23", "2", "3"),
            Dashpot("c23", "2", "3"),
            Inertia("J2", "2"),
        ),
    ),
    "D": Network(
        "D",
        "c12 – [J2] – (k23 ∥ c23) (modified Voigt)",
        (
            Dashpot("c12", "1", "2"),
            Spring("k23", "2", "3"),
            Dashpot("c23", "2", "3"),
            Inertia("J2", "2"),
        ),
    ),
    "E": Network(
        "E",
        "[k12 – [J2] – c23] ∥ [k14 – [J4] – c43] (double Maxwell)",
        (
            Spring("k12", "1", "2"),
            Dashpot("c23", "2", "3"),
            Inertia("J2", "2"),
            Spring("k14", "1", "4"),
            Dashpot("c43", "4", "3"),
            Inertia("J4", "4"),
        ),
    ),
}

STATIC = Network(
    "static",
    "two-stage spring (k1 up to ±θt, k2 beyond; k1 = 0: a clearance) ∥ friction",
    (TwoStageSpring("k1", "k2", "theta_t"),),
)

FORMULAS = {
    "static": "k2 + (k1 − k2)·(2/π)(asin u + u√(1 − u²)), u = θt/Θ (describing function)",
    "A": "k13 + iωc13",
    "B": "iωc23·k12 / (k12 − J2ω² + iωc23)",
    "C": "k12(k23 + iωc23) / (k12 + k23 − J2ω² + iωc23)",
    "D": "iωc12(k23 + iωc23) / (k23 − J2ω² + iω(c12 + c23))",
    "E": "iωc23·k12/(k12 − J2ω² + iωc23) + iωc43·k14/(k14 − J4ω² + iωc43)",
}

_KINDS = {
    "k": ("N·m/rad", 1e-3, 1e8, "torsional spring between nodes {a} and {b}"),
    "c": ("N·m·s/rad", 1e-5, 1e6, "viscous dashpot between nodes {a} and {b}"),
    "J": ("kg·m²", 0.0, 10.0, "inertia of internal node {a}"),
}

FRICTION_PARAMS = {
    "Tf": Parameter("Tf", 2.865, 0.0, 1e5, "N·m", "slip torque of the dry-friction element"),
    "kf": Parameter("kf", 2.0e5, 1e-2, 1e10, "N·m/rad", "shear stiffness of the friction element"),
    "gap": Parameter(
        "gap", 1e-3, 0.0, 1.0, "rad", "backlash half-width in series with the friction element"
    ),
    "muf_m_R": Parameter(
        "muf_m_R",
        0.007,
        0.0,
        1e3,
        "kg·m",
        "centrifugal slip-torque coefficient μf·m·R (paper's form)",
    ),
    "muf_m_R2": Parameter(
        "muf_m_R2",
        0.0007,
        0.0,
        1e3,
        "kg·m²",
        "centrifugal slip-torque coefficient μf·m·R² (torque-consistent form)",
    ),
}

# Documented default values: order-of-magnitude choices after the paper (§5.1: J ≈ 0.005
# kg·m² for a 1 kg, 100 mm disk; model B with J2 = 0.04 kg·m² and a 30 Hz resonance; a
# quasi-static stiffness near 20 N·m/deg), tuned so that the spectra show the §5.1 trends
# (A flat k′ and linear Δd; B one peak; D and E two peaks and a valley, 1–200 Hz).
DEFAULTS = {
    "A": {"k13": 1163.0, "c13": 0.5},
    "B": {"k12": 1421.2, "c23": 20.0, "J2": 0.04},
    "C": {"k12": 2000.0, "k23": 2000.0, "c23": 5.0, "J2": 0.005},
    "D": {"c12": 15.0, "k23": 1200.0, "c23": 0.5, "J2": 0.02},
    "E": {"k12": 600.0, "c23": 1.5, "J2": 0.0002, "k14": 600.0, "c43": 30.0, "J4": 0.0002},
    # a passenger-car clutch in neutral: soft first stage ±3°, main stage beyond
    "static": {"k1": 200.0, "k2": 1163.0, "theta_t": 0.0524},
}


def element_parameters(network: Network, inertia: bool = True) -> list[Parameter]:
    """Parameter records of a network's elements, with the model's default values."""
    out = []
    defaults = DEFAULTS.get(network.name, {})
    for e in network.elements:
        if isinstance(e, TwoStageSpring):
            out += [
                Parameter(
                    e.k1,
                    defaults.get(e.k1, 100.0),
                    0.0,
                    1e8,
                    "N·m/rad",
                    "first-stage stiffness (0: a clearance)",
                ),
                Parameter(
                    e.k2, defaults.get(e.k2, 1000.0), 1e-3, 1e8, "N·m/rad", "second-stage stiffness"
                ),
                Parameter(
                    e.theta_t,
                    defaults.get(e.theta_t, 0.05),
                    1e-6,
                    1.0,
                    "rad",
                    "transition angle between the stages (either side of zero)",
                ),
            ]
            continue
        if isinstance(e, Inertia):
            if not inertia:
                continue
            unit, lo, hi, text = _KINDS["J"]
            desc = text.format(a=e.node)
        else:
            unit, lo, hi, text = _KINDS["k" if isinstance(e, Spring) else "c"]
            desc = text.format(a=e.a, b=e.b)
        value = DEFAULTS.get(network.name, {}).get(e.param, 1.0)
        out.append(Parameter(e.param, value, lo, hi, unit, desc))
    return out
