"""SHA-256 of the result arrays of three reference runs: a change meant to keep results bit for
bit (a refactor, a faster kernel) must print the same lines before and after.

    python scripts/result_hashes.py            # paper, remus100 and Van der Pol
    python scripts/result_hashes.py --json     # the same as JSON

The runs: the shipped `paper` and `remus100` scenarios (`qsscontrol.run`), and Van der Pol
(mu = 1, x0 = (2, 0), 20 s, dQrel = dQmin = 1e-4) through `qsscontrol.simulate`. Each hash
covers every array of the result, in name order, as raw bytes with its dtype and shape.
"""

from __future__ import annotations

import argparse
import hashlib
import json
from typing import Any

import numpy as np

import qsscontrol as qc


def digest(arrays: dict[str, Any]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}:{a.dtype.str}:{a.shape};".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def run_hash(name: str) -> tuple[str, int]:
    result = qc.run(name)
    arrays = {key: value for key, value in vars(result).items() if isinstance(value, np.ndarray)}
    return digest(arrays), int(result.t.size)


def van_der_pol_hash() -> tuple[str, int]:
    sim = qc.simulate(qc.VanDerPol(1.0), [2.0, 0.0], 20.0, dq_rel=1e-4, dq_min=1e-4)
    arrays = {"t": sim.t, "x": sim.x, "events_per_state": sim.events_per_state, "jacobian": sim.jacobian,
              "jacobian_points": sim.jacobian_points}
    return digest(arrays), int(sim.requantizations)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print JSON")
    args = parser.parse_args()
    rows = {"paper": run_hash("paper"), "remus100": run_hash("remus100"), "van_der_pol": van_der_pol_hash()}
    if args.json:
        print(json.dumps({k: {"sha256": h, "count": n} for k, (h, n) in rows.items()}, indent=2))
    else:
        for k, (h, n) in rows.items():
            print(f"{k:12s} {h} ({n})")


if __name__ == "__main__":
    main()
