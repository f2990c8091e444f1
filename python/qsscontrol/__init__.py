"""qsscontrol: QSS2 simulation and objective directed control of nonlinear MIMO plants."""

from __future__ import annotations

from ._core import (
    LinearPlant,
    LotkaVolterra,
    ModelDomainError,
    Plant,
    PythonPlant,
    SimulationError,
    VanDerPol,
    __version__,
)
from .simulation import SimulationResult, simulate

__all__ = [
    "LinearPlant",
    "LotkaVolterra",
    "ModelDomainError",
    "Plant",
    "PythonPlant",
    "SimulationError",
    "SimulationResult",
    "VanDerPol",
    "__version__",
    "simulate",
]
