"""qsscontrol: QSS2 simulation and objective directed control of nonlinear MIMO plants.

`simulate` runs a plant (`VanDerPol`, `LotkaVolterra`, `LinearPlant`, `NpsAuv`, `PythonPlant`)
with QSS2; `run` runs a closed-loop `Scenario` (`paper_scenario()`, a shipped scenario's name
or a TOML file) and returns a `RunResult`. `PAPER_STATS` holds the paper's own statistics
(section 4.2); `__version__` is the package version.
"""

from __future__ import annotations

import sys
import types
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # what the lazy names below are, for type checkers and editors
    from ._core import (LinearPlant, LotkaVolterra, MemoryBudgetError, ModelDomainError, NpsAuv, Plant, PythonPlant,
                        Remus100, SimulationError, VanDerPol, __version__)
    from .analysis import gamma
    from .compare import ComparisonResult, compare
    from .plant_models import (EnvelopeRule, InputInfo, PlantDescription, PlantParameter, PlantRoles,
                               ReferenceRange, StateInfo, register_plant_model)
    from .results import RunResult
    from .runner import PAPER_STATS, run
    from .scenario import (GuidanceSpec, HorizonSpec, InputFault, Objective, PlantSpec, Reallocation,
                           ReferenceChange, Scenario, Waypoint, paper_scenario)
    from .schema import ScenarioError
    from .simulation import SimulationResult, simulate
    from .sweep import load_sweep, sweep
    from .sweep_spec import Distribution, SweepSpec, SweepSpecError

# Everything loads on first use (PEP 562), so that `import qsscontrol` costs about a millisecond
# (the command line's --help and --version, tools that only import it): the C++ module and the
# numpy it needs (100-190 ms on the 2-core machine of the README), the comparison, the sweeps and
# their dependencies (scipy for the MPC, matplotlib for the figures) come in when a name that
# needs them is first looked up.
_LAZY = {
    **{name: "_core" for name in ("LinearPlant", "LotkaVolterra", "MemoryBudgetError", "ModelDomainError", "NpsAuv",
                                   "Plant", "PythonPlant", "Remus100", "SimulationError", "VanDerPol", "__version__")},
    "gamma": "analysis",
    "ComparisonResult": "compare", "compare": "compare",
    **{name: "plant_models" for name in ("EnvelopeRule", "InputInfo", "PlantDescription", "PlantParameter",
                                          "PlantRoles", "ReferenceRange", "StateInfo", "register_plant_model")},
    "RunResult": "results",
    "PAPER_STATS": "runner", "run": "runner",
    **{name: "scenario" for name in ("GuidanceSpec", "HorizonSpec", "InputFault", "Objective", "PlantSpec",
                                      "Reallocation", "ReferenceChange", "Scenario", "Waypoint", "paper_scenario")},
    "ScenarioError": "schema",
    "SimulationResult": "simulation", "simulate": "simulation",
    "load_sweep": "sweep", "sweep": "sweep",
    "Distribution": "sweep_spec", "SweepSpec": "sweep_spec", "SweepSpecError": "sweep_spec",
}


def __getattr__(name: str) -> Any:
    import importlib

    module = _LAZY.get(name)
    if module is None:
        # A submodule not imported yet (`qsscontrol._core`, `qsscontrol.mpc`): as an eager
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


class _Package(types.ModuleType):
    """The package module: `compare` and `sweep` name both a submodule and its function. On a
    submodule's first import the import system sets the package's attribute to the module;
    here the function wins, as it did when __init__ imported them eagerly."""

    def __setattr__(self, name: str, value: Any) -> None:
        if name in ("compare", "sweep") and isinstance(value, types.ModuleType) and hasattr(value, name):
            value = getattr(value, name)
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package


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
