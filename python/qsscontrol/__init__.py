"""qsscontrol: QSS2 simulation and objective directed control of nonlinear MIMO plants.

`simulate` runs a plant (`VanDerPol`, `LotkaVolterra`, `LinearPlant`, `NpsAuv`, `PythonPlant`)
with QSS2; `run` runs a closed-loop `Scenario` (`paper_scenario()`, a shipped scenario's name
or a TOML file) and returns a `RunResult`. `PAPER_STATS` holds the paper's own statistics
(section 4.2); `__version__` is the package version.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # what the lazy names below are, for type checkers and editors
    from ._core import (LinearPlant, LotkaVolterra, MemoryBudgetError, ModelDomainError, NpsAuv, Plant, PythonPlant,
                        Remus100, SimulationError, VanDerPol, __version__)
    from .plant_models import (EnvelopeRule, InputInfo, PlantDescription, PlantParameter, PlantRoles,
                               ReferenceRange, RigidBody, StateInfo, register_plant_model)
    from .results.analysis import gamma
    from .results.run_result import RunResult
    from .runner import PAPER_STATS, run
    from .scenario.scenario import (GuidanceSpec, HorizonSpec, InputFault, Objective, PlantSpec, Reallocation,
                                    ReferenceChange, Scenario, Waypoint, paper_scenario)
    from .scenario.schema import ScenarioError
    from .simulation import SimulationResult, simulate
    from .studies.comparison import ComparisonResult, compare
    from .studies.sweep_spec import Distribution, SweepSpec, SweepSpecError
    from .studies.sweeps import load_sweep, sweep

# Everything loads on first use (PEP 562), so that `import qsscontrol` costs about a millisecond
# (the command line's --help and --version, tools that only import it): the C++ module and the
# numpy it needs (100-190 ms on the 2-core machine of the README), the comparison, the sweeps and
# their dependencies (scipy for the MPC, matplotlib for the figures) come in when a name that
# needs them is first looked up.
_LAZY = {
    **{name: "_core" for name in ("LinearPlant", "LotkaVolterra", "MemoryBudgetError", "ModelDomainError", "NpsAuv",
                                   "Plant", "PythonPlant", "Remus100", "SimulationError", "VanDerPol", "__version__")},
    "gamma": "results.analysis",
    "ComparisonResult": "studies.comparison", "compare": "studies.comparison",
    **{name: "plant_models" for name in ("EnvelopeRule", "InputInfo", "PlantDescription", "PlantParameter",
                                          "PlantRoles", "ReferenceRange", "RigidBody", "StateInfo",
                                          "register_plant_model")},
    "RunResult": "results.run_result",
    "PAPER_STATS": "runner", "run": "runner",
    **{name: "scenario.scenario" for name in ("GuidanceSpec", "HorizonSpec", "InputFault", "Objective", "PlantSpec",
                                               "Reallocation", "ReferenceChange", "Scenario", "Waypoint",
                                               "paper_scenario")},
    "ScenarioError": "scenario.schema",
    "SimulationResult": "simulation", "simulate": "simulation",
    "load_sweep": "studies.sweeps", "sweep": "studies.sweeps",
    "Distribution": "studies.sweep_spec", "SweepSpec": "studies.sweep_spec", "SweepSpecError": "studies.sweep_spec",
}


def __getattr__(name: str) -> Any:
    import importlib

    module = _LAZY.get(name)
    if module is None:
        # A submodule not imported yet (`qsscontrol._core`, `qsscontrol.control`): as an eager
        # package would have it once imported.
        import importlib.util

        if not name.startswith("__") and importlib.util.find_spec(f"{__name__}.{name}") is not None:
            return importlib.import_module(f".{name}", __name__)
        raise AttributeError(f"module 'qsscontrol' has no attribute {name!r}")

    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value  # looked up once
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "ComparisonResult",
    "compare",
    "LinearPlant",
    "LotkaVolterra",
    "GuidanceSpec",
    "HorizonSpec",
    "InputFault",
    "MemoryBudgetError",
    "ModelDomainError",
    "NpsAuv",
    "Objective",
    "PAPER_STATS",
    "PlantSpec",
    "Reallocation",
    "Remus100",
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
    "EnvelopeRule",
    "InputInfo",
    "PlantDescription",
    "PlantParameter",
    "PlantRoles",
    "ReferenceRange",
    "RigidBody",
    "StateInfo",
    "register_plant_model",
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
