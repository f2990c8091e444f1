"""Names, units and physical ranges of the NPS AUV II, as scenario files and results use them."""

from __future__ import annotations

import math

from . import _core

STATE_NAMES: list[str] = ["u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi"]
INPUT_NAMES: list[str] = ["delta_r", "delta_s", "delta_b", "delta_bs", "delta_bp", "n"]
STATE_UNITS: list[str] = list(_core.NpsAuv().state_units)
INPUT_UNITS: list[str] = list(_core.NpsAuv().input_units)
STATE_INDEX = {name: i for i, name in enumerate(STATE_NAMES)}
INPUT_INDEX = {name: i for i, name in enumerate(INPUT_NAMES)}

STATE_MEANINGS = {
    "u": "surge", "v": "sway", "w": "heave", "p": "roll rate", "q": "pitch rate", "r": "yaw rate",
    "x": "north", "y": "east", "z": "depth (down)", "phi": "roll", "theta": "pitch", "psi": "yaw",
}
INPUT_MEANINGS = {
    "delta_r": "rudder", "delta_s": "stern planes", "delta_b": "top-bottom bow planes",
    "delta_bs": "starboard bow plane", "delta_bp": "port bow plane", "n": "propeller shaft speed",
}

# The clip the model applies inside f: controller limits beyond it would command nothing.
SATURATION_LOWER = [float(v) for v in _core.NpsAuv().saturation_lower]
SATURATION_UPPER = [float(v) for v in _core.NpsAuv().saturation_upper]

# The fastest surge speed the propeller can hold: straight level trim at 1500 rpm.
MAX_SPEED = _core.NpsAuv.SHAFT_SPEED_LIMIT / _core.NpsAuv.TRIM_RPM_PER_SPEED

# The thrust model is singular at u = 0; below this the vehicle is not "flying".
MIN_SURGE_SPEED = 1e-3

# References a quadratic objective may ask for, (low, high, why), by state. Others are free;
# the angles phi and psi are normalised to (-pi, pi] by the run (theta is limited: singular).
REFERENCE_RANGES: dict[str, tuple[float, float, str]] = {
    "u": (0.0, MAX_SPEED, f"a surge speed in (0, {MAX_SPEED:.3f}] m/s (1500 rpm sustains {MAX_SPEED:.3f} m/s)"),
    "z": (0.0, math.inf, "a depth >= 0 m (z points down; z < 0 is above the surface)"),
    "theta": (-math.pi / 2, math.pi / 2, "a pitch angle with |theta| < pi/2 rad (the Euler angles are singular there)"),
}


def reference_problem(state: str, value: float) -> str | None:
    """Why `value` is no reference for `state`, or None when it is one."""
    if not math.isfinite(value):
        return f"the reference must be finite, got {value}"
    if state not in REFERENCE_RANGES:
        return None
    low, high, expected = REFERENCE_RANGES[state]
    open_low = state in ("u", "theta")  # u = 0 and theta = -pi/2 are singular
    open_high = state == "theta"
    too_low = value <= low if open_low else value < low
    too_high = value >= high if open_high else value > high
    if too_low or too_high:
        return f"{value} is outside the model's range: expected {expected}"
    return None
