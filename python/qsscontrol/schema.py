"""The layout of a scenario file: which TOML key holds which `Scenario` field.

One table here serves the reader, the writer (its comments), the validator (the key it names
in an error) and the README, so the four cannot drift apart.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Scalar:
    """A single value: `key` in `[section]` (top level when section is None) is `Scenario.attr`."""

    section: str | None
    key: str
    attr: str
    kind: type
    unit: str
    help: str

    @property
    def path(self) -> str:
        return self.key if self.section is None else f"{self.section}.{self.key}"


SCALARS: list[Scalar] = [
    Scalar(None, "t_end", "t_end", float, "s", "length of the run"),
    Scalar(None, "sample_period", "sample_period", float, "s", "the results are sampled this often (exact QSS2 polynomials)"),
    Scalar(None, "profile", "profile", bool, "", "time the QSS2 / control / executor split (costs a little)"),
    Scalar("plant", "variant", "plant_variant", str, "", '"toolbox" (npsauv.m as it is) or "corrected_crossflow"'),
    Scalar("quantum", "dq_rel", "dq_rel", float, "-", "relative quantum: dQ_i = max(dq_min_i, dq_rel |x_i|); >= 0"),
    Scalar("horizon", "policy", "horizon_policy", str, "",
           '"adaptive" (per actuator, from the local model), "literal" (time to the next event), '
           '"fixed" (length) or "at_least" (the larger)'),
    Scalar("horizon", "length", "horizon_length", float, "s", "T of fixed and at_least; the shortest adaptive horizon"),
    Scalar("horizon", "max_length", "horizon_max_length", float, "s", "cap of the adaptive, literal and at_least horizons"),
    Scalar("controller", "series_terms", "series_terms", int, "-",
           "0: Gamma exact; N: the paper's series truncated at N terms (for comparison; not with adaptive)"),
    Scalar("controller", "boundary_layer", "boundary_layer", float, "-",
           "slope u_dot_i = -c_i / (b tau_i^2 P_ii) within its bounds; 0: the paper's bang-bang (eq. 17)"),
    Scalar("controller", "gradient", "gradient", str, "",
           '"predicted" (E where the free response is after tau) or "current" (at x_bar, eq. 10)'),
    Scalar("controller", "envelope_guard", "envelope_guard", bool, "",
           "an input turns back toward the plant's safe envelope when the prediction leaves it"),
    Scalar("guidance", "acceptance_radius", "acceptance_radius", float, "m", "switching circle (3-D): the next leg begins inside it, or once past the waypoint"),
    Scalar("guidance", "lookahead", "lookahead", float, "m", "ALOS look-ahead distance Delta along the leg"),
    Scalar("guidance", "period", "guidance_period", float, "s", "the references are updated this often"),
    Scalar("guidance", "crab_gain", "crab_gain", float, "1/(m s)",
           "ALOS adaptation gain of the crab-angle estimate; 0 is plain line of sight"),
    Scalar("envelope", "on_violation", "envelope_on_violation", str, "",
           '"warn" (record; the command line warns), "stop" (error at the first violation) or "ignore"'),
]
SCALAR_BY_ATTR = {s.attr: s for s in SCALARS}

# Per state, in [states]: name = { initial = ..., dq_min = ... }.
STATE_KEYS: dict[str, tuple[str, str]] = {
    "initial": ("x0", "initial value x0"),
    "dq_min": ("dq_min", "minimum quantum, > 0"),
}
# Per input, in [inputs]: name = { initial = ..., lower = ..., ... }.
INPUT_KEYS: dict[str, tuple[str, str]] = {
    "initial": ("u0", "initial value u0"),
    "lower": ("lower", "lower limit the controller keeps"),
    "upper": ("upper", "upper limit"),
    "rate_limit": ("rate_limit", "|du/dt| <= rate_limit, > 0, per second"),
    "u_f": ("u_f", "preset level u_f the penalty pulls towards"),
    "P": ("P", "diagonal entry of the penalty matrix P"),
}

# [controller] P = [[...]] holds a full P; it is written only when P is not diagonal.
FULL_P_PATH = "controller.P"


@dataclass(frozen=True)
class ItemKey:
    kind: str  # "float", "str", "str_list", "float_list"
    required: bool
    help: str


# Arrays of tables ([[objectives]], ...). A file that has one replaces the preset's list.
LISTS: dict[str, dict[str, ItemKey]] = {
    "objectives": {
        "name": ItemKey("str", True, "unique name"),
        "states": ItemKey("str_list", True, "the states of the terms w (x - r)^2"),
        "weights": ItemKey("float_list", False, "w per term, > 0 (default 1)"),
        "references": ItemKey("float_list", False, "r per term (default: the state's initial value)"),
        "actuators": ItemKey("str_list", True, "the inputs that serve this objective; sets are disjoint"),
    },
    "reference_changes": {
        "time": ItemKey("float", True, "when [s]"),
        "objective": ItemKey("str", True, "whose term"),
        "state": ItemKey("str", True, "which term"),
        "value": ItemKey("float", True, "the new reference"),
    },
    "faults": {
        "time": ItemKey("float", True, "when [s]"),
        "input": ItemKey("str", True, "the input that sticks"),
        "value": ItemKey("float", False, "where it sticks (default 0)"),
    },
    "reallocations": {
        "time": ItemKey("float", True, "when [s]"),
        "objective": ItemKey("str", True, "which objective"),
        "actuators": ItemKey("str_list", True, "its new actuator set"),
    },
    "waypoints": {
        "x": ItemKey("float", True, "north [m]"),
        "y": ItemKey("float", True, "east [m]"),
        "z": ItemKey("float", True, "depth [m], >= 0"),
        "speed": ItemKey("float", False, "u_r on the leg towards it [m/s] (default: the u reference of the objectives)"),
    },
}

SECTIONS = sorted({s.section for s in SCALARS if s.section is not None} | {"states", "inputs"})
TOP_LEVEL_KEYS = [s.key for s in SCALARS if s.section is None] + SECTIONS + list(LISTS)
