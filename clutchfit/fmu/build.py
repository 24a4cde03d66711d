"""Build an FMI 2.0 co-simulation FMU of a fitted clutch.

The FMU holds the network's trapezoidal step (written in C by CasADi from the same network
description as everything else), the friction element as the exact play operator (Coulomb,
Jenkins, or Jenkins behind a backlash) and a static clutch's two-stage spring. Inputs: ``phi``
(relative angle across the clutch, rad) and ``w`` (its rate, rad/s); output ``tau``
(transmitted torque, N·m, or driving-point with ``torque_at: input``). Each communication step
is split into internal steps of ``internal_step`` seconds; within a step the inputs are
extrapolated from the last two communication points (second order), and the inputs the master
sets at the end of a step correct the state exactly (the step is linear in its end input), so
that with ``internal_step`` equal to the communication step the FMU's states follow the same
recursion as :func:`clutchfit.simulate.simulate`. Every fitted parameter is
an FMU parameter with its value as start value.
"""

from __future__ import annotations

import hashlib
import io
import shutil
import subprocess
import tempfile
import uuid
import zipfile
from pathlib import Path
from xml.sax.saxutils import escape

from .. import __version__
from .._files import atomic_write
from ..errors import ClutchfitError
from .discrete import discrete_function

HERE = Path(__file__).resolve().parent

C_TEMPLATE = (HERE / "clutch.c.in").read_text(encoding="utf-8")

SI_UNITS = {
    "rad": '<BaseUnit rad="1"/>',
    "rad/s": '<BaseUnit s="-1" rad="1"/>',
    "N.m": '<BaseUnit kg="1" m="2" s="-2"/>',
    "N.m/rad": '<BaseUnit kg="1" m="2" s="-2" rad="-1"/>',
    "N.m.s/rad": '<BaseUnit kg="1" m="2" s="-1" rad="-1"/>',
    "kg.m2": '<BaseUnit kg="1" m="2"/>',
    "s": '<BaseUnit s="1"/>',
    "kg.m": '<BaseUnit kg="1" m="1"/>',
}
UNIT_NAMES = {
    "N·m": "N.m",
    "N·m/rad": "N.m/rad",
    "N·m·s/rad": "N.m.s/rad",
    "kg·m²": "kg.m2",
    "rad": "rad",
    "kg·m": "kg.m",
}


def find_compiler() -> str:
    for cc in ("cc", "gcc", "clang"):
        path = shutil.which(cc)
        if path:
            return path
    raise ClutchfitError(
        "no C compiler found (cc, gcc or clang): install one to build an FMU binary"
    )


def build_fmu(fit, path, internal_step: float = 1e-4, force: bool = False) -> Path:
    """Write ``fit`` as an FMI 2.0 co-simulation FMU at ``path`` (C sources + linux64 binary)."""
    model = fit.model
    o = model.options
    if o.friction_law != "constant":
        raise ClutchfitError("an FMU needs a constant slip torque (friction_law 'constant')")
    if not internal_step > 0:
        raise ClutchfitError("internal_step must be > 0 s")
    cc = find_compiler()
    names = model.param_names
    values = [float(fit.params[n]) for n in names]
    setup, nx = discrete_function(model)
    ident = "clutchfit_" + model.name
    guid = (
        "{"
        + str(
            uuid.uuid5(
                uuid.NAMESPACE_URL,
                "clutchfit:"
                + hashlib.sha256(repr((model.name, o, values, internal_step)).encode()).hexdigest(),
            )
        )
        + "}"
    )
    fcode = {"none": 0, "coulomb": 1, "jenkins": 2, "backlash": 3}[o.friction]

    def index(n):
        return names.index(n) if n in names else 0

    subs = {
        "@MODEL@": model.name,
        "@VERSION@": __version__,
        "@NP@": str(len(names)),
        "@NX@": str(nx),
        "@FRICTION@": str(fcode),
        "@I_TF@": str(index("Tf")),
        "@I_KF@": str(index("kf")),
        "@I_GAP@": str(index("gap")),
        "@STATIC@": "1" if model.name == "static" else "0",
        "@I_K1@": str(index("k1")),
        "@I_K2@": str(index("k2")),
        "@I_TT@": str(index("theta_t")),
        "@SZ_ARG@": str(setup.sz_arg()),
        "@SZ_RES@": str(setup.sz_res()),
        "@SZ_IW@": str(setup.sz_iw()),
        "@SZ_W@": str(setup.sz_w()),
        "@P_START@": ", ".join(repr(v) for v in values),
        "@GUID@": guid,
        "@STEP@": repr(float(internal_step)),
    }
    code = C_TEMPLATE
    for k, v in subs.items():
        code = code.replace(k, v)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        src = tmp / "sources"
        src.mkdir()
        (src / "clutch.c").write_text(code, encoding="utf-8")
        cg = setup.generate("setup.c", {"casadi_int": "long long", "with_header": False})
        shutil.move(cg, src / "setup.c")
        for h in (HERE / "include").glob("*.h"):
            shutil.copy(h, src / h.name)
        (tmp / "binaries" / "linux64").mkdir(parents=True)
        so = tmp / "binaries" / "linux64" / f"{ident}.so"
        cmd = [
            cc,
            "-shared",
            "-fPIC",
            "-O2",
            "-I",
            str(src),
            str(src / "clutch.c"),
            str(src / "setup.c"),
            "-o",
            str(so),
            "-lm",
        ]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            raise ClutchfitError(f"the C compiler failed: {r.stderr.strip().splitlines()[-1:]}")
        (tmp / "modelDescription.xml").write_text(
            model_description(fit, ident, guid, internal_step), encoding="utf-8"
        )
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
            for f in sorted(tmp.rglob("*")):
                if f.is_file():
                    z.write(f, f.relative_to(tmp).as_posix())
    return atomic_write(path, buf.getvalue(), force=force)


def model_description(fit, ident, guid, internal_step) -> str:
    model = fit.model
    units_used = {"rad", "rad/s", "N.m", "s"}
    params = []
    for i, n in enumerate(model.param_names):
        prm = model.parameter(n)
        unit = UNIT_NAMES.get(prm.unit, "")
        if unit:
            units_used.add(unit)
        uattr = f' unit="{unit}"' if unit else ""
        params.append(
            f'    <ScalarVariable name="{n}" valueReference="{4 + i}" causality="parameter"'
            f' variability="fixed" description="{escape(prm.description)}">\n'
            f'      <Real start="{float(fit.params[n])!r}"{uattr}/>\n    </ScalarVariable>'
        )
    unit_defs = "\n".join(
        f'    <Unit name="{u}">{SI_UNITS[u]}</Unit>' for u in sorted(units_used) if u in SI_UNITS
    )
    desc = escape(
        f"clutchfit model {model.name}: {model.network.structure}; "
        f"friction {model.options.friction}; torque at {model.options.torque_at}"
    )
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="clutchfit_{model.name}" guid="{guid}"
  description="{desc}" generationTool="clutchfit {__version__}" variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="{ident}" canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false" canBeInstantiatedOnlyOncePerProcess="false"/>
  <UnitDefinitions>
{unit_defs}
  </UnitDefinitions>
  <DefaultExperiment startTime="0" stepSize="{internal_step!r}"/>
  <ModelVariables>
    <ScalarVariable name="phi" valueReference="0" causality="input" variability="continuous"
      description="relative angle across the clutch (node 1 minus node 3)">
      <Real start="0" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="w" valueReference="1" causality="input" variability="continuous"
      description="rate of phi">
      <Real start="0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="tau" valueReference="2" causality="output" variability="continuous"
      description="torque of the clutch at its sensor">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="internal_step" valueReference="3" causality="parameter"
      variability="fixed" description="internal step of the trapezoidal scheme">
      <Real start="{internal_step!r}" unit="s"/>
    </ScalarVariable>
{chr(10).join(params)}
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1 2"/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3" dependencies="1 2"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"""
