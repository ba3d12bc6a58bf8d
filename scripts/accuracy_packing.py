"""What packing accuracy costs in time: the jamming onset φ_J (pressure), φ_RLP
(spanning rigid cluster, where reached) and φ_RCP of frictionless semicircular arcs
against seconds, one knob of `sesp.pack` at a time away from the defaults. Writes
docs/accuracy_packing.md and a plot.

    python scripts/accuracy_packing.py [--seeds 3] [--n 32] [--workers 2]

A finite packing's φ_J depends on its trajectory, and every knob changes the
trajectory, so a single run cannot separate a knob's bias from that noise. Each setting
therefore runs the same seeds; the table gives the mean over seeds and the standard
error, and a knob's effect is its mean shift from the defaults' mean, read against the
seed-to-seed spread printed with it.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
from concurrent.futures import ProcessPoolExecutor

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULTS = {
    "phi_step": 0.02,
    "precision": 1e-3,
    "tolerance": 1e-4,
    "dt_factor": 1.0,
    "rcp_overlap": 0.05,
    "search_tolerance": 1e-3,
    "relaxer": "fire",
}
KNOBS = {
    "precision": [4e-3, 2.5e-4],
    "phi_step": [0.04, 0.01],
    "tolerance": [1e-3, 1e-5],
    "dt_factor": [0.3, 1.5],
    "rcp_overlap": [0.02, 0.1],
    "search_tolerance": [1e-2, 1e-4],
    "relaxer": ["overdamped"],
}


def run_one(job):
    knob, value, seed, n = job
    os.environ.setdefault("RAYON_NUM_THREADS", "1")
    import sesp

    kw = dict(DEFAULTS)
    if knob is not None:
        kw[knob] = value
    shape = sesp.Shape.sesp(2, math.pi, thickness=0.2)
    run = sesp.pack(shape, n, seed=seed, progress=False, **kw)
    sec = run.parameters["seconds"]
    return (knob, value, seed, run.onset, run.rcp, sec, run._z_at(run.onset), run.rlp)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--n", type=int, default=32)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=os.path.join(HERE, "..", "docs"))
    args = ap.parse_args()
    # made before the runs: a missing folder must not cost the runs' minutes at the end
    os.makedirs(args.out, exist_ok=True)
    jobs = [(None, None, s, args.n) for s in range(args.seeds)]
    for knob, values in KNOBS.items():
        jobs += [(knob, v, s, args.n) for v in values for s in range(args.seeds)]
    results = {}
    with ProcessPoolExecutor(args.workers) as ex:
        for knob, value, seed, onset, rcp, sec, z, rlp in ex.map(run_one, jobs):
            print(knob, value, seed, f"onset {onset:.4f} rcp {rcp:.4f} rlp {rlp:.4f}", flush=True)
            results.setdefault((knob, value), []).append((onset, rcp, sec, z, rlp))

    def stats(key):
        a = np.array(results[key])
        m = a.mean(axis=0)
        e = a.std(axis=0, ddof=1) / math.sqrt(len(a)) if len(a) > 1 else np.zeros(5)
        # RLP (spanning) is NaN where no rigid cluster spanned before RCP: count those
        m[4] = np.nanmean(a[:, 4]) if np.isfinite(a[:, 4]).any() else math.nan
        return m, e, int(np.isfinite(a[:, 4]).sum())

    ref, ref_err, _ = stats((None, None))

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4))
    names = ["φ_J (pressure onset)", "φ_RCP"]
    for col, (ax, name) in enumerate(zip(axes, names, strict=True)):
        ax.axhspan(0, ref_err[col], color="0.9", label="defaults' standard error")
        ax.plot(ref[2], 0, "k*", ms=10, label="defaults")
        for k, (knob, values) in enumerate(KNOBS.items()):
            pts = [(ref[2], 0.0, "default")]
            for v in values:
                m = stats((knob, v))[0]
                lab = v if isinstance(v, str) else f"{v:g}"
                pts.append((m[2], abs(m[col] - ref[col]), lab))
            pts.sort()
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", color=f"C{k}", label=knob)
            for x, y, lab in pts[1:] if pts[0][2] == "default" else pts:
                if lab != "default":
                    ax.annotate(lab, (x, y), fontsize=7, xytext=(3, 3), textcoords="offset points")
        ax.set_xscale("log")
        ax.set_xlabel(f"seconds per run (N = {args.n}, one thread, mean of {args.seeds} seeds)")
        ax.set_ylabel(f"|mean shift of {name}| from the defaults")
        ax.set_title(name)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "accuracy_packing.png"), dpi=110)

    lines = [
        "# What packing accuracy costs in time",
        "",
        f"Produced by `python scripts/accuracy_packing.py --seeds {args.seeds} --n {args.n}` "
        f"on {platform.machine()} ({os.cpu_count()} cores, one thread per run), sesp "
        f"{__import__('sesp').__version__}. Shape: semicircular arcs n = 2, ψ = π, t = 0.2, "
        f"N = {args.n}, frictionless Hertz, from φ = 0.1. Each setting changes one knob of "
        "`sesp.pack` from the defaults and runs the same seeds. φ_J is the pressure onset "
        "(P/k > 1e-7 in a state at rest); φ_RLP the first spanning rigid cluster, averaged "
        "over the seeds where one spanned before RCP (frictionless arcs jam hypostatically, "
        "so it often does not). Seconds are absolute (machine-dependent); their ratios to "
        "the defaults' row are the stable part.",
        "",
        "![shift vs time](accuracy_packing.png)",
        "",
        "| knob | value | φ_J | ± | φ_RCP | ± | z_nr at φ_J | φ_RLP (seeds) | seconds "
        "| time / defaults |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]

    def row(label, value, key):
        m, e, k = stats(key)
        lines.append(
            f"| {label} | {value} | {m[0]:.4f} | {e[0]:.4f} | {m[1]:.4f} | {e[1]:.4f} | "
            f"{m[3]:.3f} | {m[4]:.4f} ({k}) | {m[2]:.1f} | {m[2] / ref[2]:.2f} |"
        )

    row("(defaults)", "", (None, None))
    for knob, values in KNOBS.items():
        for v in values:
            row(knob, v if isinstance(v, str) else f"{v:g}", (knob, v))
    lines += [
        "",
        "Defaults: "
        + ", ".join(f"{k} = {v}" for k, v in DEFAULTS.items())
        + ". A shift smaller than about twice the combined standard errors is not "
        "distinguishable from trajectory noise at this many seeds.",
        "",
    ]
    with open(os.path.join(args.out, "accuracy_packing.md"), "w") as fh:
        fh.write("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
