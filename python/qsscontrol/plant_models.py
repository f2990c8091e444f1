"""Plant models registered from Python, so that a closed-loop scenario can run them.

`register_plant_model(name, make, descriptor)` puts a model into the C++ plant registry: a
scenario with `[plant] model = name` (`Scenario.plant.model`) then builds its plant by
calling `make(variant, parameters)` and reads its names, limits, penalties, quanta, trim,
reference ranges, safe envelope and roles from the descriptor, exactly as for the built-in
NPS AUV II and REMUS 100. The plant may be a `PythonPlant` (every f and Jacobian call crosses
into Python: slow, for prototyping) or any bound C++ plant such as `LinearPlant`.

The descriptor is a `PlantDescription` (the dataclasses below mirror the C++
`PlantDescriptor`), or a dict with the keys `_core.plant_descriptor(...)` returns (so a built-in
model's descriptor can be copied and changed). Registered models live for the process; a name
cannot be registered twice and the built-ins cannot be replaced.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _core

__all__ = [
    "INPUT_MEANINGS",
    "STATE_MEANINGS",
    "EnvelopeRule",
    "InputInfo",
    "PlantDescription",
    "PlantParameter",
    "PlantRoles",
    "ReferenceRange",
    "RigidBody",
    "StateInfo",
    "register_plant_model",
]

# What the conventional names of a marine vehicle's states and inputs mean (the SNAME notation
# of a 6-DOF body, and the usual AUV actuators), for a file's comments and a figure's labels;
# a name not here is shown as it is.
STATE_MEANINGS = {
    "u": "surge", "v": "sway", "w": "heave", "p": "roll rate", "q": "pitch rate", "r": "yaw rate",
    "x": "north", "y": "east", "z": "depth (down)", "phi": "roll", "theta": "pitch", "psi": "yaw",
}
INPUT_MEANINGS = {
    "delta_r": "rudder", "delta_s": "stern planes", "delta_b": "top-bottom bow planes",
    "delta_bs": "starboard bow plane", "delta_bp": "port bow plane", "n": "propeller shaft speed",
}

Trim = Callable[[np.ndarray], Any]
"""trim(x) -> u: the inputs that hold the plant steady at the state x (array of n_inputs)."""


@dataclass(frozen=True)
class StateInfo:
    """A state: its name and unit, its typical magnitude `scale` (the default minimum quantum is
    0.3 dq_rel scale) and whether it is an angle (x and x + 2 pi the same attitude)."""

    name: str
    unit: str = ""
    scale: float = 1.0
    angle: bool = False


@dataclass(frozen=True)
class InputInfo:
    """An input: saturation `lower..upper` (the controller's default limits), `rate_limit`
    (|u_dot| <= rate_limit), the default diagonal entry of the control penalty P, and
    `model_lower..model_upper`, where the model itself clips it (a scenario's limits must lie
    within). Infinite bounds mean "none"."""

    name: str
    unit: str = ""
    lower: float = -math.inf
    upper: float = math.inf
    rate_limit: float = math.inf
    penalty: float = 0.0
    model_lower: float = -math.inf
    model_upper: float = math.inf


@dataclass(frozen=True)
class ReferenceRange:
    """The values a reference of `state` may take, and why (e.g. what the thruster sustains)."""

    state: str
    lower: float
    upper: float
    reason: str = ""


@dataclass(frozen=True)
class EnvelopeRule:
    """One bound of the safe envelope: a run is safe while lower <= state <= upper."""

    state: str
    lower: float = -math.inf
    upper: float = math.inf
    description: str = ""


@dataclass(frozen=True)
class PlantRoles:
    """Which state plays which part for guidance and the speed feed-forward (None: no such state):
    state names for surge, heading, north, east, depth; an input name for thrust."""

    surge: str | None = None
    heading: str | None = None
    north: str | None = None
    east: str | None = None
    depth: str | None = None
    thrust: str | None = None


@dataclass(frozen=True)
class RigidBody:
    """A 6-DOF vehicle's rigid-body data: which of its states are u v w p q r x y z phi theta psi
    (`six_dof_states`, 12 names in that order) and, optionally, its inverse mass matrix (6 rows
    of 6 numbers, rigid body and added mass)."""

    six_dof_states: Sequence[str]
    inverse_mass_matrix: Sequence[Sequence[float]] | None = None


@dataclass(frozen=True)
class PlantDescription:
    """What a plant says about itself (the C++ `PlantDescriptor`), with its optional trim.

    `baseline_gains`: the vehicle's tuned gains per controller kind ({"pid": {"pitch_kp": 0.3,
    ...}}, the names of `_core.controller_gain_table(kind)`), which a kind's gains without a
    default of its own take (a kind without a set here cannot fly the vehicle unless the
    scenario gives them all); `rigid_body`: its 6-DOF layout (RigidBody). Both optional."""

    states: Sequence[StateInfo]
    inputs: Sequence[InputInfo]
    reference_ranges: Sequence[ReferenceRange] = ()
    safe_envelope: Sequence[EnvelopeRule] = ()
    roles: PlantRoles = field(default_factory=PlantRoles)
    trim: Trim | None = None
    baseline_gains: Mapping[str, Mapping[str, float]] | None = None
    rigid_body: RigidBody | Mapping[str, Any] | None = None


@dataclass(frozen=True)
class PlantParameter:
    """A named numeric parameter of the model, given by a scenario's `plant_parameters`."""

    name: str
    default: float = 0.0
    unit: str = ""
    help: str = ""


# The keys of `_core.plant_descriptor(...)` that describe the registry entry, not the plant:
# a copied built-in descriptor carries them and they are set by the registration instead.
_REGISTRY_KEYS = ("model", "description", "variants", "parameters")


def _as_dict(value: Any, what: str) -> dict[str, Any]:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: getattr(value, f.name) for f in dataclasses.fields(value)}
    if isinstance(value, Mapping):
        return dict(value)
    raise TypeError(f"{what} must be a dataclass or a dict, got {type(value).__name__}")


def _descriptor_dict(descriptor: PlantDescription | Mapping[str, Any]) -> tuple[dict[str, Any], Trim | None]:
    """The descriptor as the C++ binding reads it, and its trim."""
    d = _as_dict(descriptor, "descriptor")
    trim = d.pop("trim", None)
    if trim is not None and not callable(trim):
        raise TypeError(f"descriptor.trim must be a callable trim(x) -> u, got {type(trim).__name__}")
    for key in _REGISTRY_KEYS:
        d.pop(key, None)
    for key in ("states", "inputs", "reference_ranges", "safe_envelope"):
        if key in d and isinstance(d[key], Iterable) and not isinstance(d[key], (str, Mapping)):
            d[key] = [_as_dict(entry, f"descriptor.{key}[{i}]") for i, entry in enumerate(d[key])]
    if "roles" in d and d["roles"] is not None:
        d["roles"] = _as_dict(d["roles"], "descriptor.roles")
    # Optional: left out rather than passed as None.
    for key in ("baseline_gains", "rigid_body"):
        if key in d and d[key] is None:
            del d[key]
    if isinstance(d.get("baseline_gains"), Mapping):
        d["baseline_gains"] = {kind: dict(gains) if isinstance(gains, Mapping) else gains
                               for kind, gains in d["baseline_gains"].items()}
    if "rigid_body" in d:
        body = _as_dict(d["rigid_body"], "descriptor.rigid_body")
        if body.get("inverse_mass_matrix") is None:
            body.pop("inverse_mass_matrix", None)
        else:
            body["inverse_mass_matrix"] = [list(row) for row in body["inverse_mass_matrix"]]
        body["six_dof_states"] = list(body.get("six_dof_states", ()))
        d["rigid_body"] = body
    return d, trim


def register_plant_model(
    name: str,
    make: Callable[[str, dict[str, float]], _core.Plant],
    descriptor: PlantDescription | Mapping[str, Any],
    *,
    variants: Sequence[str] = (),
    parameters: Sequence[PlantParameter | Mapping[str, Any]] = (),
    description: str = "",
    trim: Trim | None = None,
) -> None:
    """Registers a plant model that scenarios can choose with `[plant] model = name`.

    `make(variant, parameters)` returns the plant (a `PythonPlant` or a bound C++ plant) for a
    variant (the first of `variants` by default, "" when there are none) and the parameters
    (every one of `parameters`, defaults filled in). `descriptor` describes it; its sizes must
    agree with the plant (checked now, on the default plant, and at every build). `trim`, when
    given, is used instead of the descriptor's (for a dict copied from `plant_descriptor`).

    Raises ValueError for a name already registered (built-ins included), a descriptor that
    disagrees with the plant or misses a key (the message names the key path, e.g.
    `descriptor.inputs[0]: missing key 'name'`), and TypeError for values of the wrong kind.
    """
    if not isinstance(name, str):
        raise TypeError(f"name must be a str, got {type(name).__name__}")
    if not callable(make):
        raise TypeError(f"make must be a callable make(variant, parameters) -> Plant, got {type(make).__name__}")
    d, descriptor_trim = _descriptor_dict(descriptor)
    if trim is None:
        trim = descriptor_trim
    elif not callable(trim):
        raise TypeError(f"trim must be a callable trim(x) -> u, got {type(trim).__name__}")
    parameter_dicts = [_as_dict(p, f"parameters[{i}]") for i, p in enumerate(parameters)]
    _core.register_plant_model(
        name, make, d, trim=trim, variants=list(variants), parameters=parameter_dicts, description=description
    )
