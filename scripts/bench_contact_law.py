"""Packings under the contact law, shape by shape (issue #29's measurement).

For each shape (n, ψ) of the grid, one `sesp.pack` to RCP with the default relaxer (or
`--relaxer`) on the threads the environment gives (RAYON_NUM_THREADS=1 for one core): seconds,
relaxation steps, accepted states, how many are at rest and how many stalled, the
pressure onset, RCP and the largest rattler fraction of a jammed state. The same
script run by two installs (before / after a change) gives the before / after table.

    RAYON_NUM_THREADS=1 python scripts/bench_contact_law.py --bodies 32 --seed 1 \
        --out docs/img/contact_law_32.json
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import sesp

GRID = [(n, psi) for n in (0.5, 1.0, 2.0, 4.0, 8.0) for psi in (0.0, math.pi)]


def measure(
    n: float, psi: float, bodies: int, seed: int, thickness: float, phi_start: float, relaxer
):
    shape = sesp.Shape.sesp(n, psi, thickness)
    options = {} if relaxer is None else {"relaxer": relaxer}
    start = time.perf_counter()
    run = sesp.pack(shape, bodies, seed=seed, phi_start=phi_start, progress=False, **options)
    seconds = time.perf_counter() - start
    t = run.table
    jammed = t.filter(t["jammed"])
    return {
        "n": n,
        "psi": psi,
        "bodies": bodies,
        "seed": seed,
        "relaxer": relaxer or "default",
        "seconds": round(seconds, 2),
        "steps": int(t["steps"].sum()),
        "states": t.height,
        "at_rest": int(t["converged"].sum()),
        "stalled": int(t["stalled"].sum()),
        "onset": run.onset,
        "rcp": run.rcp,
        "rattlers_at_jamming": float(jammed["rattler_fraction"].max()) if jammed.height else None,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bodies", type=int, default=32)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--thickness", type=float, default=0.1)
    ap.add_argument("--phi-start", type=float, default=0.1)
    ap.add_argument("--relaxer", default=None, help="pack's relaxer (default: pack's own)")
    ap.add_argument("--shapes", default="all", help="'all' or n:psi pairs, e.g. 1:pi,8:0")
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args()
    grid = GRID
    if args.shapes != "all":
        grid = []
        for item in args.shapes.split(","):
            n, psi = item.split(":")
            grid.append((float(n), math.pi if psi == "pi" else float(psi)))
    rows = []
    for n, psi in grid:
        row = measure(n, psi, args.bodies, args.seed, args.thickness, args.phi_start, args.relaxer)
        print(json.dumps(row), flush=True)
        rows.append(row)
        args.out.write_text(json.dumps({"version": sesp.__version__, "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
