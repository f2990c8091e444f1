"""Whether a run reached its objectives and kept to the safe envelope: one verdict per objective.

An objective term (a state and its reference, "depth.z") has settled when its error stays within
its band over the last `hold` seconds of the run ([outcome] of the scenario; the band follows the
state's unit). Its settling time is the first time from which the error stays within the band to
the end; overshoot and final error are the term's response to its last reference step
(as analysis.term_response has them). An objective has settled when every one of its terms has. The envelope
verdict is the run's record of safe-envelope violations.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .signals import last_step, overshoot, settling_time

if TYPE_CHECKING:
    from ..scenario.schema import OutcomeSpec

# Which [outcome] band a state's unit takes; any other unit takes `band`.
_BAND_BY_UNIT = {"m": "length_band", "rad": "angle_band", "m/s": "speed_band", "rad/s": "rate_band"}


def band_for(spec: OutcomeSpec, unit: str) -> float:
    """The band of a state in `unit`, from the scenario's [outcome] table."""
    return float(getattr(spec, _BAND_BY_UNIT.get(unit, "band")))


@dataclass(frozen=True)
class TermOutcome:
    label: str  # "objective.state"
    unit: str
    band: float
    settled: bool  # |error| <= band over the last hold seconds
    settling_time: float | None  # [s] from which |error| <= band to the end; None if it never settles
    late_error: float  # largest |error| over the last hold seconds
    overshoot: float  # past the last reference step's target, in the step's direction
    final_error: float  # state - reference at the end (wrapped for an angle)

    @property
    def objective(self) -> str:
        return self.label.rsplit(".", 1)[0]

    @property
    def state(self) -> str:
        return self.label.rsplit(".", 1)[1]


@dataclass(frozen=True)
class RunOutcome:
    hold: float  # [s] the window judged: the scenario's hold, or the whole run when it is shorter
    terms: tuple[TermOutcome, ...]
    envelope_violations: tuple[dict[str, Any], ...]  # the run's stats["envelope_violations"]
    whole_run: bool = False  # the run was no longer than the scenario's hold
    envelope_checked: bool = True  # False under [envelope] on_violation = "ignore": nothing recorded

    @property
    def objectives(self) -> dict[str, tuple[TermOutcome, ...]]:
        """The terms by objective, in the scenario's order."""
        grouped: dict[str, list[TermOutcome]] = {}
        for term in self.terms:
            grouped.setdefault(term.objective, []).append(term)
        return {name: tuple(terms) for name, terms in grouped.items()}

    def settled(self, objective: str) -> bool:
        return all(term.settled for term in self.objectives[objective])

    @property
    def envelope_kept(self) -> bool:
        """No violation recorded; a run that did not check its envelope ("ignore") counts as kept,
        and its verdict line says it was not checked."""
        return not self.envelope_violations

    @property
    def ok(self) -> bool:
        """Every objective settled and the safe envelope kept."""
        return all(term.settled for term in self.terms) and self.envelope_kept

    def lines(self) -> list[str]:
        """One verdict line per objective, then the envelope's."""
        out = []
        for name, terms in self.objectives.items():
            if all(t.settled for t in terms):
                bands = ", ".join(f"{t.state} within {_amount(t.band, t.unit, 'g')}" for t in terms)
                at = max(t.settling_time or 0.0 for t in terms)
                over = "; ".join(f"{t.state} overshoot {_amount(t.overshoot, t.unit)}" for t in terms if t.overshoot > 0.0)
                out.append(f"{name}: settled ({bands}) at {at:.1f} s" + (f"; {over}" if over else ""))
            else:
                off = ", ".join(f"{t.state} {_amount(t.late_error, t.unit)} off (band {_amount(t.band, t.unit, 'g')})"
                                for t in terms if not t.settled)
                window = f"the whole run ({self.hold:g} s)" if self.whole_run else f"the last {self.hold:g} s"
                out.append(f"{name}: NOT settled: {off} over {window}")
        if not self.envelope_checked:
            out.append('envelope: not checked ([envelope] on_violation = "ignore")')
        elif self.envelope_kept:
            out.append("envelope: kept")
        else:
            rules = sorted({str(v["rule"]) for v in self.envelope_violations})
            first = min(float(v["time"]) for v in self.envelope_violations)
            out.append(f"envelope: LEFT from {first:.2f} s ({', '.join(rules)})")
        return out

    def to_dict(self) -> dict[str, Any]:
        """Plain values for summary.json and sweep tables."""
        return {
            "ok": self.ok,
            "hold_s": self.hold,
            "objectives": {name: self.settled(name) for name in self.objectives},
            "terms": {t.label: asdict(t) for t in self.terms},
            "envelope_kept": self.envelope_kept,
            "envelope_checked": self.envelope_checked,
        }


def _amount(value: float, unit: str, style: str = ".3g") -> str:
    return f"{value:{style}} {unit}" if unit and unit != "-" else f"{value:{style}}"


def _wrapped(error: np.ndarray) -> np.ndarray:
    return (error + np.pi) % (2.0 * np.pi) - np.pi


def run_outcome(result: Any) -> RunOutcome:
    """The verdict of a run (a RunResult, which imports this module) by its scenario's [outcome]
    settings."""
    spec = result.scenario.outcome
    t = result.t
    duration = float(t[-1] - t[0])
    hold = min(float(spec.hold), duration)
    late = t >= t[-1] - hold
    terms = []
    for label in result.reference_labels:
        state = label.rsplit(".", 1)[1]
        unit = result.state_unit(state)
        band = band_for(spec, unit)
        reference = result.reference(label)
        error = result.state(state) - reference
        if unit == "rad":
            error = _wrapped(error)
        late_error = float(np.abs(error[late]).max())
        y = result.state(state)
        k = last_step(reference)
        terms.append(TermOutcome(
            label=label, unit=unit, band=band, settled=late_error <= band,
            settling_time=settling_time(t, error, 0.0, band), late_error=late_error,
            overshoot=overshoot(y[k:], float(y[k]), float(reference[-1])), final_error=float(error[-1]),
        ))
    return RunOutcome(hold, tuple(terms), tuple(result.stats.get("envelope_violations", [])),
                      whole_run=float(spec.hold) >= duration,
                      envelope_checked=result.scenario.envelope.on_violation != "ignore")
