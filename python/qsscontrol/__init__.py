"""qsscontrol: QSS2 simulation and objective directed control of nonlinear MIMO plants."""

from __future__ import annotations

from ._core import (
    LinearPlant,
    LotkaVolterra,
    ModelDomainError,
    NpsAuv,
    Plant,
    PythonPlant,
    SimulationError,
    VanDerPol,
    __version__,
)
from .scenario import (
    InputFault,
    Objective,
    Reallocation,
    ReferenceChange,
    RunResult,
    Scenario,
    Waypoint,
    gamma,
    paper_scenario,
    run,
)
from .simulation import SimulationResult, simulate

__all__ = [
    "LinearPlant",
    "LotkaVolterra",
    "InputFault",
    "ModelDomainError",
    "NpsAuv",
    "Objective",
    "Reallocation",
    "ReferenceChange",
    "RunResult",
    "Scenario",
    "Waypoint",
    "gamma",
    "paper_scenario",
    "run",
    "Plant",
    "PythonPlant",
    "SimulationError",
    "SimulationResult",
    "VanDerPol",
    "__version__",
    "simulate",
]
