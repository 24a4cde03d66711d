"""Vectorized numpy evaluation of a CasADi SX function.

CasADi's virtual machine evaluates a mapped SX function point by point (tens of
nanoseconds per instruction). For the many-point evaluations of the screening and of
spectra, the function's instruction list is translated once into straight-line numpy code,
which runs each instruction over all points at once. The numbers are the same expression
graph evaluated in the same floating-point operations.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

_BIN = {
    "OP_ADD": "({0} + {1})",
    "OP_SUB": "({0} - {1})",
    "OP_MUL": "({0} * {1})",
    "OP_DIV": "({0} / {1})",
    "OP_POW": "np.power({0}, {1})",
    "OP_CONSTPOW": "np.power({0}, {1})",
    "OP_LT": "1.0 * ({0} < {1})",
    "OP_LE": "1.0 * ({0} <= {1})",
    "OP_EQ": "1.0 * ({0} == {1})",
    "OP_NE": "1.0 * ({0} != {1})",
    "OP_AND": "1.0 * np.logical_and({0}, {1})",
    "OP_OR": "1.0 * np.logical_or({0}, {1})",
    "OP_IF_ELSE_ZERO": "np.where({0} != 0, {1}, 0.0)",
    "OP_FMIN": "np.minimum({0}, {1})",
    "OP_FMAX": "np.maximum({0}, {1})",
    "OP_ATAN2": "np.arctan2({0}, {1})",
    "OP_COPYSIGN": "np.copysign({0}, {1})",
    "OP_HYPOT": "np.hypot({0}, {1})",
}
_UN = {
    "OP_NEG": "(-{0})",
    "OP_EXP": "np.exp({0})",
    "OP_LOG": "np.log({0})",
    "OP_SQ": "({0} * {0})",
    "OP_SQRT": "np.sqrt({0})",
    "OP_SIN": "np.sin({0})",
    "OP_COS": "np.cos({0})",
    "OP_TAN": "np.tan({0})",
    "OP_ASIN": "np.arcsin({0})",
    "OP_ACOS": "np.arccos({0})",
    "OP_ATAN": "np.arctan({0})",
    "OP_SINH": "np.sinh({0})",
    "OP_COSH": "np.cosh({0})",
    "OP_TANH": "np.tanh({0})",
    "OP_FABS": "np.abs({0})",
    "OP_SIGN": "np.sign({0})",
    "OP_NOT": "1.0 * np.logical_not({0})",
    "OP_TWICE": "(2.0 * {0})",
    "OP_INV": "(1.0 / {0})",
    "OP_ASSIGN": "{0}",
    "OP_FLOOR": "np.floor({0})",
    "OP_CEIL": "np.ceil({0})",
}
_NAMES = {getattr(ca, k): k for k in dir(ca) if k.startswith("OP_")}


def numpy_function(f: ca.Function):
    """Translate an SX :class:`casadi.Function` into ``g(*inputs) -> list of arrays``.

    Each input is an array whose first axis runs over the input's nonzeros (column
    vectors here) and whose remaining axes broadcast over points. Each output is returned
    as an array of shape (n_nonzeros, ...points).
    """
    if not f.is_a("SXFunction"):
        raise TypeError("numpy_function needs an SX function")
    lines = ["def _g(*inp):"]
    outs = [f.nnz_out(i) for i in range(f.n_out())]
    for i, n in enumerate(outs):
        lines.append(f"    o{i} = [0.0] * {n}")
    for k in range(f.n_instructions()):
        op = _NAMES[f.instruction_id(k)]
        ins, res = f.instruction_input(k), f.instruction_output(k)
        if op == "OP_INPUT":
            lines.append(f"    w{res[0]} = inp[{ins[0]}][{ins[1]}]")
        elif op == "OP_OUTPUT":
            lines.append(f"    o{res[0]}[{res[1]}] = w{ins[0]}")
        elif op == "OP_CONST":
            lines.append(f"    w{res[0]} = {float(f.instruction_constant(k))!r}")
        elif op in _BIN:
            lines.append(f"    w{res[0]} = " + _BIN[op].format(f"w{ins[0]}", f"w{ins[1]}"))
        elif op in _UN:
            lines.append(f"    w{res[0]} = " + _UN[op].format(f"w{ins[0]}"))
        else:  # pragma: no cover - an operation our models do not use
            raise NotImplementedError(f"CasADi operation {op} has no numpy translation")
    lines.append("    return [" + ", ".join(f"o{i}" for i in range(len(outs))) + "]")
    namespace = {"np": np}
    exec(compile("\n".join(lines), f"<numpy:{f.name()}>", "exec"), namespace)  # noqa: S102
    g = namespace["_g"]

    def run(*inputs):
        with np.errstate(all="ignore"):
            raw = g(*[np.asarray(x, float) for x in inputs])
        shape = np.broadcast_shapes(*[np.shape(x)[1:] for x in inputs])
        return [np.stack([np.broadcast_to(v, shape) for v in o]) for o in raw]

    return run
