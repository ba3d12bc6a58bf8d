"""Peak memory of a packing at N = 10⁴: bidisperse disks to φ = 0.7 or semicircles
(n = 2, ψ = π, t = 0.2) to φ = 0.3, as the process's peak resident set size, and what
the run added to the size after importing sesp (Python, NumPy, Polars).

    python scripts/bench_memory.py disks|semicircles
"""

from __future__ import annotations

import argparse
import math
import resource
import time

import sesp


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("case", choices=["disks", "semicircles"])
    a = ap.parse_args()
    base = peak_mb()
    if a.case == "disks":
        shapes, counts, phi_max = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)], [5000, 5000], 0.7
    else:
        shapes, counts, phi_max = [sesp.Shape.sesp(2.0, math.pi, 0.2)], [10_000], 0.3
    t = time.perf_counter()
    run = sesp.pack(shapes, counts, seed=1, phi_max=phi_max, progress=False)
    peak = peak_mb()
    print(
        f"{a.case} N = 10^4 to φ {run.table['phi'][-1]:.3f}, {len(run.table)} rows, "
        f"{time.perf_counter() - t:.1f} s, {sesp.num_threads()} threads: peak RSS {peak:.0f} MB "
        f"(after import {base:.0f} MB; the run added {peak - base:.0f} MB)"
    )


if __name__ == "__main__":
    main()
