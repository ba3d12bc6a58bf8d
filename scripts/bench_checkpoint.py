"""What a packing checkpoint costs: the same compression of N bidisperse disks
(1 : 1.4) with and without ``checkpoint=``, in the same run, with the checkpoint's size
and the time one write and one checked read take. Every accepted increment writes the
whole state (start, last frame, kept frames with their contacts, rows), so the cost is a
write of a few MB at N = 10⁴ against a relaxation of 10⁴ bodies.

    RAYON_NUM_THREADS=1 python scripts/bench_checkpoint.py [N] [phi_max]
"""

from __future__ import annotations

import platform
import tempfile
import time
from pathlib import Path

import sesp
from sesp import _container
from sesp._files import atomic_write


def main(n: int, phi_max: float) -> None:
    disks = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]
    counts = [n // 2, n - n // 2]
    args = {"seed": 1, "phi_max": phi_max, "frame_every": 0.1, "progress": False}
    print(f"# {platform.node()} {platform.processor()}, threads {sesp.num_threads()}")
    t = time.perf_counter()
    plain = sesp.pack(disks, counts, **args)
    t_plain = time.perf_counter() - t
    with tempfile.TemporaryDirectory() as d:
        ck = Path(d) / "run.checkpoint"
        t = time.perf_counter()
        kept = sesp.pack(disks, counts, checkpoint=ck, **args)
        t_ck = time.perf_counter() - t
        size = ck.stat().st_size
        body = ck.read_bytes()
        t = time.perf_counter()
        for _ in range(5):
            atomic_write(ck, body)
        write = (time.perf_counter() - t) / 5
        t = time.perf_counter()
        _container.read(ck, "packing checkpoint", "checkpoint")  # with its hashes checked
        read = time.perf_counter() - t
    rows = len(plain.table)
    same = plain.table.drop("seconds").equals(kept.table.drop("seconds"))
    print(f"N = {n}, φ 0.1 → {plain.table['phi'][-1]:.3f}, {rows} rows, same rows: {same}")
    print(f"without checkpoint {t_plain:.2f} s, with {t_ck:.2f} s: ratio {t_ck / t_plain:.3f}")
    print(
        f"checkpoint {size / 1e6:.2f} MB (last), one write {write * 1e3:.1f} ms, "
        f"read {read * 1e3:.1f} ms; per increment {t_plain / rows * 1e3:.0f} ms"
    )


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", nargs="?", type=int, default=10_000)
    ap.add_argument("phi_max", nargs="?", type=float, default=0.7)
    a = ap.parse_args()
    main(a.n, a.phi_max)
