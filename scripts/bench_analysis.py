"""Times sesp's g(r) + SODA table against freud's RDF on the same N = 3000 dispersion,
in the same run, and the 400 x 400 orientation and density maps.

    python scripts/bench_analysis.py
"""

from __future__ import annotations

import math
import platform
import time

import freud
import numpy as np

import sesp
from sesp import analysis


def best(fn, repeat=7):
    t = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        t = min(t, time.perf_counter() - t0)
    return t


def main() -> None:
    s = sesp.Shape.sesp(2, math.pi, 0.1)
    box = math.sqrt(3000 * s.area / 0.17)
    c = sesp.disperse(s, box, max_failures=1e5, seed=3, progress=False)
    fbox = freud.box.Box.square(box)
    pts = np.column_stack([c.poses[:, :2] - box / 2, np.zeros(c.n)]).astype(np.float32)
    print(
        f"# analysis benchmark, {platform.processor() or platform.machine()}, "
        f"{sesp.num_threads()} threads, sesp {sesp.__version__}, freud {freud.__version__}"
    )
    print(f"N = {c.n} SeSPs (n=2, ψ=π), box {box:.1f}, φ = {c.packing_fraction:.3f}\n")
    print(
        "| r_max g(r) | bins | freud RDF (ms) | sesp g(r) (ms) | sesp SODA r_max | pairs | "
        "sesp SODA (ms) | sesp g(r) + SODA / freud |"
    )
    print("|---|---|---|---|---|---|---|---|")
    contact = 3 * s.bounding_radius
    for r_max in (5.0, 10.0):
        rdf = freud.density.RDF(200, r_max, normalization_mode="finite_size")
        t_f = best(lambda rdf=rdf: rdf.compute((fbox, pts), reset=True))
        t_g = best(lambda r_max=r_max: analysis.gofr(c, r_max=r_max, bins=200))
        for r_soda in (contact, r_max):
            t_s = best(lambda r_soda=r_soda: analysis.soda(c, r_max=r_soda))
            n = len(analysis.soda(c, r_max=r_soda))
            print(
                f"| {r_max:g} | 200 | {t_f * 1e3:.2f} | {t_g * 1e3:.2f} | {r_soda:.2f} | "
                f"{n:,} | {t_s * 1e3:.2f} | {(t_g + t_s) / t_f:.2f} |"
            )

    r = sesp.pairwise(s, 1_000_000, seed=1)
    table = analysis.soda(r)
    t_o = best(lambda: analysis.orientation_map(table, pixels=400), repeat=3)
    t_d = best(lambda: analysis.density_map(table, pixels=400), repeat=3)
    print(
        f"\n400 x 400 maps of {len(table):,} SODA points (pairwise, 1e6 samples): "
        f"orientation {t_o:.3f} s, density {t_d:.3f} s"
    )


if __name__ == "__main__":
    main()
