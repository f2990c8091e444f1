"""What the run's figures and the estimation figures share: the run's plant as its descriptor
describes it (roles, units, which states are angles), and how a figure is written."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .. import _core
from ..results.run_result import RunResult


def descriptor(result: RunResult) -> dict[str, Any]:
    """The descriptor of the run's plant: which state is which (roles), units and angles, so that
    a figure needs no vehicle's names."""
    p = result.scenario.plant
    return dict(_core.plant_descriptor(p.model, p.variant, dict(p.parameters)))


def angle_states(result: RunResult) -> list[str]:
    """The run's angle states (roll, pitch and yaw on a 6-DOF vehicle), in the plant's order:
    drawn in degrees, their errors wrapped."""
    return [str(x["name"]) for x in descriptor(result)["states"] if x["angle"] and x["name"] in result.state_names]


def save(fig: Any, path: str | Path, dpi: int, close: bool = True) -> Path:
    """Lays the figure out and writes it to `path` (PNG; its folder made if missing); closes it
    unless `close` is False (the caller keeps it)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    if close:
        import matplotlib.pyplot as plt

        plt.close(fig)
    return path
