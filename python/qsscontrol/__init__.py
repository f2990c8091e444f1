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
from .analysis import gamma
from .results import RunResult
from .runner import PAPER_STATS, run
from .scenario import (
    InputFault,
    Objective,
    Reallocation,
    ReferenceChange,
    Scenario,
    Waypoint,
    paper_scenario,
)
from .simulation import SimulationResult, simulate
from .sweep import load_sweep, sweep
from .sweep_spec import Distribution, SweepSpec, SweepSpecError
from .validation import ScenarioError

__all__ = [
    "LinearPlant",
    "LotkaVolterra",
    "InputFault",
    "ModelDomainError",
    "NpsAuv",
    "Objective",
    "PAPER_STATS",
    "Reallocation",
    "ReferenceChange",
    "RunResult",
    "Scenario",
    "ScenarioError",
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
    "Distribution",
    "SweepSpec",
    "SweepSpecError",
    "load_sweep",
    "sweep",
]
