"""Open-loop QSS simulation of a plant (QSS2, or QSS1 on request): `simulate` and its result."""

from __future__ import annotations

import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _core


@dataclass(frozen=True)
class SimulationResult:
    """What one QSS run produced.

    `x[k]` is the method's exact state trajectory at `t[k]` (the polynomials evaluated, not
    interpolated). `requantizations` counts integrator events over all states.
    `jacobian` is df/dz, z = [x; u], as the function block held it at t_end; column k of
    `jacobian_points` is the operating point z at which its column k was last evaluated.
    """

    t: NDArray[np.float64]
    x: NDArray[np.float64]
    state_names: list[str]
    requantizations: int
    events_per_state: NDArray[np.int64]
    event_counts: dict[str, int]
    f_evaluations: int
    wall_time: float
    jacobian: NDArray[np.float64]
    jacobian_points: NDArray[np.float64]
    quantised_state: NDArray[np.float64]
    event_log: tuple[NDArray[np.float64], NDArray[np.int32], NDArray[np.int32]] | None = field(
        default=None, repr=False
    )

    @property
    def A(self) -> NDArray[np.float64]:
        """df/dx held by the function block at the end of the run."""
        return self.jacobian[:, : len(self.state_names)]

    @property
    def B(self) -> NDArray[np.float64]:
        """df/du held by the function block at the end of the run."""
        return self.jacobian[:, len(self.state_names) :]


def _describe(value: object) -> str:
    if isinstance(value, str):
        return f"the string {value!r}"
    return "None" if value is None else f"a {type(value).__name__}"


def _real(value: object, name: str) -> float:
    """A real number (numpy's included), not a string or a bool: "10" is not a time."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number, got {_describe(value)}")
    return float(value)


def memory_budget_bytes(memory_budget: int | None) -> int:
    """The budget in bytes the core gets: 0 stands for its default (QSSCONTROL_MEMORY_BUDGET,
    else a quarter of the physical memory)."""
    if memory_budget is None:
        return 0
    if isinstance(memory_budget, (bool, np.bool_)) or not isinstance(memory_budget, numbers.Integral):
        raise TypeError(f"memory_budget must be a number of bytes (an integer), got {_describe(memory_budget)}")
    if not 1 <= int(memory_budget) < 2**64:
        raise ValueError(f"memory_budget must be >= 1 byte, got {memory_budget}")
    return int(memory_budget)


def _numbers(n: int) -> str:
    return "1 number" if n == 1 else f"{n} numbers"


def _floats(value: object, name: str, expected: str) -> NDArray[np.float64]:
    """`value` as a float array, or a TypeError naming the argument (not numpy's bare message)."""
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be {expected}, got {_describe(value)}") from None


def _per_state(value: float | ArrayLike, n: int, name: str) -> NDArray[np.float64]:
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a float or {_numbers(n)} (one per state), got {_describe(value)}") from None
    if array.ndim == 0:
        array = np.full(n, float(array))
    if array.shape != (n,):
        raise ValueError(f"{name} must be a float or {n} values (one per state), got shape {array.shape}")
    return array


def simulate(
    plant: _core.Plant,
    x0: ArrayLike,
    t_end: float,
    *,
    dq_rel: float | ArrayLike,
    dq_min: float | ArrayLike,
    u0: ArrayLike | None = None,
    sample_times: Sequence[float] | ArrayLike | None = None,
    jacobian: str = "plant",
    second_derivative: str = "directional",
    log_events: bool = False,
    memory_budget: int | None = None,
    method: str = "qss2",
) -> SimulationResult:
    """Simulate `plant` with QSS2 (or `method`) from `x0` over [0, t_end] with constant inputs `u0`.

    `method` is a registered QSS method (`qsscontrol._core.qss_methods()`): "qss2" (second
    order, the default) or "qss1" (first order: piecewise-constant quantised states, linear
    state trajectories; `second_derivative` does not apply).

    The quantum of state i is max(dq_min[i], dq_rel[i] * |x_i|), taken at each of its
    requantisations. `jacobian="plant"` uses the plant's exact Jacobian when it has one;
    `"numerical"` updates df/dz by forward differences, one column per event (eq. 6).
    `second_derivative="directional"` takes the state trajectories' curvature from the
    Jacobian at the current operating point along the slopes; `"held_jacobian"` from the
    held, column-by-column Jacobian (the paper's literal eq. 6, about 1.5x less accurate).
    Without `sample_times` the state is sampled at t = 0, at every requantisation and at t_end.

    `memory_budget` (bytes; default: the environment variable QSSCONTROL_MEMORY_BUDGET, else a
    quarter of the physical memory) bounds what the run records: more `sample_times` than fit
    are refused before the run, and a record that outgrows it (a sample per requantisation, the
    event log) stops the run with qsscontrol.MemoryBudgetError naming the keys to change.
    """
    if not isinstance(plant, _core.Plant):
        raise TypeError(f"plant must be a qsscontrol plant (VanDerPol, LinearPlant, NpsAuv, PythonPlant, ...), "
                        f"got {_describe(plant)}")
    t_end_value = _real(t_end, "t_end")
    if not (t_end_value > 0 and np.isfinite(t_end_value)):
        raise ValueError(f"t_end must be a finite time > 0, got {t_end_value}")
    budget = memory_budget_bytes(memory_budget)
    n = plant.n_states
    x0_array = _floats(x0, "x0", f"{_numbers(n)} (one per state)")
    if x0_array.shape != (n,):
        raise ValueError(f"x0 must have shape ({n},) for {plant.name}, got {x0_array.shape}")
    if u0 is None:
        u0_array = np.zeros(plant.n_inputs)
    else:
        u0_array = _floats(u0, "u0", f"{_numbers(plant.n_inputs)} (one per input)")
        if u0_array.shape != (plant.n_inputs,):
            raise ValueError(f"u0 must have shape ({plant.n_inputs},) for {plant.name}, got {u0_array.shape}")
    times: NDArray[np.float64] | list[float] = []
    if sample_times is not None:
        times = _floats(sample_times, "sample_times", "a 1-D sequence of times")
        if times.ndim != 1:
            # Flattening a (k, 2) array would silently interleave its columns into one time axis.
            raise ValueError(f"sample_times must be a 1-D sequence of times, got shape {times.shape}")
    raw = _core.simulate(
        plant,
        x0_array,
        t_end_value,
        _per_state(dq_rel, n, "dq_rel"),
        _per_state(dq_min, n, "dq_min"),
        u0_array,
        times,  # type: ignore[arg-type]  # an array of times; the stub says Sequence
        jacobian,
        second_derivative,
        log_events,
        budget,
        method,
    )
    events_per_state = np.asarray(raw["events_per_state"])
    return SimulationResult(
        t=np.asarray(raw["t"]),
        x=np.asarray(raw["x"]),
        state_names=list(plant.state_names),
        requantizations=int(events_per_state.sum()),
        events_per_state=events_per_state,
        event_counts=dict(raw["event_counts"]),
        f_evaluations=int(raw["f_evaluations"]),
        wall_time=float(raw["wall_time"]),
        jacobian=np.asarray(raw["jacobian"]),
        jacobian_points=np.asarray(raw["jacobian_points"]),
        quantised_state=np.asarray(raw["quantised_state"]),
        event_log=raw.get("event_log"),
    )
