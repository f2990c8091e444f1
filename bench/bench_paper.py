"""Benchmark (not a test): the paper's manoeuvre from C++ and from Python, in the same run.

Prints the standalone C++ program's figures (real-time factor, profile split, time per event
against one f evaluation, and the cost of one control calculation: the paper's 12-term Gamma
series at the fixed 1.8 s horizon, the exact Gamma at the same horizon and the default adaptive
horizon, each from the controller's profile clock in the same process) and the real-time
factor of `qsscontrol.run` from Python, with the ratio between the two.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from pathlib import Path

import qsscontrol as qc

REPO = Path(__file__).resolve().parent.parent


def cpp_program() -> Path:
    for candidate in [REPO / "build/cpp/qsscontrol_paper", REPO / "build/bench/qsscontrol_paper"]:
        if candidate.exists():
            return candidate
    build = REPO / "build/bench"
    cmake = Path(sys.executable).with_name("cmake")
    subprocess.run([str(cmake), "-S", str(REPO), "-B", str(build), "-G", "Ninja", "-DQSSCONTROL_BUILD_PYTHON=OFF",
                    "-DQSSCONTROL_BUILD_TESTS=OFF", "-DCMAKE_BUILD_TYPE=Release"], check=True, capture_output=True)
    subprocess.run([str(cmake), "--build", str(build), "--target", "qsscontrol_paper"], check=True, capture_output=True)
    return build / "qsscontrol_paper"


def main(runs: int = 9) -> None:
    print(subprocess.run([str(cpp_program()), "--bench", str(runs)], check=True, capture_output=True, text=True).stdout)
    scenario = qc.paper_scenario()
    factors: dict[bool, list[float]] = {}
    end_to_end: list[float] = []
    for profile in (True, False):
        scenario.profile = profile
        factors[profile] = []
        for _ in range(runs):
            started = time.perf_counter()
            result = qc.run(scenario)
            if not profile:
                end_to_end.append(scenario.t_end / (time.perf_counter() - started))
            factors[profile].append(result.stats["real_time_factor"])
    print(f"from Python, {runs} runs (median, min..max)")
    for profile, label in [(True, "profiled"), (False, "unprofiled")]:
        values = factors[profile]
        print(f"  real-time factor, {label:10s}   {statistics.median(values):8.0f}  ({min(values):.0f}..{max(values):.0f})")
    print(f"  end to end, with conversions  {statistics.median(end_to_end):8.0f}  "
          f"({min(end_to_end):.0f}..{max(end_to_end):.0f})  (qsscontrol.run, scenario in, arrays out)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 9)
