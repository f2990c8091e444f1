"""A progress bar for long runs, silent when the output is not a terminal."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager

# `run(progress=...)`: called with (t, t_end) after each piece of a run. Defined here, beside the
# bar that is one, so that the runner and the command line share it without importing each other.
ProgressCallback = Callable[[float, float], None]


def interactive() -> bool:
    """True when both stdout and stderr are terminals (not a pipe, file or CI log)."""
    return sys.stdout.isatty() and sys.stderr.isatty()


@contextmanager
def progress_bar(t_end: float, description: str = "simulating", enabled: bool | None = None) -> Iterator[ProgressCallback | None]:
    """Yields a run(progress=...) callback drawing a bar over simulated time, or None.

    None when not interactive, so `run` does not even split the run into pieces. The bar
    appears only after half a second: short runs print nothing at all.
    """
    if enabled is None:
        enabled = interactive()
    if not enabled:
        yield None
        return
    from tqdm import tqdm

    with tqdm(total=t_end, desc=description, unit="s", unit_scale=True, delay=0.5, file=sys.stderr,
              bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.0f}/{total:.0f} s simulated [{elapsed}]") as bar:
        def update(t: float, _t_end: float) -> None:
            bar.update(t - bar.n)

        yield update
