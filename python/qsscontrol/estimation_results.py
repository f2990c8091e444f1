"""What a run with a separate truth records besides its samples (RunResult.estimation).

With any of the estimation tables ([truth], [current], [sensors.<name>], [estimator]) the
RunResult's x is the truth; the controller's model (the estimate it runs on), the EKF's sigmas,
the measurements and the innovations are here (cpp/estimation/estimation_config.hpp,
EstimationRecord).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray


@dataclass(eq=False)
class EstimationResult:
    source: str  # "true", "ekf" or "raw"
    x_model: NDArray[np.float64]  # (len(t), n): the controller's model at the samples
    sigma: NDArray[np.float64]  # (len(t), n): sqrt(diag P) of the last update (ekf), else (0, n)
    sensor_names: list[str]
    measurement_times: NDArray[np.float64]  # one row per measured value
    measurement_sensors: NDArray[np.int32]
    measurement_states: NDArray[np.int32]
    measurement_values: NDArray[np.float64]
    innovations: NDArray[np.float64]  # NaN unless ekf
    innovation_variances: NDArray[np.float64]  # diag S
    update_times: NDArray[np.float64]
    nis: NDArray[np.float64]
    nis_dimension: NDArray[np.int32]
    truth_steps: int
    injections: int

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, EstimationResult):
            return NotImplemented
        return all(
            np.array_equal(np.asarray(getattr(self, f.name)), np.asarray(getattr(other, f.name)), equal_nan=True)
            if isinstance(getattr(self, f.name), np.ndarray)
            else getattr(self, f.name) == getattr(other, f.name)
            for f in fields(self)
        )

    __hash__ = None  # type: ignore[assignment]

    def measurements(self, state: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """(times, values) of every measurement of one state (by index)."""
        rows = self.measurement_states == state
        return self.measurement_times[rows], self.measurement_values[rows]


def estimation_result(raw: dict[str, Any] | None) -> EstimationResult | None:
    """The core's record as an EstimationResult; None for a run without a separate truth."""
    if not raw or not raw.get("source"):
        return None
    return EstimationResult(
        source=str(raw["source"]),
        x_model=np.asarray(raw["x_model"]),
        sigma=np.asarray(raw["sigma"]),
        sensor_names=list(raw["sensor_names"]),
        measurement_times=np.asarray(raw["measurement_times"]),
        measurement_sensors=np.asarray(raw["measurement_sensors"]),
        measurement_states=np.asarray(raw["measurement_states"]),
        measurement_values=np.asarray(raw["measurement_values"]),
        innovations=np.asarray(raw["innovations"]),
        innovation_variances=np.asarray(raw["innovation_variances"]),
        update_times=np.asarray(raw["update_times"]),
        nis=np.asarray(raw["nis"]),
        nis_dimension=np.asarray(raw["nis_dimension"]),
        truth_steps=int(raw["truth_steps"]),
        injections=int(raw["injections"]),
    )
