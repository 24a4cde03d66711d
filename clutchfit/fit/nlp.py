r"""The fitting NLP, built once per (model, options, layout, data shape) and reused.

Decision variables are the logarithms of the free parameters; the data, the weights and
the fixed parameter values are NLP parameters, so a new start or a new dataset of the same
shape reuses the same solver. The objective is

.. math:: f(x) = \tfrac12 \sum_i \big(w'_i (k'(\omega_i, \Theta_i; e^x) - y'_i)\big)^2
               + \big(w''_i (q(\omega_i, \Theta_i; e^x) - y''_i)\big)^2,

with :math:`q = k''` or :math:`q = \eta = k''/k'` as the data give, minimized by IPOPT with
exact second derivatives (or a Gauss–Newton Hessian :math:`J^\top J`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..models import Model

HESSIANS = ("exact", "gauss-newton")


@dataclass(frozen=True)
class Layout:
    """How each model parameter is made from decision variables.

    ``rows[j]`` is ``("free", k)`` (decision variable k), ``("fixed", k)`` (fixed value k)
    or ``("levels", (k0, k1, ...))`` (one decision variable per amplitude level, the level
    of each point given by ``level_index``).
    """

    rows: tuple
    n_x: int
    n_fixed: int
    level_index: tuple | None = None


class Problem:
    """A compiled NLP with its residual and Jacobian functions."""

    def __init__(
        self,
        model: Model,
        layout: Layout,
        n_points: int,
        loss_kind: str,
        hessian: str = "exact",
        constraints=None,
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
        p = ca.vertcat(omega.T, amp.T, ys.T, yl.T, ws.T, wl.T, fixed)
        P = self._param_matrix(x, fixed, N)
        k_re, k_im, _, _ = model.symbolic(omega, amp, P)
        q = k_im if loss_kind == "loss" else k_im / k_re
        r = ca.vertcat(((k_re - ys) * ws).T, ((q - yl) * wl).T)
        f = 0.5 * ca.dot(r, r)
        self.residual = ca.Function("residual", [x, p], [r])
        self.jacobian = ca.Function("jacobian", [x, p], [ca.jacobian(r, x)])
        self.prediction = ca.Function("prediction", [x, p], [k_re, k_im, q])
        g = ca.SX(0, 1)
        self.n_g = 0
        if constraints is not None:
            g = constraints(x, p, P, omega, amp)
            self.n_g = g.numel()
        nlp = {"x": x, "p": p, "f": f, "g": g}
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
            H = ca.triu(lam_f * ca.mtimes(J.T, J))
            opts["hess_lag"] = ca.Function("hess_gn", [x, p, lam_f, lam_g], [H])
        self.solver = ca.nlpsol("clutchfit_fit", "ipopt", nlp, opts)
        self.cost = ca.Function("cost", [x, p], [f])

    def _param_matrix(self, x, fixed, N):
        rows = []
        for kind, ref in self.layout.rows:
            if kind == "free":
                rows.append(ca.repmat(ca.exp(x[ref]), 1, N))
            elif kind == "fixed":
                rows.append(ca.repmat(fixed[ref], 1, N))
            else:  # per amplitude level
                idx = self.layout.level_index
                rows.append(ca.horzcat(*[ca.exp(x[ref[idx[i]]]) for i in range(N)]))
        return ca.vertcat(*rows)

    @staticmethod
    def pack(omega, amp, ys, yl, ws, wl, fixed) -> np.ndarray:
        return np.concatenate([omega, amp, ys, yl, ws, wl, np.asarray(fixed, float)])

    def solve(self, x0, p, lbx, ubx, lbg=None, ubg=None):
        kw = {"x0": x0, "p": p, "lbx": lbx, "ubx": ubx}
        if self.n_g:
            kw["lbg"], kw["ubg"] = lbg, ubg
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
