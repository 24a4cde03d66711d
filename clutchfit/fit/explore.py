r"""Batched exploration: many starts improved at once by a projected Levenberg–Marquardt.

Every start is a point :math:`x` of log-parameters. All starts advance together: one
vectorized evaluation of the residuals and their exact Jacobian (the model's CasADi
derivatives, translated to numpy) per iteration, then per start the damped Gauss–Newton
step

.. math:: (J^\top J + \lambda\,\mathrm{diag}(J^\top J))\,\delta = -J^\top r,

projected onto the bounds, accepted where it lowers the cost (λ shrinks) and refused
where it does not (λ grows). The explored minima are then polished by IPOPT on all data.
"""

from __future__ import annotations

import numpy as np


def _param_tensor(layout, X, fixed, amp):
    """Parameter values (n_p, M, N) and, per row, ``[(k, dP/dx_k / P, points), ...]``."""
    M, N = X.shape[0], amp.size
    ones = np.ones(N)
    rows, drivers = [], []
    for kind, ref in layout.rows:
        if kind == "free":
            rows.append(np.broadcast_to(np.exp(X[:, ref])[:, None], (M, N)))
            drivers.append([(ref, ones, slice(None))])
        elif kind == "fixed":
            rows.append(np.full((M, N), fixed[ref]))
            drivers.append([])
        elif kind == "levels":
            idx = np.asarray(layout.level_index)
            rows.append(np.exp(X[:, np.asarray(ref)[idx]]))
            drivers.append([(ref[lv], ones, idx == lv) for lv in range(len(ref))])
        else:
            k_ref, k_beta = ref
            lp = np.log(amp / layout.theta_ref)
            rows.append(np.exp(X[:, [k_ref]] + X[:, [k_beta]] * lp[None, :]))
            drivers.append([(k_ref, ones, slice(None)), (k_beta, lp, slice(None))])
    return np.stack(rows), drivers


def residuals_and_jacobian(model, layout, pts, X, want_jac=True):
    """Weighted residuals (M, 2N) and Jacobian w.r.t. X (M, 2N, n_x) for every start."""
    omega, amp, ys, yl, ws, wl, fixed, loss_kind = pts
    N = omega.size
    P, drivers = _param_tensor(layout, X, fixed, amp)
    k_re, k_im, d_re, d_im = model.numpy_jacobian(omega[None, None, :], amp[None, None, :], P)
    k_re, k_im = k_re[0], k_im[0]
    if loss_kind == "eta":
        q = k_im / k_re
        d_q = (d_im * k_re - k_im * d_re) / k_re**2
    else:
        q, d_q = k_im, d_im
    r = np.concatenate([(k_re - ys) * ws, (q - yl) * wl], axis=1)
    if not want_jac:
        return r, None
    M, n_x = X.shape
    J = np.zeros((M, 2 * N, n_x))
    for j, drv in enumerate(drivers):
        if not drv:
            continue
        gs = d_re[j] * P[j] * ws
        gl = d_q[j] * P[j] * wl
        for k, coeff, sel in drv:
            J[:, :N, k][:, sel] += (gs * coeff)[:, sel]
            J[:, N:, k][:, sel] += (gl * coeff)[:, sel]
    return r, J


def batched_lm(model, layout, pts, X0, lbx, ubx, iterations=40):
    """Improve every start of ``X0`` (M, n_x); returns ``(X, cost)`` (cost = ½‖r‖²)."""
    X = np.clip(np.array(X0, float), lbx, ubx)
    M, n = X.shape
    with np.errstate(all="ignore"):
        r, J = residuals_and_jacobian(model, layout, pts, X)
        cost = _cost(r)
        lam = np.full(M, 1e-2)
        eye = np.eye(n)
        stall = np.zeros(M, int)
        for _ in range(iterations):
            act = np.flatnonzero((stall < 2) & (lam < 1e9))  # starts still moving
            if act.size == 0:
                break
            Ja, ra = J[act], r[act]
            A = np.einsum("mri,mrj->mij", Ja, Ja)
            g = np.einsum("mri,mr->mi", Ja, ra)
            D = np.einsum("mii->mi", A) + 1e-12
            H = A + lam[act, None, None] * (D[:, :, None] * eye)
            try:
                step = -np.linalg.solve(H, g[..., None])[..., 0]
            except np.linalg.LinAlgError:
                step = -np.stack([np.linalg.lstsq(Hm, gm, rcond=None)[0] for Hm, gm in zip(H, g)])
            step = np.where(np.isfinite(step), step, 0.0)
            step = np.clip(step, -2.0, 2.0)  # a factor e² per iteration at most
            Xt = np.clip(X[act] + step, lbx, ubx)
            rt, Jt = residuals_and_jacobian(model, layout, pts, Xt)
            ct = _cost(rt)
            better = ct < cost[act]
            gain = np.where(better, (cost[act] - ct) / np.maximum(cost[act], 1e-300), 0.0)
            upd = act[better]
            X[upd], r[upd], J[upd], cost[upd] = Xt[better], rt[better], Jt[better], ct[better]
            lam[act] = np.where(
                better, np.maximum(lam[act] / 3, 1e-9), np.minimum(lam[act] * 4, 1e9)
            )
            # converged: two accepted steps in a row that gain less than 1e-10 (relative);
            # a refused step only raises λ (a start whose λ reaches 1e9 is stuck)
            tiny = better & (gain < 1e-10)
            stall[act] = np.where(tiny, stall[act] + 1, np.where(better, 0, stall[act]))
    return X, cost


def _cost(r):
    c = 0.5 * np.einsum("mr,mr->m", r, r)
    return np.where(np.isfinite(c), c, np.inf)
