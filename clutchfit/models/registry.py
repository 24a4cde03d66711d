"""The model registry: ``get_model(name, **options)`` and the :class:`Model` object."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..errors import OptionError, unknown
from ..params import Parameter
from . import friction as fr
from .library import FORMULAS, FRICTION_PARAMS, NETWORKS, STATIC, element_parameters
from .network import Network

MODEL_NAMES = tuple(NETWORKS)  # the paper's dynamic models A–E
ALL_MODELS = (*MODEL_NAMES, "static")
TORQUE_AT = ("output", "input")
OPTIONS = ("friction", "inertia", "torque_at", "friction_storage", "friction_law")


@dataclass(frozen=True)
class ModelOptions:
    friction: str = "coulomb"
    inertia: bool = True
    torque_at: str = "output"
    friction_storage: str = "describing"
    friction_law: str = "constant"


class Model:
    r"""A clutch model: a lumped visco-elastic network plus an optional friction element.

    The complex dynamic stiffness seen by the sensor is

    .. math:: \tilde k(\omega, \Theta) = \tilde k_{ve}(\omega)
              + k'_f(\Theta) + i\,k''_f(\Theta, \omega),

    where :math:`\tilde k_{ve}` is the condensed network (transmitted or driving point)
    and the friction terms are the Jenkins describing function
    (:mod:`clutchfit.models.friction`). Parameter values are not part of the model: pass
    them as a dict of SI floats to :meth:`evaluate`.
    """

    def __init__(self, network: Network, options: ModelOptions):
        self.network = network
        self.options = options
        params = element_parameters(network, inertia=options.inertia)
        if options.friction != "none":
            params.append(FRICTION_PARAMS["Tf"])
            if options.friction in ("jenkins", "backlash"):
                params.append(FRICTION_PARAMS["kf"])
            if options.friction == "backlash":
                params.append(FRICTION_PARAMS["gap"])
            if options.friction_law == "centrifugal":
                params.append(FRICTION_PARAMS["muf_m_R"])
            elif options.friction_law == "centrifugal-torque":
                params.append(FRICTION_PARAMS["muf_m_R2"])
        self.parameters: tuple[Parameter, ...] = tuple(params)

    def __eq__(self, other) -> bool:
        return (
            isinstance(other, Model)
            and self.network == other.network
            and self.options == other.options
        )

    def __hash__(self) -> int:
        return hash((self.network, self.options))

    def variant(self, **changes) -> Model:
        """The same network with some options changed."""
        from dataclasses import replace

        return Model(self.network, replace(self.options, **changes))

    # -- description ---------------------------------------------------------------------
    @property
    def name(self) -> str:
        return self.network.name

    @property
    def param_names(self) -> list[str]:
        return [p.name for p in self.parameters]

    @property
    def formula(self) -> str:
        return FORMULAS.get(self.name, "condensed network")

    def defaults(self) -> dict[str, float]:
        return {p.name: p.value for p in self.parameters}

    def parameter(self, name: str) -> Parameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise unknown(f"parameter of model {self.name}", name, self.param_names)

    def __repr__(self) -> str:
        o = self.options
        return (
            f"Model({self.name!r}, friction={o.friction!r}, inertia={o.inertia}, "
            f"torque_at={o.torque_at!r})"
        )

    # -- symbolic ------------------------------------------------------------------------
    @property
    def function(self) -> ca.Function:
        """CasADi function ``(omega, amp, p) -> (kT', kT'', kD', kD'', kf', kf'')``.

        Scalar inputs; call it with row vectors (and a parameter matrix with one column per
        point, or one column for all) to evaluate many points at once. Built once per
        network and options, then cached.
        """
        return _build_function(self.network, self.options)

    @property
    def numpy_function(self):
        """:attr:`function` translated to vectorized numpy (same expression graph)."""
        return _build_numpy(self.network, self.options)

    @property
    def numpy_jacobian(self):
        """Vectorized numpy ``(omega, amp, p) -> (k', k'', dk'/dp, dk''/dp)`` at the sensor."""
        return _build_jacobian(self.network, self.options)

    def symbolic(self, omega, amp, p):
        """``(k', k'', k''_ve, k''_f)`` at the sensor for symbolic or numeric inputs."""
        kt_re, kt_im, kd_re, kd_im, f_re, f_im = self.function(omega, amp, p)
        if self.options.torque_at == "input":
            return kd_re + f_re, kd_im + f_im, kd_im, f_im
        return kt_re + f_re, kt_im + f_im, kt_im, f_im

    # -- numeric -------------------------------------------------------------------------
    def param_vector(self, params: dict[str, float]) -> np.ndarray:
        """Parameter dict -> vector in model order; unknown or missing names fail."""
        extra = set(params) - set(self.param_names)
        if extra:
            raise unknown(f"parameter of model {self.name}", sorted(extra)[0], self.param_names)
        missing = [n for n in self.param_names if n not in params]
        if missing:
            raise OptionError(
                f"model {self.name}: missing parameter(s) {', '.join(missing)}"
                f" (needs {', '.join(self.param_names)})"
            )
        return np.array([float(params[n]) for n in self.param_names])

    def evaluate(self, omega, amp, P) -> dict[str, np.ndarray]:
        """All stiffness parts at angular frequencies ``omega`` and amplitudes ``amp`` (rad).

        ``P`` is a parameter vector (n,) or matrix (n, N). Returns a dict of arrays:
        ``transmitted``, ``driving`` (complex, visco-elastic only), ``friction`` (complex)
        and ``total`` (complex, at the sensor given by ``torque_at``).
        """
        omega = np.atleast_1d(np.asarray(omega, float))
        amp = np.broadcast_to(np.asarray(amp, float), omega.shape)
        P = np.asarray(P, float)
        if P.ndim == 1:
            P = P[:, None]
        out = self.numpy_function(omega[None, :], amp[None, :], P)
        a = [x[0] for x in out]
        transmitted = a[0] + 1j * a[1]
        driving = a[2] + 1j * a[3]
        friction = a[4] + 1j * a[5]
        sensor = driving if self.options.torque_at == "input" else transmitted
        return {
            "transmitted": transmitted,
            "driving": driving,
            "friction": friction,
            "viscoelastic": sensor,
            "total": sensor + friction,
        }


@functools.cache
def _build_function(network: Network, options: ModelOptions) -> ca.Function:
    model_params = element_parameters(network, inertia=options.inertia)
    names = [p.name for p in model_params]
    if options.friction != "none":
        names.append("Tf")
        if options.friction in ("jenkins", "backlash"):
            names.append("kf")
        if options.friction == "backlash":
            names.append("gap")
        if options.friction_law == "centrifugal":
            names.append("muf_m_R")
        elif options.friction_law == "centrifugal-torque":
            names.append("muf_m_R2")
    omega = ca.SX.sym("omega")
    amp = ca.SX.sym("amp")
    p = ca.SX.sym("p", len(names))
    sym = {n: p[i] for i, n in enumerate(names)}
    (t_re, t_im), (d_re, d_im) = network.condensed(omega, sym, amp)
    if options.friction == "none":
        f_re, f_im = ca.SX(0), ca.SX(0)
    else:
        Tf = sym["Tf"]
        if options.friction_law == "centrifugal":
            Tf = fr.slip_torque(Tf, sym["muf_m_R"], amp, omega)
        elif options.friction_law == "centrifugal-torque":
            Tf = fr.slip_torque(Tf, sym["muf_m_R2"], amp, omega)
        storage = options.friction_storage == "describing"
        if options.friction == "backlash":
            f_re, f_im = fr.describing_function_backlash(
                Tf, sym["kf"], sym["gap"], amp, storage=storage, sx=True
            )
        else:
            kf = sym["kf"] if options.friction == "jenkins" else None
            f_re, f_im = fr.describing_function_sx(Tf, kf, amp, storage=storage)
    outs = [ca.SX(x) if not isinstance(x, ca.SX) else x for x in (t_re, t_im, d_re, d_im)]
    return ca.Function(
        f"k_{network.name}",
        [omega, amp, p],
        [*outs, f_re, f_im],
        ["omega", "amp", "p"],
        ["kT_re", "kT_im", "kD_re", "kD_im", "kf_re", "kf_im"],
    )


@functools.cache
def _build_numpy(network: Network, options: ModelOptions):
    from .numeric import numpy_function

    return numpy_function(_build_function(network, options))


@functools.cache
def _build_jacobian(network: Network, options: ModelOptions):
    from .numeric import numpy_function

    f = _build_function(network, options)
    omega, amp = ca.SX.sym("omega"), ca.SX.sym("amp")
    p = ca.SX.sym("p", f.size1_in(2))
    kt_re, kt_im, kd_re, kd_im, f_re, f_im = f(omega, amp, p)
    k_re, k_im = (kd_re, kd_im) if options.torque_at == "input" else (kt_re, kt_im)
    k_re, k_im = k_re + f_re, k_im + f_im
    jac = ca.Function(
        f"dk_{network.name}",
        [omega, amp, p],
        [k_re, k_im, ca.densify(ca.jacobian(k_re, p)).T, ca.densify(ca.jacobian(k_im, p)).T],
    )
    return numpy_function(jac)


_CHOICES = {
    "friction": fr.FRICTION_KINDS,
    "torque_at": TORQUE_AT,
    "friction_storage": fr.FRICTION_STORAGE,
    "friction_law": fr.FRICTION_LAWS,
}


def get_model(name: str, **options) -> Model:
    """A model of the registry.

    Parameters
    ----------
    name : {"A", "B", "C", "D", "E", "static"}
        The paper's model (Table 1), or the static two-stage clutch (§1.5 of the design).
    friction : {"coulomb", "jenkins", "backlash", "none"}, default "coulomb"
        ``backlash``: a Jenkins element behind a gap of half-width ``gap``.
    inertia : bool, default True
        Keep the internal inertias (J2, J4) as parameters; False makes the nodes massless.
    torque_at : {"output", "input"}, default "output"
        Transmitted (node 3, the paper's) or driving-point (node 1) torque.
    friction_storage : {"describing", "neglect"}, default "describing"
        Storage part of the friction element: exact describing function, or the paper's
        neglect.
    friction_law : {"constant", "centrifugal", "centrifugal-torque"}, default "constant"
        Slip torque constant or growing with Θ²ω² (paper §6.1; "centrifugal" is the paper's
        form, "centrifugal-torque" the dimensionally consistent one).
    """
    key = str(name)
    key = key.lower() if key.lower() == "static" else key.upper()
    if key not in NETWORKS and key != "static":
        raise unknown("model", name, ALL_MODELS)
    for opt, value in options.items():
        if opt not in OPTIONS:
            raise unknown("model option", opt, OPTIONS)
        if opt in _CHOICES and value not in _CHOICES[opt]:
            raise unknown(f"value for {opt}", value, _CHOICES[opt])
        if opt == "inertia" and not isinstance(value, bool | np.bool_):
            raise OptionError(f"inertia must be True or False, got {value!r}")
    opts = ModelOptions(**options)
    if opts.friction == "none" and opts.friction_law != "constant":
        raise OptionError("friction_law needs a friction element (friction='coulomb' or 'jenkins')")
    return Model(STATIC if key == "static" else NETWORKS[key], opts)
