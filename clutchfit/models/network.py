r"""Lumped torsional networks: springs, dashpots and inertias between named nodes.

One network description gives both views of a model:

* the frequency view, the nodal dynamic stiffness

  .. math:: Z(\omega) = K + i\omega C - \omega^2 M,

  with the internal nodes condensed out (symbolically in CasADi, real and imaginary
  parts kept apart), giving the transmitted stiffness :math:`\tilde k_T = -Z_{31}` and the
  driving-point stiffness :math:`\tilde k_D = Z_{11}` for a unit angle at node 1 and node 3
  held fixed;
* the time view, the matrices :math:`K, C, M` of
  :math:`M\ddot\theta + C\dot\theta + K\theta = \tau` (a descriptor system where a node
  has no inertia).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class Spring:
    """Linear torsional spring ``param`` between nodes ``a`` and ``b`` (N·m/rad)."""

    param: str
    a: str
    b: str


@dataclass(frozen=True)
class Dashpot:
    """Linear viscous dashpot ``param`` between nodes ``a`` and ``b`` (N·m·s/rad)."""

    param: str
    a: str
    b: str


@dataclass(frozen=True)
class Inertia:
    """Rotational inertia ``param`` at node ``node`` (kg·m²)."""

    param: str
    node: str


@dataclass(frozen=True)
class TwoStageSpring:
    r"""A memoryless two-stage spring between the input and the output nodes.

    Stiffness ``k1`` up to the transition angle ``theta_t`` either side of zero, ``k2``
    beyond; ``k1 = 0`` makes the first stage a clearance. Its frequency view is the
    first-harmonic describing function about a zero mean,

    .. math:: k' = k_2 + (k_1 - k_2)\,\tfrac{2}{\pi}\left(\arcsin u + u\sqrt{1-u^2}\right),
              \quad u = \theta_t/\Theta < 1 \quad (k' = k_1 \text{ for } u \ge 1),

    its time view the torque itself (:func:`two_stage_torque`).
    """

    k1: str
    k2: str
    theta_t: str
    a: str = "1"
    b: str = "3"

    @property
    def params(self) -> tuple[str, str, str]:
        return (self.k1, self.k2, self.theta_t)


def two_stage_torque(theta, k1, k2, theta_t):
    """Torque of the two-stage spring at relative angles ``theta`` (numpy)."""
    theta = np.asarray(theta, float)
    mag = np.abs(theta)
    return np.sign(theta) * np.where(mag <= theta_t, k1 * mag, k1 * theta_t + k2 * (mag - theta_t))


def two_stage_df(k1, k2, theta_t, amp):
    """Describing function (storage stiffness) of the two-stage spring; CasADi or numpy."""
    if isinstance(amp, ca.SX) or isinstance(k1, ca.SX):
        u = theta_t / amp
        us = ca.fmin(u, 1.0 - 1e-9)  # keeps asin' and sqrt' finite in the unused branch
        g = (2.0 / np.pi) * (ca.asin(us) + us * ca.sqrt(1.0 - us * us))
        return ca.if_else(u < 1.0, k2 + (k1 - k2) * g, k1)
    u = np.minimum(np.asarray(theta_t, float) / np.asarray(amp, float), 1.0)
    g = (2.0 / np.pi) * (np.arcsin(u) + u * np.sqrt(np.maximum(1.0 - u * u, 0.0)))
    return k2 + (k1 - k2) * g


Element = Spring | Dashpot | Inertia | TwoStageSpring


@dataclass(frozen=True)
class Network:
    """A lumped network between an input node and a fixed output node.

    Parameters
    ----------
    name : str
        Registry name (``"A"`` ... ``"E"``).
    structure : str
        One-line picture of the network, e.g. ``"k12 – [J2] – c23"``.
    elements : tuple
        Springs, dashpots and inertias.
    input_node, output_node : str
        Node 1 (facings, prescribed angle) and node 3 (hub, fixed on the rig).
    """

    name: str
    structure: str
    elements: tuple[Element, ...]
    input_node: str = "1"
    output_node: str = "3"

    @property
    def nodes(self) -> list[str]:
        """All nodes: input, output, then the internal nodes in order of appearance."""
        seen = [self.input_node, self.output_node]
        for e in self.elements:
            for n in (e.node,) if isinstance(e, Inertia) else (e.a, e.b):
                if n not in seen:
                    seen.append(n)
        return seen

    @property
    def internal_nodes(self) -> list[str]:
        return self.nodes[2:]

    def parameter_names(self, inertia: bool = True) -> list[str]:
        """Element parameter names in order; inertias only when ``inertia``."""
        out = []
        for e in self.elements:
            if isinstance(e, TwoStageSpring):
                out.extend(e.params)
            elif inertia or not isinstance(e, Inertia):
                out.append(e.param)
        return out

    def __post_init__(self):
        for e in self.elements:
            if isinstance(e, TwoStageSpring) and {e.a, e.b} != {self.input_node, self.output_node}:
                raise ValueError("a two-stage spring must connect the input and output nodes")

    def nonlinear_torque(self, theta1, values: dict):
        """Torque of the memoryless nonlinear elements (between input and output)."""
        out = np.zeros_like(np.asarray(theta1, float))
        for e in self.elements:
            if isinstance(e, TwoStageSpring):
                out = out + two_stage_torque(theta1, values[e.k1], values[e.k2], values[e.theta_t])
        return out

    def inertia_names(self) -> list[str]:
        return [e.param for e in self.elements if isinstance(e, Inertia)]

    # -- time view ------------------------------------------------------------------------
    def matrices(self, values: dict[str, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Nodal ``K, C, M`` (numpy, node order of :attr:`nodes`); missing inertias are 0."""
        nodes = self.nodes
        idx = {n: i for i, n in enumerate(nodes)}
        n = len(nodes)
        K, C, M = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
        for e in self.elements:
            if isinstance(e, TwoStageSpring):
                continue  # nonlinear: see nonlinear_torque
            if isinstance(e, Inertia):
                M[idx[e.node], idx[e.node]] += values.get(e.param, 0.0)
                continue
            target = K if isinstance(e, Spring) else C
            v = values[e.param]
            i, j = idx[e.a], idx[e.b]
            target[i, i] += v
            target[j, j] += v
            target[i, j] -= v
            target[j, i] -= v
        return K, C, M

    # -- frequency view -------------------------------------------------------------------
    def condensed(self, omega, p: dict, amp=None) -> tuple[tuple, tuple]:
        """Symbolic transmitted and driving-point stiffness as ``((re, im), (re, im))``.

        ``p`` maps parameter names to CasADi expressions (absent inertias count as 0).
        Internal nodes are condensed out one by one (Gaussian elimination on complex
        numbers held as real pairs).
        """
        nodes = self.nodes
        idx = {n: i for i, n in enumerate(nodes)}
        n = len(nodes)
        zero = ca.SX(0) if isinstance(omega, ca.SX) else 0.0
        Z = [[(zero, zero) for _ in range(n)] for _ in range(n)]

        def add(i, j, re, im):
            Z[i][j] = (Z[i][j][0] + re, Z[i][j][1] + im)

        for e in self.elements:
            if isinstance(e, TwoStageSpring):
                keq = two_stage_df(p[e.k1], p[e.k2], p[e.theta_t], amp)
                i, j = idx[e.a], idx[e.b]
                add(i, i, keq, zero)
                add(j, j, keq, zero)
                add(i, j, -keq, zero)
                add(j, i, -keq, zero)
                continue
            if isinstance(e, Inertia):
                if e.param in p:
                    k = idx[e.node]
                    add(k, k, -(omega**2) * p[e.param], zero)
                continue
            v = p[e.param]
            re, im = (v, zero) if isinstance(e, Spring) else (zero, omega * v)
            i, j = idx[e.a], idx[e.b]
            add(i, i, re, im)
            add(j, j, re, im)
            add(i, j, -re, -im)
            add(j, i, -re, -im)

        keep = list(range(n))
        for k in [idx[m] for m in self.internal_nodes]:
            keep.remove(k)
            dkk = Z[k][k]
            for i in keep:
                if _is_zero(Z[i][k]):
                    continue
                factor = _cdiv(Z[i][k], dkk)
                for j in keep:
                    if _is_zero(Z[k][j]):
                        continue
                    prod = _cmul(factor, Z[k][j])
                    Z[i][j] = (Z[i][j][0] - prod[0], Z[i][j][1] - prod[1])
        i1, i3 = idx[self.input_node], idx[self.output_node]
        transmitted = (-Z[i3][i1][0], -Z[i3][i1][1])
        driving = Z[i1][i1]
        return transmitted, driving


def _is_zero(z) -> bool:
    return all(
        (isinstance(x, ca.SX) and x.is_zero()) or (not isinstance(x, ca.SX) and x == 0) for x in z
    )


def _cmul(a, b):
    return (a[0] * b[0] - a[1] * b[1], a[0] * b[1] + a[1] * b[0])


def _cdiv(a, b):
    den = b[0] * b[0] + b[1] * b[1]
    return ((a[0] * b[0] + a[1] * b[1]) / den, (a[1] * b[0] - a[0] * b[1]) / den)
