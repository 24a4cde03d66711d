r"""Assembly of the 4-DOF gearbox with a clutch network between flywheel and hub.

Coordinates are the angles of every node relative to a rigid rotation at the set speed,
:math:`\theta_i(t) = \Omega_i t + x_i(t)` (Ω for flywheel, hub and input gear,
Ω r3/r4 for the loose gear), so a constant drag becomes a constant force and a steady run
stays near zero. Nodes: 0 flywheel J1, 1 hub J2, 2 input gear J3, 3 loose gear J4, then the
clutch network's internal nodes (with their inertia, or none: a massless node is an
algebraic force balance and adds no degree of freedom to integrate).

Elements:

* clutch network between flywheel (its node 1) and hub (its node 3), the clutch's friction
  element in parallel (Jenkins, play operator), the static clutch's two-stage spring;
* for a clutch without static stiffness (B, D, E), which would creep without bound under the
  mean torque, a mean-free formulation (default): the mean engine torque is passed from
  flywheel to hub as a constant and the network carries only the fluctuation; or, with
  :attr:`Gearbox.parallel_stiffness` > 0, a spring in parallel that carries it;
* input shaft k_shaft ∥ c_shaft between hub and input gear;
* mesh on the relative coordinate :math:`\delta = r_3 x_3 - r_4 x_4` (m): dead zone of
  half-width b/2, stiffness k_mesh and damping c_mesh only in contact;
* drag on both gears, :math:`T_{d,i} + c_{d,i}\dot\theta_i`: its constant part at the set
  speed is a constant force, its speed-proportional part a dashpot to ground.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import units
from ..errors import OptionError
from ..models import Model
from ..models.network import TwoStageSpring
from .gearbox import Gearbox, mean_drag
from .kernel import FRICTION, POTENTIAL

GROUPS = ("clutch", "shaft", "drag")


@dataclass
class System:
    """Matrices and elements of one gearbox + clutch, ready for the kernel."""

    K: np.ndarray
    M: np.ndarray  # diagonal of the inertia matrix
    Cg: np.ndarray  # (groups, N, N) dashpot matrices: clutch, shaft, drag
    B: np.ndarray  # (m, N) element vectors
    kinds: np.ndarray
    eprm: np.ndarray
    names: list[str]  # element names: "friction", "clutch spring", "mesh"
    fconst: np.ndarray
    mean_torque: float
    omega: float
    Kgroups: dict[str, np.ndarray]
    n_clutch_nodes: int
    mean_free: bool = False

    @property
    def coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """The distinct element vectors (rows) and each element's row: elements on one
        coordinate share one unknown of the step's Newton iteration."""
        rows, index = [], []
        for b in self.B:
            for k, r in enumerate(rows):
                if np.array_equal(r, b):
                    index.append(k)
                    break
            else:
                rows.append(b)
                index.append(len(rows) - 1)
        return np.array(rows), np.array(index, dtype=np.int64)

    @property
    def C(self) -> np.ndarray:
        return self.Cg.sum(axis=0)

    @property
    def mesh(self) -> int:
        return self.names.index("mesh")


def has_static_stiffness(model: Model, values: dict) -> bool:
    """Whether the clutch network alone holds a static relative angle."""
    net = model.network
    if any(isinstance(e, TwoStageSpring) for e in net.elements):
        return True
    K, _, _ = net.matrices(values)
    # stiffness at the input with the output held and the internal nodes free
    inner = list(range(2, K.shape[0]))
    if not inner:
        return K[0, 0] > 0
    Kii = K[np.ix_(inner, inner)]
    try:
        kd = K[0, 0] - K[0, inner] @ np.linalg.solve(Kii, K[inner, 0])
    except np.linalg.LinAlgError:
        kd = K[0, 0] - K[0, inner] @ np.linalg.lstsq(Kii, K[inner, 0], rcond=None)[0]
    return kd > 1e-9 * max(1.0, np.abs(K).max())


def assemble(model: Model, values: dict, gb: Gearbox, rpm: float) -> System:
    """The system matrices for a clutch ``model`` with SI ``values`` in gearbox ``gb``."""
    net = model.network
    Kc, Cc, Mc = net.matrices(values)
    nodes = net.nodes
    nc = len(nodes) - 2
    N = 4 + nc
    # clutch node -> system node
    where = {0: 0, 1: 1}
    for i in range(2, len(nodes)):
        where[i] = 4 + i - 2
    K = np.zeros((N, N))
    Ccl = np.zeros((N, N))
    M = np.zeros(N)
    for a in range(len(nodes)):
        for b in range(len(nodes)):
            K[where[a], where[b]] += Kc[a, b]
            Ccl[where[a], where[b]] += Cc[a, b]
    for i in range(2, len(nodes)):
        M[where[i]] = Mc[i, i]
    Kclutch = K.copy()
    mean_free = False
    if not has_static_stiffness(model, values):
        kp = gb.parallel_stiffness
        if kp > 0:
            for i, j, sg in ((0, 0, 1), (1, 1, 1), (0, 1, -1), (1, 0, -1)):
                K[i, j] += sg * kp
            Kclutch = K.copy()
        else:
            mean_free = True
    M[0], M[1], M[2], M[3] = gb.J1, gb.J2 + M[1], gb.J3, gb.J4
    Ksh = np.zeros((N, N))
    Csh = np.zeros((N, N))
    for i, j, sg in ((1, 1, 1), (2, 2, 1), (1, 2, -1), (2, 1, -1)):
        Ksh[i, j] += sg * gb.k_shaft
        Csh[i, j] += sg * gb.c_shaft
    K = K + Ksh
    Cd = np.zeros((N, N))
    ratio = gb.r3 / gb.r4
    Cd[2, 2] = gb.cdrag3
    Cd[3, 3] = gb.cdrag4
    omega = units.rpm_to_rad_s(rpm)
    fconst = np.zeros(N)
    fconst[2] = -(gb.drag3 + gb.cdrag3 * omega)
    fconst[3] = -(gb.drag4 + gb.cdrag4 * omega * ratio)
    Tm = mean_drag(gb, omega) if gb.mean_torque is None else float(gb.mean_torque)
    fconst[0] = Tm
    if mean_free:
        # mean-free clutch: the mean torque passes from flywheel to hub as a constant, the
        # network carries only the fluctuation (it has no static stiffness to hold a mean)
        fconst[0] -= Tm
        fconst[1] += Tm
    # nonlinear elements
    B, kinds, prm, names = [], [], [], []
    rel = np.zeros(N)
    rel[0], rel[1] = 1.0, -1.0
    opts = model.options
    if opts.friction != "none" and values.get("Tf", 0.0) > 0:
        if opts.friction_law != "constant":
            raise OptionError(
                "rattle: a frequency-dependent (centrifugal) slip torque has no time-domain"
                " form; fit with --friction-law constant"
            )
        if opts.friction == "backlash":
            raise OptionError(
                "rattle: friction with a backlash in series is not supported in the gearbox;"
                " use jenkins or coulomb friction"
            )
        kf = values["kf"] if opts.friction == "jenkins" else gb.coulomb_stiffness
        B.append(rel.copy())
        kinds.append(FRICTION)
        prm.append([values["Tf"], kf, 0.0, 0.0])
        names.append("friction")
    for e in net.elements:
        if isinstance(e, TwoStageSpring):
            B.append(rel.copy())
            kinds.append(POTENTIAL)
            prm.append([values[e.k1], values[e.k2], values[e.theta_t], 0.0])
            names.append("clutch spring")
    bm = np.zeros(N)
    bm[2], bm[3] = gb.r3, -gb.r4
    B.append(bm)
    kinds.append(POTENTIAL)
    prm.append([0.0, gb.k_mesh, 0.5 * gb.backlash, gb.c_mesh])
    names.append("mesh")
    return System(
        K=K,
        M=M,
        Cg=np.stack([Ccl, Csh, Cd]),
        B=np.array(B),
        kinds=np.array(kinds, dtype=np.int64),
        eprm=np.array(prm, float),
        names=names,
        fconst=fconst,
        mean_torque=Tm,
        omega=omega,
        Kgroups={"clutch": Kclutch, "shaft": Ksh},
        n_clutch_nodes=nc,
        mean_free=mean_free,
    )


def static_state(sys: System) -> np.ndarray:
    """Deflections under the mean torques with the friction carrying nothing.

    The drive flank of the mesh is in contact; the nonlinear springs are inverted for the
    torque they carry (every element's torque is known from the drag it must overcome).
    """
    N = sys.K.shape[0]
    K = sys.K.copy()
    f = sys.fconst.copy()
    # the mesh and the static clutch's two-stage spring carry known forces: linearize
    # them about the loaded side (exact for piecewise-linear elements on one branch)
    x = np.zeros(N)
    for it in range(20):
        Kt = K.copy()
        ft = f.copy()
        for e, kind in enumerate(sys.kinds):
            if kind != POTENTIAL:
                continue
            b = sys.B[e]
            k1, k2, t, _ = sys.eprm[e]
            s = b @ x
            if abs(s) > t or it == 0:  # everything is loaded forward at first
                k, off = k2, (1.0 if s >= 0 else -1.0) * (k1 - k2) * t
            else:
                k, off = k1, 0.0
            Kt += k * np.outer(b, b)
            ft -= off * b
        # the rigid rotation is free: pin it by the mean of the flywheel
        A = np.vstack([Kt, np.eye(N)[0]])
        rhs = np.append(ft, 0.0)
        x_new = np.linalg.lstsq(A, rhs, rcond=None)[0]
        if np.allclose(x_new, x, rtol=0, atol=1e-15):
            break
        x = x_new
    return x
