"""The result of a closed-loop run: labelled arrays, statistics, the scenario; pandas and files.

On disk a result is two open files side by side: `NAME.npz` (the numeric arrays, numpy's zip
of .npy files, loaded without pickle) and `NAME.json` (names, units, statistics, the waypoint
log and the scenario as TOML text). Both round-trip exactly.
"""

from __future__ import annotations

import json
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from . import __version__
from .auv import INPUT_UNITS, STATE_UNITS
from .scenario import Scenario

if TYPE_CHECKING:
    import pandas

FORMAT = "qsscontrol-result"
FORMAT_VERSION = 1
_ARRAYS = ("t", "x", "u", "u_dot", "horizon", "control_counts", "objective_values", "references", "waypoint_index")


@dataclass
class RunResult:
    """A closed-loop run sampled every `scenario.sample_period` (exact QSS2 polynomials).

    x (len(t), 12) states, u / u_dot (len(t), 6) inputs and their slopes, horizon the tau of
    the last control calculation before each sample, objective_values (len(t), objectives),
    references (len(t), terms) labelled "objective.state", waypoint_index the active waypoint
    (-1 without guidance; len(waypoints) once all are reached).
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
    stats: dict[str, float]
    scenario: Scenario

    def state(self, name: str) -> NDArray[np.float64]:
        return self.x[:, self.state_names.index(name)]

    def input(self, name: str) -> NDArray[np.float64]:
        return self.u[:, self.input_names.index(name)]

    def reference(self, label: str) -> NDArray[np.float64]:
        """The reference of an objective term over time, e.g. reference("depth.z")."""
        return self.references[:, self.reference_labels.index(label)]

    def objective_value(self, name: str) -> NDArray[np.float64]:
        return self.objective_values[:, self.objective_names.index(name)]

    @property
    def objective_names(self) -> list[str]:
        return [o.name for o in self.scenario.objectives]

    def state_unit(self, name: str) -> str:
        return STATE_UNITS[self.state_names.index(name)]

    def input_unit(self, name: str) -> str:
        return INPUT_UNITS[self.input_names.index(name)]

    def columns(self) -> dict[str, NDArray[Any]]:
        """Every sampled quantity by its column name (name [unit]), in to_pandas order."""
        cols: dict[str, NDArray[Any]] = {}
        for i, name in enumerate(self.state_names):
            cols[f"{name} [{STATE_UNITS[i]}]"] = self.x[:, i]
        for i, name in enumerate(self.input_names):
            cols[f"{name} [{INPUT_UNITS[i]}]"] = self.u[:, i]
        for i, name in enumerate(self.input_names):
            cols[f"{name}_dot [{INPUT_UNITS[i]}/s]"] = self.u_dot[:, i]
        for j, label in enumerate(self.reference_labels):
            state = label.rsplit(".", 1)[1]
            cols[f"{label} reference [{self.state_unit(state)}]"] = self.references[:, j]
        for k, name in enumerate(self.objective_names):
            cols[f"{name} objective [-]"] = self.objective_values[:, k]
        cols["tau [s]"] = self.horizon
        cols["waypoint [-]"] = self.waypoint_index
        return cols

    def to_pandas(self) -> pandas.DataFrame:
        """A DataFrame indexed by time "t [s]", one column per quantity, named with its unit."""
        import pandas

        frame = pandas.DataFrame(self.columns(), index=pandas.Index(self.t, name="t [s]"))
        frame.attrs["stats"] = dict(self.stats)
        return frame

    # -- files --

    def save(self, path: str | Path) -> tuple[Path, Path]:
        """Writes PATH.npz and PATH.json (a suffix on `path` is replaced); returns both paths."""
        npz, summary = result_paths(path)
        npz.parent.mkdir(parents=True, exist_ok=True)
        arrays = {name: getattr(self, name) for name in _ARRAYS}
        np.savez_compressed(npz, **arrays)
        summary.write_text(json.dumps(self.summary(arrays_file=npz.name), indent=2) + "\n", encoding="utf-8")
        return npz, summary

    def summary(self, arrays_file: str | None = None) -> dict[str, Any]:
        """Everything but the sampled arrays, as plain JSON-ready values."""
        return {
            "format": FORMAT,
            "format_version": FORMAT_VERSION,
            "qsscontrol": __version__,
            "arrays": arrays_file,
            "samples": int(len(self.t)),
            "state_names": list(self.state_names),
            "state_units": list(STATE_UNITS),
            "input_names": list(self.input_names),
            "input_units": list(INPUT_UNITS),
            "reference_labels": list(self.reference_labels),
            "objective_names": self.objective_names,
            "waypoint_reached_times": [float(v) for v in self.waypoint_reached_times],
            "waypoint_reached_distances": [float(v) for v in self.waypoint_reached_distances],
            "stats": dict(self.stats),
            "scenario_toml": self.scenario.to_toml_string(),
        }

    @classmethod
    def load(cls, path: str | Path) -> RunResult:
        """Reads what `save` wrote; `path` may name the .npz, the .json, or neither suffix.

        A file that is not what `save` writes (another JSON, a damaged archive, a key or an
        array missing) raises ValueError naming the file and what is wrong with it.
        """
        npz, summary_path = result_paths(path)
        meta = _read_summary(summary_path)
        scenario = Scenario.from_toml_string(meta["scenario_toml"], f"{summary_path} (scenario_toml)")
        arrays = _read_arrays(npz)
        return cls(
            **arrays,
            reference_labels=list(meta["reference_labels"]),
            waypoint_reached_times=list(meta["waypoint_reached_times"]),
            waypoint_reached_distances=list(meta["waypoint_reached_distances"]),
            state_names=list(meta["state_names"]),
            input_names=list(meta["input_names"]),
            stats=dict(meta["stats"]),
            scenario=scenario,
        )


# What `load` needs from the .json, and the JSON type of each.
_SUMMARY_KEYS: dict[str, type] = {
    "scenario_toml": str,
    "reference_labels": list,
    "waypoint_reached_times": list,
    "waypoint_reached_distances": list,
    "state_names": list,
    "input_names": list,
    "stats": dict,
}
_JSON_TYPE_NAMES = {str: "a string", list: "an array", dict: "an object"}


def _read_summary(path: Path) -> dict[str, Any]:
    try:
        meta = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a qsscontrol result (not UTF-8 text)") from None
    except json.JSONDecodeError as error:
        raise ValueError(f"{path}: not a qsscontrol result (not JSON: {error})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        found = meta.get("format") if isinstance(meta, dict) else None
        raise ValueError(f"{path}: not a qsscontrol result (format {found!r})")
    version = meta.get("format_version", 0)
    if isinstance(version, bool) or not isinstance(version, int):
        raise ValueError(f"{path}: 'format_version' must be an integer, got {version!r}")
    if version > FORMAT_VERSION:
        raise ValueError(f"{path}: written by a newer qsscontrol (format {version})")
    for key, kind in _SUMMARY_KEYS.items():
        if key not in meta:
            raise ValueError(f"{path}: missing key {key!r} (is it damaged? `RunResult.save` writes it)")
        if not isinstance(meta[key], kind):
            raise ValueError(f"{path}: {key!r} must be {_JSON_TYPE_NAMES[kind]}, got {type(meta[key]).__name__}")
    return meta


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
    times = arrays["t"]
    if times.ndim != 1:
        raise ValueError(f"{path}: array 't' has shape {times.shape}, expected one dimension (the sample times)")
    for name, array in arrays.items():
        if array.shape[:1] != times.shape:
            raise ValueError(f"{path}: array {name!r} has shape {array.shape}, expected one row per "
                             f"sample time (t has shape {times.shape})")
    return arrays


def result_paths(path: str | Path) -> tuple[Path, Path]:
    path = Path(path)
    if path.is_dir():
        path = path / "result"
    if path.suffix in (".npz", ".json"):
        path = path.with_suffix("")
    return path.with_name(path.name + ".npz"), path.with_name(path.name + ".json")
