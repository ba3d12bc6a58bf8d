"""Force chains of frictionless and frictional disks at their jamming onset: the figure
docs/img/force_networks.png (sesp.plot.force_network).

    python scripts/force_networks.py      # ~15 s on 2 cores
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import sesp  # noqa: E402

DISKS = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]


def main() -> int:
    fig, axes = plt.subplots(1, 2, figsize=(11, 6.0), constrained_layout=True)
    for ax, mu in zip(axes, (0.0, 1.0), strict=True):
        run = sesp.pack(DISKS, [128, 128], seed=0, friction=mu, rigidity=False, progress=False)
        z = run.value_at(run.onset, "z_nonrattler")
        sesp.plot.force_network(run.frames["onset"], run.contacts["onset"], ax=ax)
        ax.set_title(f"μ = {mu:g}: onset φ = {run.onset:.3f}, z_nr = {z:.2f}\n" + ax.get_title())
        print(f"mu = {mu}: onset {run.onset:.4f}, z_nr {z:.3f}")
    out = Path(__file__).resolve().parents[1] / "docs" / "img" / "force_networks.png"
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
