"""The network's trapezoidal step, built symbolically so that CasADi can write it in C.

The same elimination of the massless nodes as :class:`clutchfit.simulate.NetworkStepper`, in
CasADi SX: from the parameters p it gives the state equations ẋ = A x + B u, u = [φ, ω], and the
torque at the sensor τ = c·x + d·u. The FMU forms the trapezoidal step
x_{n+1} = Φ x_n + Γ (u_n + u_{n+1}) from them numerically.
"""

from __future__ import annotations

import casadi as ca

from ..models import Model
from ..models.network import Dashpot, Inertia, Spring


def discrete_function(model: Model) -> tuple[ca.Function, int]:
    """``setup(p, h) -> (A, B, c, d)`` with ẋ = A x + B u, τ = c x + d u; and the state size."""
    net = model.network
    names = model.param_names
    p = ca.SX.sym("p", len(names))
    h = ca.SX.sym("h")
    sym = {n: p[i] for i, n in enumerate(names)}
    nodes = net.nodes
    idx = {n: i for i, n in enumerate(nodes)}
    N = len(nodes)
    K, C, M = ca.SX.zeros(N, N), ca.SX.zeros(N, N), ca.SX.zeros(N, N)
    massless = []
    for e in net.elements:
        if isinstance(e, Inertia):
            if e.param in sym:
                M[idx[e.node], idx[e.node]] += sym[e.param]
            continue
        if not isinstance(e, Spring | Dashpot):
            continue  # memoryless nonlinear elements are written out in C
        T = K if isinstance(e, Spring) else C
        i, j = idx[e.a], idx[e.b]
        v = sym[e.param]
        T[i, i] += v
        T[j, j] += v
        T[i, j] -= v
        T[j, i] -= v
    inner = list(range(2, N))
    n = len(inner)
    krow, crow = (K[0, :], C[0, :]) if model.options.torque_at == "input" else (K[1, :], C[1, :])
    sign = 1.0 if model.options.torque_at == "input" else -1.0
    if n == 0:
        f = ca.Function(
            "setup",
            [p, h],
            [
                ca.SX.zeros(1, 1),
                ca.SX.zeros(1, 2),
                ca.SX.zeros(1, 1),
                sign * ca.horzcat(krow[0], crow[0]),
            ],
        )
        return f, 0
    inert = [
        i
        for i in range(n)
        if model.options.inertia
        and any(isinstance(e, Inertia) and idx[e.node] == inner[i] for e in net.elements)
    ]
    massless = [i for i in range(n) if i not in inert]
    Kii = K[inner, inner]
    Cii = C[inner, inner]
    Mii = M[inner, inner]
    Ki1, Ci1 = K[inner, 0], C[inner, 0]
    nI = len(inert)
    nx = n + nI
    Sv, Tv = ca.SX.zeros(n, nx), ca.SX.zeros(n, 2)
    for j, i in enumerate(inert):
        Sv[i, n + j] = 1.0
    if massless:
        m = massless
        rhs_x = ca.SX.zeros(len(m), nx)
        rhs_x[:, :n] = -Kii[m, :]
        if inert:
            rhs_x -= ca.mtimes(Cii[m, inert], Sv[inert, :])
        rhs_u = ca.horzcat(-Ki1[m], -Ci1[m])
        Cmm = Cii[m, m]
        Sv[m, :] = ca.solve(Cmm, rhs_x)
        Tv[m, :] = ca.solve(Cmm, rhs_u)
    A = ca.SX.zeros(nx, nx)
    B = ca.SX.zeros(nx, 2)
    A[:n, :] = Sv
    B[:n, :] = Tv
    if inert:
        for j, i in enumerate(inert):
            inv = 1.0 / Mii[i, i]
            A[n + j, :n] = -inv * Kii[i, :]
            A[n + j, :] += -inv * ca.mtimes(Cii[i, :], Sv)
            B[n + j, 0] = -inv * Ki1[i]
            B[n + j, 1] = -inv * Ci1[i]
            B[n + j, :] += -inv * ca.mtimes(Cii[i, :], Tv)
    c = ca.SX.zeros(1, nx)
    c[0, :n] = krow[0, 2:]
    c = c + ca.mtimes(crow[0, 2:], Sv)
    d = ca.horzcat(krow[0, 0], crow[0, 0]) + ca.mtimes(crow[0, 2:], Tv)
    # the trapezoidal matrices Φ = (I − hA/2)⁻¹(I + hA/2), Γ = (I − hA/2)⁻¹ hB/2 are formed
    # numerically in C (LU with partial pivoting): a symbolic inverse loses accuracy when a
    # node is nearly massless
    f = ca.Function("setup", [p, h], [A, B, sign * c, sign * d])
    return f, nx
