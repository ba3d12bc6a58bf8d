"""Relaxers over replicas: onset, RCP, steps and seconds of whole packings.

Each line is one `sesp.pack` of 64 half-shapes (psi = pi, t = 0.1) on one thread, so
run it with RAYON_NUM_THREADS=1; two processes on two cores halve the wall time.

usage: python scripts/bench_relaxers.py RELAXERS SEEDS N:PHI_START ...
e.g.   python scripts/bench_relaxers.py lbfgs,lbfgs-network 1,2,3,4,5 1:0.2 2:0.15 8:0.15

Prints CSV rows: n, seed, relaxer, seconds, steps (accepted + rejected + after the last
row), rows at rest, rows, stalled rows, onset, RCP (docs/benchmarks.md).
"""

import math
import sys
import time

import sesp


def main() -> None:
    relaxers = sys.argv[1].split(",")
    seeds = [int(s) for s in sys.argv[2].split(",")]
    shapes = [tuple(float(x) for x in arg.split(":")) for arg in sys.argv[3:]]
    for n, phi_start in shapes:
        for seed in seeds:
            for relaxer in relaxers:
                t0 = time.perf_counter()
                run = sesp.pack(
                    sesp.Shape.sesp(n, math.pi, 0.1),
                    64,
                    seed=seed,
                    phi_start=phi_start,
                    relaxer=relaxer,
                    progress=False,
                )
                seconds = time.perf_counter() - t0
                t = run.table
                accepted, rejected = int(t["steps"].sum()), int(t["rejected_steps"].sum())
                steps = accepted + rejected + run.steps_after_last_row
                print(
                    f"{n:g},{seed},{relaxer},{seconds:.1f},{steps},{int(t['converged'].sum())},"
                    f"{t.height},{int(t['stalled'].sum())},{run.onset:.5f},{run.rcp:.5f}",
                    flush=True,
                )


if __name__ == "__main__":
    main()
