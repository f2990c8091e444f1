"""The result of a closed-loop run: labelled arrays, statistics, the scenario; pandas, xarray, files.

On disk a result is two open files side by side: `NAME.npz` (the numeric arrays, numpy's zip
of .npy files, loaded without pickle) and `NAME.json` (names, units, statistics, the waypoint
log, the scenario as TOML text, and the shape, dtype and SHA-256 of what the .npz holds). Both
round-trip exactly, the estimation record of a run with a separate truth included (its arrays
as "estimation.<name>" in the .npz, its names and counts under "estimation" in the .json). `save` writes each file to a temporary in the same folder and renames it
into place (the .npz first, the .json last), so an interrupted save leaves either the previous
pair or a pair that `load` refuses, never a half-written file read as a result.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import os
import secrets
import zipfile
import zlib
from collections.abc import Iterator
from dataclasses import dataclass, fields
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any, cast

import numpy as np
from numpy.typing import NDArray

from .._core import __version__
from ..scenario.scenario import Scenario
from ..scenario.validation import plant_description
from . import estimation as estimation_results
from .estimation import EstimationResult

if TYPE_CHECKING:
    import pandas

    from .outcome import RunOutcome
    import xarray

FORMAT = "qsscontrol-result"
FORMAT_VERSION = 2  # 2: checksums, shapes and dtypes in the JSON; atomic saves
# The arrays of a result and the dtype kind each must have ("f" float, "i" signed integer).
_ARRAYS = {"t": "f", "x": "f", "u": "f", "u_dot": "f", "horizon": "f", "control_counts": "i",
           "objective_values": "f", "references": "f", "waypoint_index": "i"}
# The statistics `run` writes; the analysis and the figures read them.
STATS_KEYS = ("control_calculations", "events", "integrator_events", "input_events", "f_evaluations",
              "mean_update_rate_hz", "wall_time_s", "real_time_factor", "qss2", "control", "executor")
# JSON nested deeper than this is no result (a result's JSON is three levels deep).
_MOST_JSON_DEPTH = 20


@dataclass(eq=False)
class RunResult:
    """A closed-loop run sampled every `scenario.sample_period` (the integrator's exact polynomials).

    x (len(t), n) states and u / u_dot (len(t), m) inputs and their slopes, in the plant's order
    (`state_names`, `input_names`; n = 12 and m = 6 for the NPS AUV II, m = 3 for REMUS 100),
    horizon the tau of the last control calculation before each sample, objective_values
    (len(t), objectives), references (len(t), terms) labelled "objective.state", waypoint_index
    the active waypoint (-1 without guidance; len(waypoints) once all are reached). Units are the
    plant descriptor's (`state_unit`, `input_unit`): angles in rad.

    `a == b` is True when every array (shape, dtype and values; NaN equal to NaN only where
    both have one) and every other field is exactly equal.
    """

    t: NDArray[np.float64]
    x: NDArray[np.float64]
    u: NDArray[np.float64]
    u_dot: NDArray[np.float64]
    horizon: NDArray[np.float64]
    control_counts: NDArray[np.int64]  # control calculations done by each sample time
    objective_values: NDArray[np.float64]
    references: NDArray[np.float64]
    reference_labels: list[str]
    waypoint_index: NDArray[np.int32]
    waypoint_reached_times: list[float]
    waypoint_reached_distances: list[float]
    state_names: list[str]
    input_names: list[str]
    stats: dict[str, Any]
    scenario: Scenario
    # A run with a separate truth (the estimation tables): the model, sigmas, measurements and
    # innovations (estimation.py); None otherwise. x above is then the truth.
    estimation: EstimationResult | None = None

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, RunResult):
            return NotImplemented
        return all(_exactly_equal(getattr(self, f.name), getattr(other, f.name)) for f in fields(self))

    __hash__ = None  # type: ignore[assignment]  # mutable, compared by value

    def state(self, name: str) -> NDArray[np.float64]:
        """The samples of one state, e.g. state("z") (ValueError for an unknown name)."""
        return self.x[:, self.state_names.index(name)]

    def input(self, name: str) -> NDArray[np.float64]:
        """The samples of one input, e.g. input("delta_s")."""
        return self.u[:, self.input_names.index(name)]

    def reference(self, label: str) -> NDArray[np.float64]:
        """The reference of an objective term over time, e.g. reference("depth.z")."""
        return self.references[:, self.reference_labels.index(label)]

    def objective_value(self, name: str) -> NDArray[np.float64]:
        """The value v(x(t)) of one objective, e.g. objective_value("depth")."""
        return self.objective_values[:, self.objective_names.index(name)]

    @property
    def objective_names(self) -> list[str]:
        """The objectives' names, in the order of the columns of objective_values."""
        return [o.name for o in self.scenario.objectives]

    def state_unit(self, name: str) -> str:
        """The unit of a state ("m/s", "rad", ...), as the plant's descriptor gives it."""
        return _plant_units(self.scenario)[0][self.state_names.index(name)]

    def input_unit(self, name: str) -> str:
        """The unit of an input ("rad", "rpm")."""
        return _plant_units(self.scenario)[1][self.input_names.index(name)]

    # -- tables --

    def _series(self) -> Iterator[tuple[str, NDArray[Any], str]]:
        for i, name in enumerate(self.state_names):
            yield name, self.x[:, i], self.state_unit(name)
        for i, name in enumerate(self.input_names):
            yield name, self.u[:, i], self.input_unit(name)
        for i, name in enumerate(self.input_names):
            yield f"{name}_dot", self.u_dot[:, i], f"{self.input_unit(name)}/s"
        for j, label in enumerate(self.reference_labels):
            yield f"{label} reference", self.references[:, j], self.state_unit(label.rsplit(".", 1)[1])
        for k, name in enumerate(self.objective_names):
            yield f"{name} objective", self.objective_values[:, k], "-"
        yield "tau", self.horizon, "s"
        yield "waypoint", self.waypoint_index, "-"

    def columns(self) -> dict[str, NDArray[Any]]:
        """Every sampled quantity by its plain name ("z", "n_dot", "depth.z reference", "tau"),
        in to_pandas order; `units()` gives their units."""
        return {name: values for name, values, _ in self._series()}

    def units(self) -> dict[str, str]:
        """The unit of the time "t" and of every column ("-" for none): {"t": "s", "z": "m", ...}."""
        return {"t": "s", **{name: unit for name, _, unit in self._series()}}

    def to_pandas(self) -> pandas.DataFrame:
        """A DataFrame indexed by time "t" [s], one column per quantity under its plain name.

        The units are in `frame.attrs["units"]` (column -> unit, "t" for the index), the
        statistics in `frame.attrs["stats"]`.
        """
        import pandas

        frame = pandas.DataFrame(self.columns(), index=pandas.Index(self.t, name="t"))
        frame.attrs["units"] = self.units()
        frame.attrs["stats"] = dict(self.stats)
        return frame

    def to_xarray(self) -> xarray.Dataset:
        """An xarray Dataset over the coordinate "t" [s], one variable per to_pandas column.

        Each variable and "t" has a "units" attribute. The dataset's attributes hold the
        scenario as TOML text ("scenario", readable with Scenario.from_toml_string), every
        statistic under its own name ("control_calculations", ...; one that is a list or a
        table as JSON text) and "qsscontrol" (the version): plain strings and numbers, as
        netCDF files allow. Needs xarray
        (`pip install qsscontrol[xarray]`).
        """
        try:
            import xarray
        except ImportError as error:
            raise ImportError("RunResult.to_xarray needs xarray: pip install qsscontrol[xarray] "
                              "(or pip install xarray)") from error
        variables = {name: ("t", values, {"units": unit}) for name, values, unit in self._series()}
        attrs: dict[str, Any] = {"scenario": self.scenario.to_toml_string(), "qsscontrol": __version__}
        for key, value in self.stats.items():  # a statistic that is no number or string as JSON text
            attrs[key] = value if isinstance(value, (int, float, str)) and not isinstance(value, bool) else json.dumps(value)
        return xarray.Dataset(variables, coords={"t": ("t", self.t, {"units": "s"})}, attrs=attrs)

    # -- files --

    def save(self, path: str | Path) -> tuple[Path, Path]:
        """Writes PATH.npz and PATH.json (a suffix on `path` is replaced); returns both paths.

        A folder as `path` means FOLDER/result. Each file goes to a temporary in the target
        folder first and is renamed into place, the .npz before the .json: an interrupted
        save leaves the previous result, or a new .npz whose checksum the old .json does not
        match (and `load` refuses that pair).
        """
        npz, summary = result_paths(path)
        npz.parent.mkdir(parents=True, exist_ok=True)
        arrays = {name: np.asarray(getattr(self, name)) for name in _ARRAYS}
        if self.estimation is not None:  # its arrays beside the others, under "estimation.<name>"
            arrays.update(estimation_results.to_files(self.estimation)[0])
        with _temporary(npz) as (file, npz_temp):
            np.savez_compressed(file, **arrays)  # type: ignore[arg-type]  # numpy's stub reads ** as allow_pickle
            file.flush()
            os.fsync(file.fileno())
            meta = self.summary(arrays_file=npz.name)
            meta["arrays_sha256"] = _sha256(npz_temp)
            meta["array_shapes"] = {name: list(a.shape) for name, a in arrays.items()}
            meta["array_dtypes"] = {name: a.dtype.str for name, a in arrays.items()}
            meta["scenario_sha256"] = hashlib.sha256(meta["scenario_toml"].encode("utf-8")).hexdigest()
            text = json.dumps(meta, indent=2) + "\n"
            with _temporary(summary) as (json_file, summary_temp):
                json_file.write(text.encode("utf-8"))
                json_file.flush()
                os.fsync(json_file.fileno())
                os.replace(npz_temp, npz)
                os.replace(summary_temp, summary)
        _sync_folder(npz.parent)
        return npz, summary

    def outcome(self) -> RunOutcome:
        """Whether each objective settled (its terms within their bands over the last
        `scenario.outcome.hold` seconds), with settling time, overshoot and final error per term,
        and whether the safe envelope was kept (results.outcome)."""
        from .outcome import run_outcome

        return run_outcome(self)

    def summary(self, arrays_file: str | None = None) -> dict[str, Any]:
        """Everything but the sampled arrays, as plain JSON-ready values."""
        return {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "qsscontrol": __version__,
            "arrays": arrays_file,
            "samples": int(len(self.t)),
            "state_names": list(self.state_names),
            "state_units": [self.state_unit(name) for name in self.state_names],
            "input_names": list(self.input_names),
            "input_units": [self.input_unit(name) for name in self.input_names],
            "reference_labels": list(self.reference_labels),
            "objective_names": self.objective_names,
            "waypoint_reached_times": [float(v) for v in self.waypoint_reached_times],
            "waypoint_reached_distances": [float(v) for v in self.waypoint_reached_distances],
            "stats": dict(self.stats),
            "scenario_toml": self.scenario.to_toml_string(),
            # A run with a separate truth: the record's names and counts (its arrays are the .npz's).
            **({"estimation": estimation_results.to_files(self.estimation)[1]} if self.estimation is not None else {}),
        }

    @classmethod
    def load(cls, path: str | Path) -> RunResult:
        """Reads what `save` wrote; `path` may name the .npz, the .json, or neither suffix.

        Everything is checked before a result is made: the .npz against the checksum, shapes
        and dtypes the .json records (a pair from two different saves is refused), every
        field's type, every array's shape against the names and the scenario. A file that is
        not what `save` writes raises ValueError naming the file and what is wrong with it.
        """
        npz, summary_path = result_paths(path)
        meta = _read_summary(summary_path)
        _check_checksum(npz, summary_path, meta)
        arrays = _read_arrays(npz)
        _check_arrays(npz, summary_path, meta, arrays)
        try:
            scenario = Scenario.from_toml_string(meta["scenario_toml"], f"{summary_path} (scenario_toml)")
        except RecursionError:  # tomllib recurses into nested arrays
            raise ValueError(f"{summary_path}: 'scenario_toml' is nested too deeply to read") from None
        _check_against_scenario(summary_path, meta, scenario)
        estimation = None
        if "estimation" in meta:
            estimation = estimation_results.from_files(meta["estimation"], _read_estimation_arrays(npz, summary_path, meta),
                                                       len(arrays["t"]), len(meta["state_names"]),
                                                       str(summary_path), str(npz))
        return cls(
            **cast("dict[str, Any]", arrays),
            reference_labels=list(meta["reference_labels"]),
            waypoint_reached_times=[float(v) for v in meta["waypoint_reached_times"]],
            waypoint_reached_distances=[float(v) for v in meta["waypoint_reached_distances"]],
            state_names=list(meta["state_names"]),
            input_names=list(meta["input_names"]),
            stats=dict(meta["stats"]),
            scenario=scenario,
            estimation=estimation,
        )


def _plant_names(scenario: Scenario) -> tuple[list[str], list[str], list[str], list[str]]:
    """State names, input names, state units and input units of the scenario's plant."""
    described = plant_description(scenario.plant_config())
    return ([x["name"] for x in described["states"]], [u["name"] for u in described["inputs"]],
            [x["unit"] for x in described["states"]], [u["unit"] for u in described["inputs"]])


def _plant_units(scenario: Scenario) -> tuple[list[str], list[str]]:
    _, _, state_units, input_units = _plant_names(scenario)
    return state_units, input_units


def _exactly_equal(a: Any, b: Any) -> bool:
    """Exact equality, arrays included: same shape and dtype, equal values, NaN where both have NaN."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        if not (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)) or a.shape != b.shape or a.dtype != b.dtype:
            return False
        return bool(np.array_equal(a, b, equal_nan=a.dtype.kind in "fc"))
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(_exactly_equal(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(_exactly_equal(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and bool(a == b)


# ------------------------------------------------------------------------------ writing


@contextlib.contextmanager
def _temporary(target: Path) -> Iterator[tuple[IO[bytes], Path]]:
    """A new file beside `target` (same folder, so os.replace is a rename); removed unless renamed."""
    # Not mkstemp: its file is private (0600) and the result would keep that mode after the
    # rename. Created like open() does (0666 less the umask), exclusive, with a unique name.
    temp = target.with_name(f".{target.name}.{secrets.token_hex(8)}.tmp")
    handle = os.open(temp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0), 0o666)
    try:
        with os.fdopen(handle, "wb") as file:
            yield file, temp
    finally:
        temp.unlink(missing_ok=True)  # gone already once renamed into place


def _sync_folder(folder: Path) -> None:
    """Makes the renames durable where the system allows it (POSIX); elsewhere a no-op."""
    try:
        descriptor = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(descriptor)
    except OSError:
        pass
    finally:
        os.close(descriptor)


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with path.open("rb") as file:
        for block in iter(lambda: file.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


# ------------------------------------------------------------------------------ reading

_JSON_TYPE_NAMES = {str: "a string", list: "an array", dict: "an object", int: "an integer", float: "a number"}


def _json_kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    for kind, name in _JSON_TYPE_NAMES.items():
        if isinstance(value, kind):
            return name
    return type(value).__name__


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _depth(value: Any, limit: int) -> int:
    """How deeply `value` nests (iteratively, so no recursion limit); stops counting past `limit`."""
    deepest, pending = 0, [(value, 1)]
    while pending:
        item, level = pending.pop()
        if isinstance(item, (list, dict)):
            deepest = max(deepest, level)
            if deepest > limit:
                return deepest
            pending.extend((child, level + 1) for child in (item.values() if isinstance(item, dict) else item))
    return deepest


def _read_summary(path: Path) -> dict[str, Any]:
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a qsscontrol result (not UTF-8 text)") from None
    try:
        meta = json.loads(text)
    except json.JSONDecodeError as error:
        raise ValueError(f"{path}: not a qsscontrol result (not JSON: {error})") from None
    except RecursionError:
        raise ValueError(f"{path}: not a qsscontrol result (JSON nested too deeply to read)") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        found = meta.get("format") if isinstance(meta, dict) else None
        raise ValueError(f"{path}: not a qsscontrol result (format {found!r})")
    if _depth(meta, _MOST_JSON_DEPTH) > _MOST_JSON_DEPTH:
        raise ValueError(f"{path}: not a qsscontrol result (JSON nested deeper than {_MOST_JSON_DEPTH} levels)")
    version = meta.get("format_version", 0)
    if isinstance(version, bool) or not isinstance(version, int):
        raise ValueError(f"{path}: 'format_version' must be an integer, got {version!r}")
    if version > FORMAT_VERSION:
        raise ValueError(f"{path}: written by a newer qsscontrol (format {version})")
    if version < FORMAT_VERSION:
        raise ValueError(f"{path}: written by an older qsscontrol (format {version}, without checksums); "
                         f"run its scenario again")
    for key, kind in _SUMMARY_KEYS.items():
        if key not in meta:
            raise ValueError(f"{path}: missing key {key!r} (is it damaged? `RunResult.save` writes it)")
        if not isinstance(meta[key], kind):
            raise ValueError(f"{path}: {key!r} must be {_JSON_TYPE_NAMES[kind]}, got {_json_kind(meta[key])}")
    if isinstance(meta["samples"], bool):
        raise ValueError(f"{path}: 'samples' must be an integer, got a boolean")
    for key in ("state_names", "input_names", "reference_labels", "state_units", "input_units", "objective_names"):
        for i, item in enumerate(meta[key]):
            if not isinstance(item, str):
                raise ValueError(f"{path}: {key}[{i}] must be a string, got {_json_kind(item)}")
    for key in ("waypoint_reached_times", "waypoint_reached_distances"):
        for i, item in enumerate(meta[key]):
            if not _is_number(item):
                raise ValueError(f"{path}: {key}[{i}] must be a number, got {_json_kind(item)}")
    if len(meta["waypoint_reached_times"]) != len(meta["waypoint_reached_distances"]):
        raise ValueError(f"{path}: 'waypoint_reached_times' has {len(meta['waypoint_reached_times'])} entries, "
                         f"'waypoint_reached_distances' {len(meta['waypoint_reached_distances'])}")
    for key in STATS_KEYS:
        if key not in meta["stats"]:
            raise ValueError(f"{path}: stats: missing {key!r} (is it damaged? `RunResult.save` writes it)")
    for key in STATS_KEYS:  # the counts and times; other entries (lists of records) are kept as they are
        if not _is_number(meta["stats"][key]):
            raise ValueError(f"{path}: stats.{key} must be a number, got {_json_kind(meta['stats'][key])}")
    for key in ("array_shapes", "array_dtypes"):
        missing = [name for name in _ARRAYS if name not in meta[key]]
        if missing:
            raise ValueError(f"{path}: {key}: missing {missing[0]!r}")
    for name in _ARRAYS:
        shape, dtype = meta["array_shapes"][name], meta["array_dtypes"][name]
        if not isinstance(shape, list) or not all(isinstance(n, int) and not isinstance(n, bool) and n >= 0
                                                  for n in shape):
            raise ValueError(f"{path}: array_shapes.{name} must be an array of sizes, got {shape!r}")
        if not isinstance(dtype, str):
            raise ValueError(f"{path}: array_dtypes.{name} must be a string, got {_json_kind(dtype)}")
    digest = hashlib.sha256(meta["scenario_toml"].encode("utf-8")).hexdigest()
    if digest != meta["scenario_sha256"]:
        raise ValueError(f"{path}: 'scenario_toml' does not match its checksum (is it cut or edited?)")
    return meta


# What `load` needs from the .json, and the JSON type of each.
_SUMMARY_KEYS: dict[str, type] = {
    "scenario_toml": str,
    "scenario_sha256": str,
    "reference_labels": list,
    "waypoint_reached_times": list,
    "waypoint_reached_distances": list,
    "state_names": list,
    "input_names": list,
    "stats": dict,
    "arrays_sha256": str,
    "array_shapes": dict,
    "array_dtypes": dict,
    "qsscontrol": str,
    "arrays": str,
    "samples": int,
    "state_units": list,
    "input_units": list,
    "objective_names": list,
}


def _check_checksum(npz: Path, summary: Path, meta: dict[str, Any]) -> None:
    try:
        digest = _sha256(npz)
    except IsADirectoryError:
        raise ValueError(f"{npz}: not a qsscontrol result's arrays (a folder)") from None
    if digest != meta["arrays_sha256"]:
        raise ValueError(f"{npz}: does not match {summary.name} (its SHA-256 differs from the one {summary.name} "
                         "records: the two files are not from one save, or the .npz is damaged)")


def _read_arrays(path: Path) -> dict[str, NDArray[Any]]:
    try:
        data = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise  # already names the path; it is no damaged file
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as error:
        # numpy's own words ("File is not a zip file", "No data left in file", pickled data).
        raise ValueError(f"{path}: not a qsscontrol result's arrays ({error})") from None
    if not isinstance(data, np.lib.npyio.NpzFile):  # a single .npy array
        raise ValueError(f"{path}: not a qsscontrol result's arrays (one array, not an .npz archive)")
    with data:
        missing = [name for name in _ARRAYS if name not in data.files]
        if missing:
            raise ValueError(f"{path}: missing array {missing[0]!r} (is it damaged? `RunResult.save` writes it)")
        try:
            arrays = {name: data[name] for name in _ARRAYS}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error) as error:
            # A truncated member, or an object array (which would need pickle).
            raise ValueError(f"{path}: damaged archive ({error})") from None
    return arrays


def _read_estimation_arrays(npz: Path, summary: Path, meta: dict[str, Any]) -> dict[str, NDArray[Any]]:
    """The estimation record's arrays ("estimation.<name>"), each as the .json records it."""
    names = [estimation_results.PREFIX + name for name in estimation_results.ARRAYS]
    for key in ("array_shapes", "array_dtypes"):
        missing = [name for name in names if name not in meta[key]]
        if missing:
            raise ValueError(f"{summary}: {key}: missing {missing[0]!r}")
    with np.load(npz, allow_pickle=False) as data:
        missing = [name for name in names if name not in data.files]
        if missing:
            raise ValueError(f"{npz}: missing array {missing[0]!r} (is it damaged? `RunResult.save` writes it)")
        try:
            arrays = {name: data[name] for name in names}
        except (OSError, ValueError, EOFError, zipfile.BadZipFile, zlib.error) as error:
            raise ValueError(f"{npz}: damaged archive ({error})") from None
    for name, array in arrays.items():
        if list(array.shape) != meta["array_shapes"][name] or array.dtype.str != meta["array_dtypes"][name]:
            raise ValueError(f"{npz}: array {name!r} has shape {array.shape} and dtype {array.dtype.str}, "
                             f"{summary.name} says {meta['array_shapes'][name]} and {meta['array_dtypes'][name]}")
    return arrays


def _check_arrays(npz: Path, summary: Path, meta: dict[str, Any], arrays: dict[str, NDArray[Any]]) -> None:
    """Shapes and dtypes as the .json records them, and consistent with the names."""
    for name, array in arrays.items():
        if list(array.shape) != meta["array_shapes"][name] or array.dtype.str != meta["array_dtypes"][name]:
            raise ValueError(f"{npz}: array {name!r} has shape {array.shape} and dtype {array.dtype.str}, "
                             f"{summary.name} says {tuple(meta['array_shapes'][name])} and "
                             f"{meta['array_dtypes'][name]}")
        if array.dtype.kind != _ARRAYS[name]:
            kind = "floating-point" if _ARRAYS[name] == "f" else "integer"
            raise ValueError(f"{npz}: array {name!r} has dtype {array.dtype}, expected {kind} numbers")
    if arrays["t"].ndim != 1:
        raise ValueError(f"{npz}: array 't' has shape {arrays['t'].shape}, expected one dimension (the sample times)")
    n = len(arrays["t"])
    widths = {"x": "state_names", "u": "input_names", "u_dot": "input_names", "references": "reference_labels"}
    for name, array in arrays.items():
        expected: tuple[int, ...]
        if name in widths:
            key = widths[name]
            expected, why = (n, len(meta[key])), f"one row per sample time and one column per entry of {key!r}"
        elif name == "objective_values":  # its columns are checked against the scenario's objectives
            expected, why = (n, array.shape[1] if array.ndim == 2 else -1), "one row per sample time, one column per objective"
        else:
            expected, why = (n,), "one entry per sample time"
        if array.shape != expected:
            raise ValueError(f"{npz}: array {name!r} has shape {array.shape}, expected {why} (t has {n} samples)")
    if meta["samples"] != n:
        raise ValueError(f"{npz}: t has {n} samples, {summary.name} says {meta['samples']}")


def _check_against_scenario(summary: Path, meta: dict[str, Any], scenario: Scenario) -> None:
    # The names and units are the plant's (its descriptor), whichever plant the scenario flies.
    state_names, input_names, state_units, input_units = _plant_names(scenario)
    if meta["state_names"] != state_names:
        raise ValueError(f"{summary}: 'state_names' must be the plant's {state_names}, got {meta['state_names']}")
    if meta["input_names"] != input_names:
        raise ValueError(f"{summary}: 'input_names' must be the plant's {input_names}, got {meta['input_names']}")
    for key, units in (("state_units", state_units), ("input_units", input_units)):
        if meta[key] != units:
            raise ValueError(f"{summary}: {key!r} must be {units}, got {meta[key]}")
    names = [o.name for o in scenario.objectives]
    if meta["objective_names"] != names:
        raise ValueError(f"{summary}: 'objective_names' {meta['objective_names']} do not match the scenario's {names}")
    labels = [f"{o.name}.{state}" for o in scenario.objectives for state in o.states]
    if meta["reference_labels"] != labels:
        raise ValueError(f"{summary}: 'reference_labels' {meta['reference_labels']} do not match the scenario's "
                         f"objective terms {labels}")
    objectives = meta["array_shapes"]["objective_values"][1:]
    if objectives != [len(scenario.objectives)]:
        raise ValueError(f"{summary}: 'objective_values' has shape {tuple(meta['array_shapes']['objective_values'])}, "
                         f"expected one column per objective of the scenario ({len(scenario.objectives)})")
    if len(meta["waypoint_reached_times"]) > len(scenario.guidance.waypoints):
        raise ValueError(f"{summary}: {len(meta['waypoint_reached_times'])} waypoints reached, but the scenario "
                         f"has {len(scenario.guidance.waypoints)}")


def result_paths(path: str | Path) -> tuple[Path, Path]:
    """The .npz and .json of a result: PATH.npz and PATH.json, or FOLDER/result.* for a folder."""
    path = Path(path)
    if path.is_dir():
        path = path / "result"
    if path.suffix in (".npz", ".json"):
        path = path.with_suffix("")
    return path.with_name(path.name + ".npz"), path.with_name(path.name + ".json")
