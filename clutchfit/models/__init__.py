"""Symbolic clutch models: networks, friction, the registry."""

from .friction import describing_function, play_operator
from .network import Dashpot, Inertia, Network, Spring
from .registry import MODEL_NAMES, Model, ModelOptions, get_model

__all__ = [
    "MODEL_NAMES",
    "Dashpot",
    "Inertia",
    "Model",
    "ModelOptions",
    "Network",
    "Spring",
    "describing_function",
    "get_model",
    "play_operator",
]
