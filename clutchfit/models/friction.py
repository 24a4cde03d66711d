r"""Dry friction: the Jenkins element (spring ``kf`` in series with a Coulomb slider ``Tf``).

Time domain: a play (elastic–perfectly-plastic) operator on the relative angle,

.. math:: z \leftarrow \operatorname{clamp}(z + \Delta\theta, -T_f/k_f, T_f/k_f),
          \qquad T_f(t) = k_f z,

which is exactly the paper's three states (stick, positive slip, negative slip).
Coulomb friction is its limit :math:`k_f \to \infty`.

Frequency domain: the exact first-harmonic describing function of the bilinear loop.
With :math:`u = T_f/(k_f\Theta)` and :math:`\cos\varphi = 1 - 2u`, for :math:`u < 1`

.. math:: k'_f = \frac{k_f}{\pi}\left(\varphi - \tfrac12\sin 2\varphi\right), \qquad
          k''_f = \frac{4T_f(\Theta - T_f/k_f)}{\pi\Theta^2},

and :math:`k'_f = k_f`, :math:`k''_f = 0` while the element sticks (:math:`u \ge 1`).
The energy per cycle is :math:`\Delta_{d,f} = \pi k''_f\Theta^2 = 4T_f(\Theta - T_f/k_f)`.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

FRICTION_KINDS = ("none", "coulomb", "jenkins", "backlash")
FRICTION_LAWS = ("constant", "centrifugal", "centrifugal-torque")
FRICTION_STORAGE = ("describing", "neglect")


def _g_casadi(phi):
    """phi - sin(2 phi)/2, with its series where it cancels."""
    series = phi**3 * (2.0 / 3.0 - phi**2 * (2.0 / 15.0 - phi**2 * 4.0 / 315.0))
    return ca.if_else(phi < 1e-2, series, phi - 0.5 * ca.sin(2 * phi))


def describing_function_sx(Tf, kf, amp, storage: bool = True):
    """Symbolic ``(k'_f, k''_f)`` of the Jenkins element; ``kf=None`` is Coulomb."""
    if kf is None:
        return (ca.SX(0), 4.0 * Tf / (math.pi * amp))
    u = Tf / (kf * amp)
    uc = ca.fmin(ca.fmax(u, 0.0), 1.0)
    phi = 2.0 * ca.asin(ca.sqrt(uc))
    slipping = u < 1.0
    k_im = ca.if_else(slipping, 4.0 * Tf * (amp - Tf / kf) / (math.pi * amp**2), 0.0)
    k_re = ca.if_else(slipping, kf / math.pi * _g_casadi(phi), kf) if storage else ca.SX(0)
    return k_re, k_im


def describing_function(Tf, kf, amp, storage: bool = True):
    """Numpy ``(k'_f, k''_f)`` of the Jenkins element; ``kf=inf`` is Coulomb.

    An independent (numpy) implementation of :func:`describing_function_sx`.
    """
    Tf, amp = np.asarray(Tf, float), np.asarray(amp, float)
    if np.isinf(kf):
        return np.zeros(np.broadcast(Tf, amp).shape), 4.0 * Tf / (np.pi * amp)
    u = Tf / (kf * amp)
    phi = np.arccos(np.clip(1.0 - 2.0 * u, -1.0, 1.0))
    slip = u < 1
    k_re = np.where(slip, kf / np.pi * (phi - 0.5 * np.sin(2 * phi)), kf)
    k_im = np.where(slip, 4.0 * Tf * (amp - Tf / kf) / (np.pi * amp**2), 0.0)
    return (k_re if storage else np.zeros_like(k_re)), k_im


def energy_per_cycle(Tf, kf, amp):
    """The paper's :math:`\\Delta_{d,f} = 4T_f(\\Theta - T_f/k_f)` (0 while sticking)."""
    Tf, amp = np.asarray(Tf, float), np.asarray(amp, float)
    xy = 0.0 if np.isinf(kf) else Tf / kf
    return np.where(amp > xy, 4.0 * Tf * (amp - xy), 0.0)


def slip_torque(Tf0, coefficient, amp, omega):
    r"""Frequency-dependent slip torque (paper §6.1):

    .. math:: T_f(\omega) = T_{f0} + c\,\Theta^2\omega^2/2,

    with :math:`c = \mu_f m R` in the paper's form (dimensionally a force) or
    :math:`c = \mu_f m R^2` in the torque-consistent form.
    """
    return Tf0 + coefficient * amp**2 * omega**2 / 2.0


def play_operator(theta, Tf, kf, state: float = 0.0):
    """Torque of the Jenkins element along a relative-angle path ``theta`` (numpy).

    ``state`` is the initial normalized friction state s = kf z / Tf in [-1, 1];
    ``kf=inf`` gives Coulomb friction. Returns ``(torque, final_state)``.

    Exact for any sampled path: between two reversals of the path the element follows
    s = clamp(s0 + kf (θ − θ0) / Tf, −1, 1) (stick, then slip), which is the paper's
    three-state logic; the path is processed one monotone segment at a time.
    """
    theta = np.asarray(theta, float)
    out = np.empty_like(theta)
    if theta.size == 0:
        return out, float(state)
    if Tf <= 0:
        out[:] = 0.0
        return out, float(state)
    d = np.diff(theta)
    direction = np.sign(d)
    # segment boundaries: where the direction of motion changes (zero steps join either side)
    nz = np.flatnonzero(direction)
    s = float(state)
    out[0] = Tf * s
    if nz.size == 0:
        out[:] = Tf * s
        return out, s
    turns = nz[1:][direction[nz[1:]] != direction[nz[:-1]]]
    starts = np.concatenate([[0], turns])
    ends = np.concatenate([turns, [theta.size - 1]])
    for i0, i1 in zip(starts, ends):
        seg = theta[i0 : i1 + 1]
        rel = seg - seg[0]
        if np.isinf(kf):
            sv = np.where(rel == 0, s, np.sign(rel))
        else:
            sv = np.clip(s + kf * rel / Tf, -1.0, 1.0)
        out[i0 : i1 + 1] = Tf * sv
        s = float(sv[-1])
    return out, s


def backlash_operator(theta, gap, position=None):
    """Position of the far side of a backlash of half-width ``gap`` driven by ``theta``.

    The output follows the input only when the input pushes it: y = clamp(y, θ − g, θ + g),
    exact one monotone segment at a time. ``position`` is the initial output (default
    θ[0], the gap centred). Returns ``(y, final_position)``.
    """
    theta = np.asarray(theta, float)
    y0 = float(theta[0]) if position is None else float(position)
    if theta.size == 0:
        return theta.copy(), y0
    if gap <= 0:
        return theta.copy(), float(theta[-1])
    # running clamp: a cumulative max/min on each monotone segment
    out = np.empty_like(theta)
    d = np.sign(np.diff(theta))
    nz = np.flatnonzero(d)
    if nz.size == 0:
        out[:] = min(max(y0, theta[0] - gap), theta[0] + gap)
        return out, float(out[-1])
    turns = nz[1:][d[nz[1:]] != d[nz[:-1]]]
    starts = np.concatenate([[0], turns])
    ends = np.concatenate([turns, [theta.size - 1]])
    y = y0
    for i0, i1 in zip(starts, ends):
        seg = theta[i0 : i1 + 1]
        yv = np.clip(y, seg - gap, seg + gap)
        out[i0 : i1 + 1] = yv
        y = float(yv[-1])
    return out, y


def backlash_jenkins_torque(theta, Tf, kf, gap, position=None):
    """Torque of a gap (half-width ``gap``), spring ``kf`` and slider ``Tf`` in series.

    The slider position s follows the path as a play operator of half-width
    g + Tf/kf, and T = kf · deadzone(θ − s, g): zero while the gap is open. Returns
    ``(torque, final_slider_position)``.
    """
    theta = np.asarray(theta, float)
    w = gap + Tf / kf
    s, s_end = backlash_operator(theta, w, position)
    x = theta - s
    return kf * np.sign(x) * np.maximum(np.abs(x) - gap, 0.0), s_end


def _backlash_pieces(Tf, kf, gap, amp):
    """(α, β, d_start, d_end) of the descending branch T = α + βθ as travel d grows."""
    x1 = Tf / kf
    return [
        (Tf - kf * amp, kf, 0.0, x1),
        (0.0, 0.0, x1, x1 + 2 * gap),
        (-kf * (amp - x1 - 2 * gap), kf, x1 + 2 * gap, 2 * x1 + 2 * gap),
        (-Tf, 0.0, 2 * x1 + 2 * gap, 2 * amp),
    ]


def describing_function_backlash(Tf, kf, gap, amp, storage=True, sx=False):
    r"""First harmonic of a Jenkins element behind a backlash of half-width ``gap``.

    On the descending branch after a reversal at Θ the torque falls from Tf to 0 over
    Tf/kf of travel, stays 0 across the gap (2g), falls to −Tf over Tf/kf and slips; the
    ascending branch is its mirror. With θ = Θ cos φ and T = α + βθ on each piece,

    .. math:: k' = rac{2}{\pi\Theta}\sum \Big[lpha\sinarphi
              + eta\Thetaig(	frac{arphi}{2} + 	frac{\sin 2arphi}{4}ig)\Big],
              \qquad k'' = rac{4T_f(\Theta - T_f/k_f - g)}{\pi\Theta^2}

    (k″ = 0 and a smaller k′ while the amplitude does not reach slip). ``sx=True`` builds
    the CasADi expression.
    """
    lib = ca if sx else np
    x1 = Tf / kf
    total = 0.0
    for a, b, d0, d1 in _backlash_pieces(Tf, kf, gap, amp):
        c0 = 1.0 - d0 / amp
        c1 = 1.0 - d1 / amp
        if sx:
            c0 = ca.fmin(ca.fmax(c0, -1.0 + 1e-12), 1.0 - 1e-12)
            c1 = ca.fmin(ca.fmax(c1, -1.0 + 1e-12), 1.0 - 1e-12)
        else:
            c0, c1 = np.clip(c0, -1.0, 1.0), np.clip(c1, -1.0, 1.0)
        p0, p1 = (
            lib.arccos(c0) if not sx else ca.acos(c0),
            lib.arccos(c1) if not sx else ca.acos(c1),
        )

        def prim(phi, a=a, b=b):
            return a * lib.sin(phi) + b * amp * (phi / 2 + lib.sin(2 * phi) / 4)

        total = total + prim(p1) - prim(p0)
    k_re = 2.0 / (math.pi * amp) * total
    slip_width = amp - x1 - gap
    if sx:
        k_im = ca.if_else(slip_width > 0, 4 * Tf * slip_width / (math.pi * amp**2), 0.0)
    else:
        k_im = np.where(slip_width > 0, 4 * Tf * slip_width / (math.pi * amp**2), 0.0)
    if not storage:
        k_re = 0.0 * k_re
    return k_re, k_im
