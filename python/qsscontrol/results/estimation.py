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
    # States requantised by the injections, summed over them; None for a result file written
    # without that count.
    requantised: int | None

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
        requantised=int(raw["requantised"]),
    )


# On disk (RunResult.save): the arrays go into the result's .npz as "estimation.<name>" (with
# the others' checksum, shapes and dtypes), the rest into its .json under "estimation". The
# dtype kind each array must have ("f" float, "i" signed integer).
ARRAYS = {"x_model": "f", "sigma": "f", "measurement_times": "f", "measurement_sensors": "i",
          "measurement_states": "i", "measurement_values": "f", "innovations": "f",
          "innovation_variances": "f", "update_times": "f", "nis": "f", "nis_dimension": "i"}
PREFIX = "estimation."
SOURCES = ("true", "ekf", "raw")
# Arrays with one entry per measured value, and with one per update.
_PER_MEASUREMENT = ("measurement_times", "measurement_sensors", "measurement_states", "measurement_values",
                    "innovations", "innovation_variances")
_PER_UPDATE = ("update_times", "nis", "nis_dimension")


def to_files(e: EstimationResult) -> tuple[dict[str, NDArray[Any]], dict[str, Any]]:
    """The record as (the .npz's arrays by member name, the .json's "estimation" object)."""
    arrays = {PREFIX + name: np.asarray(getattr(e, name)) for name in ARRAYS}
    meta = {"source": e.source, "sensor_names": list(e.sensor_names), "truth_steps": int(e.truth_steps),
            "injections": int(e.injections),
            **({"requantised": int(e.requantised)} if e.requantised is not None else {})}
    return arrays, meta


def _integer(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def from_files(meta: Any, arrays: dict[str, NDArray[Any]], samples: int, n_states: int,
               summary: str, npz: str) -> EstimationResult:
    """The record `to_files` wrote, every field's type and every array's shape checked against the
    result (`samples` sample times, `n_states` states); ValueError naming the file otherwise."""
    if not isinstance(meta, dict):
        raise ValueError(f"{summary}: 'estimation' must be an object, got {type(meta).__name__}")
    for key in ("source", "sensor_names", "truth_steps", "injections"):
        if key not in meta:
            raise ValueError(f"{summary}: estimation: missing {key!r} (is it damaged? `RunResult.save` writes it)")
    if meta["source"] not in SOURCES:
        raise ValueError(f"{summary}: estimation.source must be one of {', '.join(SOURCES)}, got {meta['source']!r}")
    names = meta["sensor_names"]
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise ValueError(f"{summary}: estimation.sensor_names must be an array of strings, got {names!r}")
    for key in ("truth_steps", "injections", "requantised"):
        if key in meta and not _integer(meta[key]):
            raise ValueError(f"{summary}: estimation.{key} must be a non-negative integer, got {meta[key]!r}")
    for name, kind in ARRAYS.items():
        if PREFIX + name not in arrays:
            raise ValueError(f"{npz}: missing array {PREFIX + name!r} (is it damaged? `RunResult.save` writes it)")
        array = arrays[PREFIX + name]
        if array.dtype.kind != kind:
            expected = "floating-point" if kind == "f" else "integer"
            raise ValueError(f"{npz}: array {PREFIX + name!r} has dtype {array.dtype}, expected {expected} numbers")
    a = {name: arrays[PREFIX + name] for name in ARRAYS}
    if a["x_model"].shape != (samples, n_states):
        raise ValueError(f"{npz}: array 'estimation.x_model' has shape {a['x_model'].shape}, expected one row per "
                         f"sample time and one column per state ({(samples, n_states)})")
    if a["sigma"].shape not in ((samples, n_states), (0, n_states)):
        raise ValueError(f"{npz}: array 'estimation.sigma' has shape {a['sigma'].shape}, expected "
                         f"{(samples, n_states)} (source \"ekf\") or {(0, n_states)}")
    for group in (_PER_MEASUREMENT, _PER_UPDATE):
        length = a[group[0]].shape
        for name in group:
            if a[name].ndim != 1 or a[name].shape != length:
                raise ValueError(f"{npz}: array {PREFIX + name!r} has shape {a[name].shape}, expected one entry per "
                                 f"{'measured value' if group is _PER_MEASUREMENT else 'update'} "
                                 f"(as {PREFIX + group[0]!r}: {length})")
    for name, bound in (("measurement_sensors", len(names)), ("measurement_states", n_states)):
        values = a[name]
        if values.size and (values.min() < 0 or values.max() >= bound):
            raise ValueError(f"{npz}: array {PREFIX + name!r} holds an index outside 0..{bound - 1}")
    return EstimationResult(source=meta["source"], sensor_names=list(names), truth_steps=meta["truth_steps"],
                            injections=meta["injections"], requantised=meta.get("requantised"), **a)
