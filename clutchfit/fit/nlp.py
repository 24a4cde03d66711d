r"""The fitting NLP, built once per (model, options, layout, data shape) and reused.

Decision variables are the logarithms of the free parameters (and the exponent of a power
law); the data, the weights and the fixed values are NLP parameters, so a new start or a
new dataset of the same shape reuses the same solver. The objective is

.. math:: f(x) = \tfrac12 \sum_i \big(w'_i (k'(\omega_i, \Theta_i; x) - y'_i)\big)^2
               + \big(w''_i (q(\omega_i, \Theta_i; x) - y''_i)\big)^2,

with :math:`q = k''` or :math:`q = \eta = k''/k'` as the data give. With a knot, the
equality constraints

.. math:: \pi\Theta_L\,k''(\omega_k, \Theta_L; x)/\psi_k - 1 = 0

put the ψ curve of every amplitude level :math:`L` through :math:`(\omega_k, \psi_k)`.
IPOPT solves it with exact second derivatives (or a Gauss–Newton Hessian :math:`J^\top J`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..models import Model

HESSIANS = ("exact", "gauss-newton")


@dataclass(frozen=True)
class Layout:
    """How each model parameter is made from decision variables.

    ``rows[j]`` is ``("free", k)`` (parameter = exp(x[k])), ``("fixed", k)`` (fixed value
    k), ``("levels", (k0, k1, ...))`` (one variable per amplitude level; the level of each
    point in ``level_index``) or ``("power", (k_ref, k_beta))`` (exp(x[k_ref]) · p^x[k_beta]).
    ``knot`` is None, ``"free"`` (x ends with log ωk, log ψk) or ``"fixed"`` (the NLP
    parameters end with ωk, ψk).
    """

    rows: tuple
    n_x: int
    n_fixed: int
    level_index: tuple | None = None
    levels: tuple = ()
    theta_ref: float = 1.0
    knot: str | None = None

    @property
    def linear(self) -> tuple:
        """Indices of decision variables that are not logarithms (power-law exponents)."""
        return tuple(ref[1] for kind, ref in self.rows if kind == "power")


def param_rows(layout: Layout, x, fixed, amp_row, N):
    """Parameter matrix (n_p × N) of symbolic or numeric decision variables."""
    rows = []
    for kind, ref in layout.rows:
        if kind == "free":
            rows.append(ca.repmat(ca.exp(x[ref]), 1, N))
        elif kind == "fixed":
            rows.append(ca.repmat(fixed[ref], 1, N))
        elif kind == "levels":
            idx = layout.level_index
            rows.append(ca.horzcat(*[ca.exp(x[ref[idx[i]]]) for i in range(N)]))
        else:
            k_ref, k_beta = ref
            rows.append(ca.exp(x[k_ref] + x[k_beta] * ca.log(amp_row / layout.theta_ref)))
    return ca.vertcat(*rows)


def level_vector(layout: Layout, x, fixed, level: int):
    """Parameter vector at amplitude level ``level`` (for the knot constraints)."""
    out = []
    amp = layout.levels[level]
    for kind, ref in layout.rows:
        if kind == "free":
            out.append(ca.exp(x[ref]))
        elif kind == "fixed":
            out.append(fixed[ref])
        elif kind == "levels":
            out.append(ca.exp(x[ref[level]]))
        else:
            out.append(ca.exp(x[ref[0]] + x[ref[1]] * math.log(amp / layout.theta_ref)))
    return ca.vertcat(*out)


class Problem:
    """A compiled NLP with its residual, Jacobian and constraint functions."""

    def __init__(
        self,
        model: Model,
        layout: Layout,
        n_points: int,
        loss_kind: str,
        hessian: str = "exact",
        ipopt_options=(),
    ):
        self.model, self.layout, self.n_points, self.loss_kind = model, layout, n_points, loss_kind
        N = n_points
        x = ca.SX.sym("x", layout.n_x)
        omega = ca.SX.sym("omega", 1, N)
        amp = ca.SX.sym("amp", 1, N)
        ys = ca.SX.sym("ys", 1, N)
        yl = ca.SX.sym("yl", 1, N)
        ws = ca.SX.sym("ws", 1, N)
        wl = ca.SX.sym("wl", 1, N)
        fixed = ca.SX.sym("fixed", layout.n_fixed)
        knot_p = ca.SX.sym("knot", 2 if layout.knot == "fixed" else 0)
        p = ca.vertcat(omega.T, amp.T, ys.T, yl.T, ws.T, wl.T, fixed, knot_p)
        P = param_rows(layout, x, fixed, amp, N)
        k_re, k_im, _, _ = model.symbolic(omega, amp, P)
        q = k_im if loss_kind == "loss" else k_im / k_re
        r = ca.vertcat(((k_re - ys) * ws).T, ((q - yl) * wl).T)
        f = 0.5 * ca.dot(r, r)
        g = ca.SX(0, 1)
        if layout.knot is not None:
            if layout.knot == "free":
                wk, psik = ca.exp(x[layout.n_x - 2]), ca.exp(x[layout.n_x - 1])
            else:
                wk, psik = knot_p[0], knot_p[1]
            cons = []
            for level, a in enumerate(layout.levels):
                _, kpp, _, _ = model.symbolic(wk, a, level_vector(layout, x, fixed, level))
                cons.append(math.pi * a * kpp / psik - 1.0)
            g = ca.vertcat(*cons)
        self.n_g = int(g.numel())
        self.residual = ca.Function("residual", [x, p], [r])
        self.jacobian = ca.Function("jacobian", [x, p], [ca.jacobian(r, x)])
        self.constraints = ca.Function("constraints", [x, p], [g, ca.jacobian(g, x)])
        opts = {
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "print_time": False,
            "ipopt.tol": 1e-10,
            "ipopt.acceptable_tol": 1e-7,
            "ipopt.max_iter": 300,
            "ipopt.mu_strategy": "adaptive",
            "error_on_fail": False,
        }
        opts.update({f"ipopt.{k}": v for k, v in dict(ipopt_options).items()})
        if hessian == "gauss-newton":
            lam_f = ca.SX.sym("lam_f")
            lam_g = ca.SX.sym("lam_g", self.n_g)
            J = ca.jacobian(r, x)
            H = lam_f * ca.mtimes(J.T, J)
            if self.n_g:
                H = H + ca.hessian(ca.dot(lam_g, g), x)[0]
            opts["hess_lag"] = ca.Function("hess_gn", [x, p, lam_f, lam_g], [ca.triu(H)])
        nlp = {"x": x, "p": p, "f": f, "g": g}
        self.solver = ca.nlpsol("clutchfit_fit", "ipopt", nlp, opts)

    def pack(self, omega, amp, ys, yl, ws, wl, fixed, knot=()) -> np.ndarray:
        return np.concatenate(
            [omega, amp, ys, yl, ws, wl, np.asarray(fixed, float), np.asarray(knot, float)]
        )

    def solve(self, x0, p, lbx, ubx):
        kw = {"x0": x0, "p": p, "lbx": lbx, "ubx": ubx}
        if self.n_g:
            kw["lbg"] = np.zeros(self.n_g)
            kw["ubg"] = np.zeros(self.n_g)
        sol = self.solver(**kw)
        stats = self.solver.stats()
        # IPOPT relaxes bounds by a hair (bound_relax_factor); report values inside them
        x = np.clip(np.asarray(sol["x"]).ravel(), lbx, ubx)
        return x, float(sol["f"]), stats


@functools.lru_cache(maxsize=64)
def get_problem(
    model: Model,
    layout: Layout,
    n_points: int,
    loss_kind: str,
    hessian: str = "exact",
    ipopt_options: tuple = (),
) -> Problem:
    """The cached :class:`Problem` for this structure (built on first use)."""
    return Problem(model, layout, n_points, loss_kind, hessian, ipopt_options=ipopt_options)
