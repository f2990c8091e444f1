"""Sweep specifications: a base scenario and the keys that vary, as TOML or as a dataclass.

A sweep varies keys of the scenario's TOML document by their key paths (`quantum.dq_rel`,
`states.u.initial`, `inputs.n.P`, `objectives[1].references[0]`, ...). The base scenario is
written out in full (every key the scenario writer knows), each run's values are set in that
document, and the scenario reader reads it back: so any key the reader knows can be varied,
including keys added later (`disturbance.current.speed`), and a wrong key is named by the
reader's own error before anything runs.

    base = "paper"          # a preset name, or a scenario file relative to this spec's folder
    seed = 2026             # base seed: run i draws from numpy SeedSequence([seed, i])
    runs = 1                # replicas of every grid point (Monte Carlo)
    sampling = "random"     # or "latin_hypercube" for the [random] keys

    [set]                   # fixed values for every run
    t_end = 60.0

    [grid]                  # cartesian product (the first key varies slowest)
    "quantum.dq_rel" = [3e-4, 1e-3]
    "horizon.length" = [1.7, 1.8, 2.5]

    [zip]                   # lists of one length that vary together: one factor of the product
    "states.u.initial" = [0.8, 1.4]
    "inputs.n.initial" = [636.6, 1114.1]

    [random]                # one draw per run
    "horizon.length" = { distribution = "uniform", low = 1.7, high = 2.2 }
    "quantum.dq_rel" = { distribution = "log_uniform", low = 3e-4, high = 3e-3 }
    "states.z.initial" = { distribution = "normal", mean = 10.0, std = 0.5 }
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import re
import statistics
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from ..scenario.scenario import Scenario, loads_scenario, paper_scenario
from ..scenario.files import dumps_scenario
from ..scenario.validation import ScenarioError

PRESETS = {"paper": paper_scenario}
SAMPLINGS = ("random", "latin_hypercube")
SPEC_KEYS = ("base", "seed", "runs", "sampling", "seed_key", "set", "grid", "zip", "random")

# Each distribution: its parameters, and the check that makes them a distribution.
DISTRIBUTIONS: dict[str, tuple[str, ...]] = {
    "uniform": ("low", "high"),
    "log_uniform": ("low", "high"),
    "normal": ("mean", "std"),
}
_DISTRIBUTION_ALIASES = {"log-uniform": "log_uniform", "loguniform": "log_uniform", "gaussian": "normal"}

Value = float | int | str | bool


class SweepSpecError(ValueError):
    """A sweep that cannot run: `source` (the spec), `key` (the spec's key) and what is wrong."""

    def __init__(self, source: str, key: str | None, problem: str) -> None:
        self.source, self.key, self.problem = source, key, problem
        super().__init__(f"{source}: {key}: {problem}" if key else f"{source}: {problem}")


@dataclass(frozen=True)
class Distribution:
    """A random variable: `uniform` (low, high), `log_uniform` (0 < low < high), `normal` (mean, std > 0)."""

    kind: str
    params: dict[str, float]

    def check(self, source: str, key: str) -> None:
        """Raises SweepSpecError naming `key` unless the kind and its parameters are valid."""
        if self.kind not in DISTRIBUTIONS:
            known = ", ".join(DISTRIBUTIONS)
            raise SweepSpecError(source, key, f"unknown distribution {self.kind!r}; expected one of: {known}")
        names = DISTRIBUTIONS[self.kind]
        for name in self.params:
            if name not in names:
                raise SweepSpecError(source, key, f"{self.kind} has no parameter {name!r}; it takes {', '.join(names)}")
        for name in names:
            if name not in self.params:
                raise SweepSpecError(source, key, f"{self.kind} needs the parameter {name!r} ({', '.join(names)})")
            value = self.params[name]
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise SweepSpecError(source, key, f"{name} must be a finite number, got {value!r}")
        p = self.params
        if self.kind in ("uniform", "log_uniform") and not p["low"] < p["high"]:
            raise SweepSpecError(source, key, f"low must be below high, got low = {p['low']}, high = {p['high']}")
        if self.kind == "log_uniform" and not p["low"] > 0:
            raise SweepSpecError(source, key, f"a log-uniform distribution needs low > 0, got {p['low']}")
        if self.kind == "normal" and not p["std"] > 0:
            raise SweepSpecError(source, key, f"std must be > 0, got {p['std']}")

    def from_unit(self, u: float) -> float:
        """The value at quantile u in (0, 1): how Latin hypercube cells become values."""
        p = self.params
        if self.kind == "uniform":
            return float(p["low"] + u * (p["high"] - p["low"]))
        if self.kind == "log_uniform":
            return float(math.exp(math.log(p["low"]) + u * (math.log(p["high"]) - math.log(p["low"]))))
        return float(statistics.NormalDist(p["mean"], p["std"]).inv_cdf(u))

    def draw(self, rng: np.random.Generator) -> float:
        """One value drawn with `rng` (the run's own generator)."""
        p = self.params
        if self.kind == "uniform":
            return float(rng.uniform(p["low"], p["high"]))
        if self.kind == "log_uniform":
            return float(math.exp(rng.uniform(math.log(p["low"]), math.log(p["high"]))))
        return float(rng.normal(p["mean"], p["std"]))

    def to_dict(self) -> dict[str, Any]:
        """The spec file's table for this distribution."""
        return {"distribution": self.kind, **self.params}


@dataclass
class SweepSpec:
    """What a sweep runs. `base` is a preset name ("paper"), a scenario file, or a Scenario.

    `grid` keys form a cartesian product; `zip` lists vary together (one factor of that
    product); `random` keys are drawn per run from SeedSequence([seed, index]) (or from a
    Latin hypercube design over all runs); `runs` replicas of every point. `set` fixes keys
    for every run. `seed_key`, when given, is a scenario key that receives each run's seed.
    """

    base: str | Path | Scenario = "paper"
    grid: dict[str, list[Value]] = field(default_factory=dict)
    zip: dict[str, list[Value]] = field(default_factory=dict)
    random: dict[str, Distribution] = field(default_factory=dict)
    set: dict[str, Value] = field(default_factory=dict)
    runs: int = 1
    seed: int = 0
    sampling: str = "random"
    seed_key: str | None = None
    source: str = "sweep"  # what errors name (the spec file)
    folder: Path = field(default_factory=Path)  # where a relative base file is found

    # -- files --

    @classmethod
    def from_toml(cls, path: str | Path) -> SweepSpec:
        """Reads a sweep spec file; a relative `base` is found beside it."""
        path = Path(path)
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError as error:
            raise SweepSpecError(str(path), None, f"not UTF-8 text ({error.reason} at byte {error.start})") from None
        return cls.from_toml_string(text, source=str(path), folder=path.parent)

    @classmethod
    def from_toml_string(cls, text: str, source: str = "<string>", folder: str | Path = ".") -> SweepSpec:
        """Reads a spec from TOML text; errors name `source`."""
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as error:
            raise SweepSpecError(source, None, f"not valid TOML: {error}") from None
        return cls.from_dict(data, source=source, folder=folder)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], source: str = "sweep", folder: str | Path = ".") -> SweepSpec:
        """Builds and checks a spec from a parsed TOML table (SweepSpecError names the key)."""

        def fail(key: str | None, problem: str) -> NoReturn:
            raise SweepSpecError(source, key, problem)

        for key in data:
            if key not in SPEC_KEYS:
                fail(key, f"unknown key {key!r}; a sweep has: {', '.join(SPEC_KEYS)}")
        for section in ("set", "grid", "zip", "random"):
            if section in data and not isinstance(data[section], dict):
                fail(section, f'expected a table of key paths, like [{section}] "horizon.length" = ...')
        random: dict[str, Distribution] = {}
        for key, entry in data.get("random", {}).items():
            where = f"random.{_quote(key)}"
            if not isinstance(entry, dict):
                fail(where, 'expected a table like { distribution = "uniform", low = 1.0, high = 2.0 }')
            entry = dict(entry)
            kind = entry.pop("distribution", None)
            if not isinstance(kind, str):
                fail(where, f'missing the string "distribution" ({", ".join(DISTRIBUTIONS)})')
            random[key] = Distribution(_DISTRIBUTION_ALIASES.get(kind, kind), entry)
        spec = cls(
            base=data.get("base", "paper"),
            grid=dict(data.get("grid", {})),
            zip=dict(data.get("zip", {})),
            random=random,
            set=dict(data.get("set", {})),
            runs=data.get("runs", 1),
            seed=data.get("seed", 0),
            sampling=data.get("sampling", "random"),
            seed_key=data.get("seed_key"),
            source=source,
            folder=Path(folder),
        )
        spec.check()
        return spec

    def to_dict(self) -> dict[str, Any]:
        """Plain values (what sweep.json stores, and what a rerun is compared with)."""
        base = self.base
        if isinstance(base, Scenario):
            base = "<Scenario object>"
        out: dict[str, Any] = {"base": str(base), "seed": self.seed, "runs": self.runs, "sampling": self.sampling}
        if self.seed_key is not None:
            out["seed_key"] = self.seed_key
        for name in ("set", "grid", "zip"):
            if getattr(self, name):
                out[name] = copy.deepcopy(getattr(self, name))
        if self.random:
            out["random"] = {k: d.to_dict() for k, d in self.random.items()}
        return out

    # -- checks --

    def check(self) -> None:
        """Everything about the spec itself; the keys' meaning is checked by `plan` (the reader)."""
        src = self.source

        if isinstance(self.runs, bool) or not isinstance(self.runs, int) or self.runs <= 0:
            raise SweepSpecError(src, "runs", f"expected a positive integer (replicas of each point), got {self.runs!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise SweepSpecError(src, "seed", f"expected an integer >= 0, got {self.seed!r}")
        if self.sampling not in SAMPLINGS:
            raise SweepSpecError(src, "sampling", f"expected one of {', '.join(SAMPLINGS)}, got {self.sampling!r}")
        if not isinstance(self.base, (str, Path, Scenario)):
            raise SweepSpecError(src, "base", f"expected a preset name or a scenario file, got {self.base!r}")
        if self.seed_key is not None:
            if not isinstance(self.seed_key, str):
                raise SweepSpecError(src, "seed_key", f"expected a key path string, got {self.seed_key!r}")
            parse_key_path(self.seed_key, src, "seed_key")
        seen: dict[str, str] = {}
        for section in ("set", "grid", "zip", "random"):
            for key in getattr(self, section):
                where = f"{section}.{_quote(key)}"
                if not isinstance(key, str):
                    raise SweepSpecError(src, section, f"key paths are strings, got {key!r}")
                parse_key_path(key, src, where)
                if key in seen:
                    raise SweepSpecError(src, where, f"{key!r} is also in [{seen[key]}]; give each key once")
                if key == self.seed_key:
                    raise SweepSpecError(src, where, f"{key!r} is the seed_key; it receives each run's seed")
                seen[key] = section
        for key, value in self.set.items():
            _check_value(value, src, f"set.{_quote(key)}", arrays=True)
        for section in ("grid", "zip"):
            for key, values in getattr(self, section).items():
                where = f"{section}.{_quote(key)}"
                if not isinstance(values, list) or not values:
                    raise SweepSpecError(src, where, f"expected a non-empty array of values, got {values!r}")
                for i, value in enumerate(values):
                    _check_value(value, src, f"{where}[{i}]", arrays=False)
                column_type(values, src, where)
        lengths = {key: len(values) for key, values in self.zip.items()}
        if len(set(lengths.values())) > 1:
            listed = ", ".join(f"{k} has {n}" for k, n in lengths.items())
            first_off = next(k for k, n in lengths.items() if n != next(iter(lengths.values())))
            raise SweepSpecError(src, f"zip.{_quote(first_off)}", f"zipped lists must have one length: {listed}")
        for key, distribution in self.random.items():
            if not isinstance(distribution, Distribution):
                raise SweepSpecError(src, f"random.{_quote(key)}", f"expected a Distribution, got {distribution!r}")
            distribution.check(src, f"random.{_quote(key)}")

    # -- the runs --

    @property
    def varied_keys(self) -> list[str]:
        """The key paths that differ between runs, in column order."""
        return list(self.grid) + list(self.zip) + list(self.random)

    @property
    def points(self) -> int:
        """Grid points: the product of the grid lists' lengths and the zipped length."""
        count = 1
        for values in self.grid.values():
            count *= len(values)
        if self.zip:
            count *= len(next(iter(self.zip.values())))
        return count

    @property
    def total_runs(self) -> int:
        """Points of the design times the replicas."""
        return self.points * self.runs

    def base_scenario(self) -> tuple[Scenario, str]:
        """The base scenario and the name errors give it."""
        if isinstance(self.base, Scenario):
            return self.base.copy(), "base scenario"
        name = str(self.base)
        if name in PRESETS:
            return PRESETS[name](), name
        path = Path(name)
        if not path.is_absolute():
            path = self.folder / path
        if not path.is_file():
            presets = ", ".join(repr(p) for p in PRESETS)
            raise SweepSpecError(self.source, "base", f"no scenario file {str(path)!r} (give a preset, {presets}, "
                                                      "or a scenario file relative to the spec's folder)")
        try:
            return Scenario.from_toml(path), str(path)
        except ScenarioError as error:
            raise SweepSpecError(self.source, "base", str(error)) from None

    def values(self, index: int, design: np.ndarray | None = None) -> dict[str, Value]:
        """The varied values of run `index` (grid and zip from its point, random from its seed)."""
        point, _replica = divmod(index, self.runs)
        out: dict[str, Value] = {}
        # The point index in mixed radix: the last grid key (then the zip group) varies fastest.
        sizes = [len(v) for v in self.grid.values()] + ([len(next(iter(self.zip.values())))] if self.zip else [])
        digits = []
        for size in reversed(sizes):
            point, digit = divmod(point, size)
            digits.append(digit)
        digits.reverse()
        for (key, values), digit in zip(self.grid.items(), digits):
            out[key] = values[digit]
        if self.zip:
            for key, values in self.zip.items():
                out[key] = values[digits[-1]]
        if self.random:
            if self.sampling == "latin_hypercube":
                assert design is not None
                for j, (key, distribution) in enumerate(self.random.items()):
                    out[key] = distribution.from_unit(float(design[index, j]))
            else:
                rng = np.random.default_rng(run_seed_sequence(self.seed, index))
                for key, distribution in self.random.items():
                    out[key] = distribution.draw(rng)
        return out

    def latin_hypercube(self) -> np.ndarray | None:
        """(total_runs, random keys) quantiles in (0, 1), one per cell of every axis; or None.

        The design is a whole (every run's row depends on all runs), so it is drawn once from
        SeedSequence([seed, total_runs]) spawned apart from the runs' own: the same spec always
        gives the same design, whatever the backend.
        """
        if self.sampling != "latin_hypercube" or not self.random:
            return None
        n, d = self.total_runs, len(self.random)
        rng = np.random.default_rng(np.random.SeedSequence([self.seed, n, 0x1A7E]))
        design = np.empty((n, d))
        for j in range(d):
            design[:, j] = (rng.permutation(n) + rng.random(n)) / n
        # rng.random may return 0.0; the normal quantile needs (0, 1).
        return np.clip(design, 1e-12, 1.0 - 1e-12)


def run_seed_sequence(base_seed: int, index: int) -> np.random.SeedSequence:
    return np.random.SeedSequence([base_seed, index])


def run_seed(base_seed: int, index: int) -> int:
    """The seed of run `index`: from the base seed and the index alone (32 bits)."""
    return int(run_seed_sequence(base_seed, index).generate_state(1, np.uint32)[0])


# ------------------------------------------------------------------------ key paths

_SEGMENT = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)")


def parse_key_path(path: str, source: str = "sweep", where: str | None = None) -> list[str | int]:
    """'objectives[1].references[0]' -> ['objectives', 1, 'references', 0]."""
    parts: list[str | int] = []
    for segment in path.split("."):
        match = _SEGMENT.fullmatch(segment)
        if not match:
            raise SweepSpecError(source, where or path, f"{path!r} is no key path: expected names joined by dots, "
                                                        "each with optional [index], like objectives[1].references[0]")
        parts.append(match.group(1))
        parts += [int(i) for i in re.findall(r"\[(\d+)\]", match.group(2))]
    return parts


def set_key(document: dict[str, Any], path: str, value: Any, source: str, where: str) -> None:
    """Sets `path` in a TOML document; missing tables are made (the reader judges the key)."""
    parts = parse_key_path(path, source, where)
    node: Any = document
    done = ""
    for part, next_part in zip(parts[:-1], parts[1:]):
        node = _step(node, part, next_part, path, done, source, where)
        done += f"[{part}]" if isinstance(part, int) else (f".{part}" if done else part)
    last = parts[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            size = len(node) if isinstance(node, list) else 0
            raise SweepSpecError(source, where, f"{path}: {done} has {size} entries, no [{last}]")
        node[last] = value
    else:
        if not isinstance(node, dict):
            raise SweepSpecError(source, where, f"{path}: {done} is a value, not a table")
        node[last] = value


def _step(node: Any, part: str | int, next_part: str | int, path: str, done: str, source: str, where: str) -> Any:
    if isinstance(part, int):
        if not isinstance(node, list) or part >= len(node):
            size = len(node) if isinstance(node, list) else 0
            raise SweepSpecError(source, where, f"{path}: {done} has {size} entries, no [{part}]")
        return node[part]
    if not isinstance(node, dict):
        raise SweepSpecError(source, where, f"{path}: {done} is a value, not a table")
    if part not in node:
        node[part] = [] if isinstance(next_part, int) else {}
    return node[part]


# ------------------------------------------------------------------------ TOML out

def dumps_document(document: Mapping[str, Any]) -> str:
    """A TOML document (tables, arrays of tables, scalars, arrays) as text, floats exactly."""
    lines: list[str] = []
    _emit_table(document, [], lines)
    return "\n".join(lines) + "\n"


def _is_table_array(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def _emit_table(table: Mapping[str, Any], prefix: list[str], lines: list[str]) -> None:
    for key, value in table.items():
        if not isinstance(value, dict) and not _is_table_array(value):
            lines.append(f"{_bare(key)} = {_value(value)}")
    for key, value in table.items():
        if isinstance(value, dict):
            name = prefix + [_bare(key)]
            lines += ["", f"[{'.'.join(name)}]"]
            _emit_table(value, name, lines)
        elif _is_table_array(value):
            name = prefix + [_bare(key)]
            for item in value:
                lines += ["", f"[[{'.'.join(name)}]]"]
                _emit_table(item, name, lines)


def _bare(key: str) -> str:
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else json.dumps(key)


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_bare(k)} = {_value(v)}" for k, v in value.items()) + " }"
    raise TypeError(f"cannot write {type(value).__name__} as TOML")


# ------------------------------------------------------------------------ the plan


@dataclass(frozen=True)
class PlannedRun:
    index: int
    seed: int
    values: dict[str, Value]
    scenario_toml: str  # the whole document (every key of the base, the run's values set), floats exact


@dataclass
class SweepPlan:
    spec: SweepSpec
    base_toml: str
    runs: list[PlannedRun]
    column_types: dict[str, str]  # varied key -> "float", "int", "bool" or "str"

    @property
    def fingerprint(self) -> str:
        """SHA-256 over every run's index, seed and resolved scenario: what a rerun must match."""
        digest = hashlib.sha256()
        for run in self.runs:
            digest.update(f"{run.index}\0{run.seed}\0".encode())
            digest.update(run.scenario_toml.encode())
            digest.update(b"\0")
        return digest.hexdigest()


def plan(spec: SweepSpec) -> SweepPlan:
    """Every run's scenario, built and validated by the scenario reader before anything runs.

    A key the reader does not know, or a value it refuses, raises SweepSpecError naming the
    spec's key, the run and the reader's message (which names the scenario key).
    """
    spec.check()
    base, base_name = spec.base_scenario()
    base_toml = dumps_scenario(base)
    base_document = tomllib.loads(base_toml)
    for key, value in spec.set.items():
        set_key(base_document, key, value, spec.source, f"set.{_quote(key)}")
    where_of = {k: f"{section}.{_quote(k)}" for section in ("grid", "zip", "random") for k in getattr(spec, section)}
    design = spec.latin_hypercube()
    column_types = {key: column_type(values, spec.source, where_of[key]) for key, values in {**spec.grid, **spec.zip}.items()}
    column_types.update({key: "float" for key in spec.random})
    runs = []
    for index in range(spec.total_runs):
        seed = run_seed(spec.seed, index)
        values = spec.values(index, design)
        document = copy.deepcopy(base_document)
        for key, value in values.items():
            set_key(document, key, value, spec.source, where_of[key])
        if spec.seed_key is not None:
            set_key(document, spec.seed_key, seed, spec.source, "seed_key")
        source = f"{base_name} (run {index})"
        text = dumps_document(document)
        try:
            loads_scenario(text, source)  # what the worker will read, read and checked here first
        except ScenarioError as error:
            culprit = _culprit(error.key, list(values) + list(spec.set) + [spec.seed_key or ""], where_of, spec)
            shown = ", ".join(f"{k} = {v!r}" for k, v in values.items())
            raise SweepSpecError(spec.source, culprit, f"run {index} ({shown or 'no varied keys'}): {error}") from None
        runs.append(PlannedRun(index, seed, values, text))
    return SweepPlan(spec, base_toml, runs, column_types)


def _culprit(scenario_key: str | None, keys: Sequence[str], where_of: Mapping[str, str], spec: SweepSpec) -> str | None:
    """The spec key behind a scenario reader's error (the one whose path the error names)."""
    if scenario_key is None:
        return None
    for key in keys:
        if key and (scenario_key == key or scenario_key.startswith(key + ".") or key.startswith(scenario_key + ".")
                    or key.startswith(scenario_key + "[")):
            if key in where_of:
                return where_of[key]
            return "seed_key" if key == spec.seed_key else f"set.{_quote(key)}"
    return None


def column_type(values: Sequence[Any], source: str, where: str) -> str:
    kinds = {("bool" if isinstance(v, bool) else "int" if isinstance(v, int) else
              "float" if isinstance(v, float) else "str" if isinstance(v, str) else "other") for v in values}
    if kinds <= {"int"}:
        return "int"
    if kinds <= {"int", "float"}:
        return "float"
    if len(kinds) == 1 and kinds <= {"bool", "str"}:
        return next(iter(kinds))
    raise SweepSpecError(source, where, "the values of one key must be of one kind (numbers, strings or booleans)")


def _check_value(value: Any, source: str, where: str, arrays: bool) -> None:
    if isinstance(value, (bool, int, str)):
        return
    if isinstance(value, float):
        if not math.isfinite(value):
            raise SweepSpecError(source, where, f"expected a finite number, got {value}")
        return
    if arrays and isinstance(value, list) and all(isinstance(v, (int, float, str, bool)) for v in value):
        return  # a whole array (e.g. objectives[0].references)
    expected = "a number, string, boolean or array of them" if arrays else "a number, string or boolean"
    raise SweepSpecError(source, where, f"expected {expected}, got {value!r}")


def _quote(key: str) -> str:
    """A key path as it is written in the spec's tables: quoted, since it contains dots."""
    return json.dumps(key)
