"""The ``sesp`` command line.

``sesp demo`` builds a grid of SeSPs, checks overlaps of random pairs, and writes a
figure of the shapes with a table of their properties, then takes semicircles through
the pipeline: pairwise SODA plot and maps, a dispersion and its g(r).
``sesp pair`` (pairwise Monte Carlo), ``sesp disperse`` (random sequential addition) and
``sesp pack`` (compression to jamming) run one method each and write Parquet.
``sesp run scene.toml`` runs a declared scene (:mod:`sesp.scene`); ``sesp study`` the
paper's whole study over a grid of shapes (:mod:`sesp.study`).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np

from . import __version__
from .errors import SespError
from .packing import RELAXERS

DEMO_N = [0.5, 1, 2, 4, 8]
DEMO_PSI = [0.0, math.pi / 2, math.pi, 3 * math.pi / 2]


def _demo(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import _convert
    from .overlap import overlaps
    from .shape import Shape

    out = _convert.new_folder("--out", args.out)
    pairs = _convert.count("--pairs", args.pairs)
    thickness = _convert.positive("--thickness", args.thickness)
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(_convert.seed_value(args.seed))
    fig, axes = plt.subplots(
        len(DEMO_PSI), len(DEMO_N), figsize=(2 * len(DEMO_N), 2 * len(DEMO_PSI))
    )
    rows = []
    for i, psi in enumerate(DEMO_PSI):
        for j, n in enumerate(DEMO_N):
            t0 = time.perf_counter()
            s = Shape.sesp(n, psi, thickness)
            build = time.perf_counter() - t0
            reach = 2 * s.bounding_radius
            poses = np.column_stack(
                [
                    rng.uniform(-reach, reach, pairs),
                    rng.uniform(-reach, reach, pairs),
                    rng.uniform(0, 2 * math.pi, pairs),
                ]
            )
            t0 = time.perf_counter()
            hit = overlaps(s, (0.0, 0.0, 0.0), s, poses)
            dt = time.perf_counter() - t0
            # fraction of the sampling square where the pair overlaps: a first excluded area
            a_ex = hit.mean() * (2 * reach) ** 2
            rows.append((n, psi, s.area, len(s.vertices), a_ex, dt / pairs * 1e9, build * 1e3))
            ax = axes[i, j]
            s.plot(ax, facecolor=plt.cm.viridis(psi / (2 * math.pi)), edgecolor="black")
            ax.plot([0], [0], "k+", ms=6)
            ax.set_xlim(-1.3, 1.3)
            ax.set_ylim(-1.3, 1.3)
            ax.set_xticks([])
            ax.set_yticks([])
            if i == 0:
                ax.set_title(f"n = {n:g}")
            if j == 0:
                ax.set_ylabel(f"ψ = {psi / math.pi:g}π")
    fig.suptitle(f"SeSPs, thickness {thickness:g} (+ marks the centre of curvature)")
    fig.tight_layout()
    fig_path = out / "shapes.png"
    fig.savefig(fig_path, dpi=110)
    plt.close(fig)
    header = (
        f"{'n':>5} {'psi/pi':>7} {'area':>9} {'verts':>6} {'A_ex(MC)':>9} "
        f"{'ns/test':>8} {'build ms':>9}"
    )
    lines = [header]
    for n, psi, area, k, a_ex, ns, ms in rows:
        lines.append(
            f"{n:5g} {psi / math.pi:7.2f} {area:9.5f} {k:6d} {a_ex:9.3f} {ns:8.0f} {ms:9.2f}"
        )
    table = "\n".join(lines)
    (out / "shapes.txt").write_text(table + "\n")
    print(table)
    print(f"wrote {fig_path} and {out / 'shapes.txt'} ({pairs} random pairs per shape)")
    _demo_pipeline(out, thickness, args.seed)
    return 0


def _demo_pipeline(out: Path, thickness: float, seed: int) -> None:
    """Semicircles from shape to figures: pairwise SODA and its decomposition, a
    dispersion and its g(r)."""
    import matplotlib.pyplot as plt

    from . import analysis, plot
    from .dispersion import disperse
    from .pairwise import pairwise
    from .shape import Shape

    semi = Shape.sesp(2, math.pi, thickness)
    r = pairwise(semi, 1_000_000, seed=seed, progress=False)
    print(r.summary())
    table = analysis.soda(r)
    fig, ax = plt.subplots(figsize=(5.2, 4.4), constrained_layout=True)
    plot.soda(table, shape=semi, ax=ax, size=0.3)
    ax.set_title("pairwise SODA, n = 2, ψ = π")
    fig.savefig(out / "soda.png", dpi=110)
    fig = plot.decomposed_soda(
        analysis.orientation_map(table, pixels=300),
        analysis.density_map(table, pixels=300),
        shape=semi,
    )
    fig.savefig(out / "soda_maps.png", dpi=110)
    conf = disperse(semi, 30, max_failures=20_000, seed=seed, progress=False)
    print(
        f"dispersion: N = {conf.n}, φ = {conf.packing_fraction:.4f} ({conf.stop_reason} after "
        f"{conf.attempts:,} attempts)"
    )
    ax = conf.plot()
    ax.figure.savefig(out / "dispersion.png", dpi=110)
    ax = plot.gofr(
        [analysis.gofr(conf, r_max=6, bins=60), analysis.gofr(r, bins=48)],
        labels=["dispersion", "pairwise"],
    )
    ax.figure.savefig(out / "gofr.png", dpi=110)
    plt.close("all")
    print(
        f"wrote {out / 'soda.png'}, {out / 'soda_maps.png'}, {out / 'dispersion.png'}, "
        f"{out / 'gofr.png'}"
    )


def _sesp_shape(args: argparse.Namespace, tolerance: bool = True):
    """The SeSP the --n, --psi, --thickness (and --tolerance) flags describe."""
    from . import _convert
    from .shape import Shape

    return Shape.sesp(
        _convert.real("n", args.n),
        _convert.angle("psi", args.psi),
        args.thickness,
        tolerance=args.tolerance if tolerance else None,
    )


def _pair(args: argparse.Namespace) -> int:
    from . import _convert
    from .pairwise import pairwise

    out = None if args.out is None else _convert.new_file("--out", args.out)
    shape = _sesp_shape(args)
    r = pairwise(
        shape,
        _convert.count("samples", args.samples),
        seed=args.seed,
        keep=args.keep,
        sampler=args.sampler,
        half_width=args.half_width,
        progress=not args.quiet,
    )
    line = r.summary()
    if out is not None:
        path = r.write_parquet(out)
        line += f" -> {path}"
    print(line)
    return 0


def _disperse(args: argparse.Namespace) -> int:
    from . import _convert
    from .dispersion import disperse
    from .errors import Interrupted

    out = None if args.out is None else _convert.new_file("--out", args.out)
    plot_to = None if args.plot is None else _convert.new_file("--plot", args.plot)
    if len(args.box) not in (1, 2):
        print("sesp: error: --box takes L or Lx Ly", file=sys.stderr)
        return 2
    shape = _sesp_shape(args)
    box = args.box if len(args.box) == 2 else args.box[0]
    try:
        conf = disperse(
            shape,
            box,
            target_fraction=args.target,
            max_failures=_convert.count("max_failures", args.max_failures),
            max_attempts=None
            if args.max_attempts is None
            else _convert.count("max_attempts", args.max_attempts),
            seed=args.seed,
            progress=not args.quiet,
        )
    except Interrupted as stop:
        conf = stop.partial
        print("sesp: interrupted; keeping what was placed", file=sys.stderr)
    p = conf.provenance
    line = (
        f"N = {conf.n}, φ = {conf.packing_fraction:.5f}, stopped: {conf.stop_reason} after "
        f"{conf.attempts:,} attempts ({p['seconds']:.2f} s, "
        f"{p['seconds'] / max(conf.attempts, 1) * 1e6:.2f} µs/attempt) for {shape!r} in a "
        f"{conf.box[0]:g} x {conf.box[1]:g} box"
    )
    if out is not None:
        line += f" -> {conf.write_parquet(out)}"
    if plot_to is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        ax = conf.plot()
        ax.figure.savefig(plot_to, dpi=150)
        plt.close(ax.figure)
        line += f", {plot_to}"
    print(line)
    return 130 if conf.stop_reason == "interrupted" else 0


def _pack(args: argparse.Namespace) -> int:
    from . import _convert
    from .errors import Interrupted
    from .packing import pack
    from .shape import Shape

    out = None if args.out is None else _convert.new_file("--out", args.out)
    count = _convert.count("--count", args.count)
    if args.disks:
        shapes = [Shape.disk(0.5), Shape.disk(0.7)]
        counts = [count // 2, count - count // 2]
    else:
        if args.n is None or args.psi is None:
            print("sesp: error: give --n and --psi (or --disks)", file=sys.stderr)
            return 2
        shapes = [_sesp_shape(args, tolerance=False)]
        counts = [count]

    try:
        run = pack(
            shapes,
            counts,
            seed=args.seed,
            phi_start=args.phi_start,
            phi_step=args.phi_step,
            precision=args.precision,
            relaxer=args.relaxer,
            rigidity=False if args.rigidity == "none" else args.rigidity,
            progress=not args.quiet,
            friction=args.friction,
            until=args.until,
        )
    except Interrupted as stop:
        run = stop.partial
        print("sesp: interrupted; keeping the increments done", file=sys.stderr)
    text = run.summary()
    if out is not None:
        text += f" -> {run.write_parquet(out)}"
    print(text)
    return 130 if run.interrupted else 0


def _lammps(args: argparse.Namespace) -> int:
    from . import _convert, lammps

    _convert.new_folder("--out", args.out)
    meta = lammps.write_scene(args.out, args.scene, replica=args.replica, spacing=args.spacing)
    err = ", ".join(f"{100 * e:+.2f} %" for e in meta["area_error"])
    print(
        f"{meta['bodies']} bodies as {meta['atoms']} discs (spacing {meta['spacing']} t; "
        f"chain area vs true: {err}) -> {args.out}/in.sesp, sesp.data, molecule.*.txt"
    )
    if args.run:
        got = lammps.run(args.out)
        print(f"LAMMPS: onset φ = {got.onset:.4f}, {len(got.table)} states, {got.seconds:.1f} s")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``sesp`` command."""
    p = argparse.ArgumentParser(prog="sesp", description="Packings and dispersions of SeSPs.")
    p.add_argument("--version", action="version", version=f"sesp {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    d = sub.add_parser("demo", help="build shapes, test overlaps, write a figure")
    d.add_argument("--out", default="demo-out", help="output folder (default: demo-out)")
    d.add_argument("--thickness", type=float, default=0.1, help="particle thickness (default 0.1)")
    d.add_argument("--pairs", default="200000", help="random pairs per shape (e.g. 2e5)")
    d.add_argument("--seed", type=int, default=0)
    d.set_defaults(func=_demo)

    q = sub.add_parser(
        "pair",
        help="pairwise Monte Carlo: excluded area and allowed pair configurations",
        description="Fix one SeSP, place a second at random, record overlaps. Prints "
        "A_ex with its error; --out writes the kept samples and the run's metadata.",
    )
    q.add_argument("--n", type=float, required=True, help="superellipse exponent (m = n)")
    q.add_argument(
        "--psi", required=True, help="aperture: radians ('3.14', '1.5rad', 'pi/2') or '180deg'"
    )
    q.add_argument("--thickness", type=float, default=0.1, help="particle thickness (default 0.1)")
    q.add_argument("--tolerance", type=float, default=None, help="centre-line chord tolerance")
    q.add_argument("--samples", default="1e6", help="placements, e.g. 1e6 (default)")
    q.add_argument("--seed", type=int, default=0)
    q.add_argument("--keep", choices=["allowed", "all", "none"], default="allowed")
    q.add_argument("--sampler", choices=["random", "stratified"], default="random")
    q.add_argument("--half-width", type=float, default=None, help="h of the square [-h, h]^2")
    q.add_argument("--out", default=None, help="Parquet file for samples + metadata")
    q.add_argument("--quiet", action="store_true", help="no progress bar")
    q.set_defaults(func=_pair)

    r = sub.add_parser(
        "disperse",
        help="random sequential addition of one SeSP shape in a periodic box",
        description="Place SeSPs at random, keeping each that overlaps nothing, until "
        "the target fraction, saturation (--max-failures rejections in a row) or the "
        "attempt budget. Ctrl-C keeps what was placed.",
    )
    r.add_argument("--n", type=float, required=True, help="superellipse exponent (m = n)")
    r.add_argument("--psi", required=True, help="aperture: radians or e.g. '180deg'")
    r.add_argument("--thickness", type=float, default=0.1, help="particle thickness (default 0.1)")
    r.add_argument("--tolerance", type=float, default=None, help="centre-line chord tolerance")
    r.add_argument("--box", type=float, nargs="+", required=True, help="L or Lx Ly")
    r.add_argument("--target", type=float, default=None, help="target packing fraction")
    r.add_argument("--max-failures", default="1e5", help="consecutive rejections (1e5)")
    r.add_argument("--max-attempts", default=None, help="attempt budget (none)")
    r.add_argument("--seed", type=int, default=0)
    r.add_argument("--out", default=None, help="Parquet file for the configuration")
    r.add_argument("--plot", default=None, help="PNG of the configuration")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    r.set_defaults(func=_disperse)

    k = sub.add_parser(
        "pack",
        help="quasi-static compression to RLP (spanning rigid cluster) and RCP",
        description="Compress a random dispersion with Hertzian contacts, relaxing to rest "
        "after each increment; prints RLP, RCP and z; --out writes the per-increment table.",
    )
    k.add_argument("--n", type=float, default=None, help="superellipse exponent (m = n)")
    k.add_argument("--psi", default=None, help="aperture: radians or e.g. '180deg'")
    k.add_argument("--thickness", type=float, default=0.1, help="particle thickness (default 0.1)")
    k.add_argument("--disks", action="store_true", help="bidisperse disks 1:1.4 instead")
    k.add_argument("--count", default="256", help="particles, e.g. 256 (default) or 1e3")
    k.add_argument("--seed", type=int, default=0)
    k.add_argument("--phi-start", type=float, default=0.1)
    k.add_argument("--phi-step", type=float, default=0.02)
    k.add_argument("--precision", type=float, default=1e-3)
    k.add_argument(
        "--relaxer",
        choices=RELAXERS,
        default="auto",
        help="auto: lbfgs without friction, fire with it",
    )
    k.add_argument(
        "--rigidity",
        choices=["pebble", "matrix", "none"],
        default="pebble",
        help="how each state's rigid clusters (and RLP) are found: the pebble game "
        "(default), the rigidity matrix (exact for this geometry, slow), or not at all",
    )
    k.add_argument(
        "--friction",
        type=float,
        default=0.0,
        help="Coulomb friction coefficient of the contacts (default 0: frictionless)",
    )
    k.add_argument(
        "--until",
        choices=["onset", "rlp", "rcp"],
        default="rcp",
        help="stop once this transition is located (default rcp: the whole protocol)",
    )
    k.add_argument("--out", default=None, help="Parquet file for the table + frames")
    k.add_argument("--quiet", action="store_true", help="no progress bar")
    k.set_defaults(func=_pack)

    u = sub.add_parser(
        "run",
        help="run a scene (TOML): only the stages its observables need",
        description="Run the scene described in a TOML file (see sesp.Scene); prints its "
        "observables and the seconds each stage took; --out writes its tables as Parquet.",
    )
    u.add_argument("scene", help="scene TOML file")
    u.add_argument("--out", default=None, help="folder for the scene's Parquet tables")
    u.add_argument("--quiet", action="store_true", help="no progress bars")
    u.set_defaults(func=_run)

    lm = sub.add_parser(
        "lammps",
        help="export a packing scene (TOML) to LAMMPS as rigid disc chains",
        description="Writes the scene's start dispersion as rigid chains of discs (data "
        "file, molecule templates) and its compression protocol (in.sesp) into --out; "
        "--run runs it with LAMMPS and prints the onset (see sesp.lammps).",
    )
    lm.add_argument("scene", help="packing scene TOML file")
    lm.add_argument("--out", required=True, help="folder for the LAMMPS files")
    lm.add_argument("--replica", type=int, default=0, help="which replica's start (seed)")
    lm.add_argument(
        "--spacing", type=float, default=0.5, help="disc spacing / thickness (default 0.5)"
    )
    lm.add_argument("--run", action="store_true", help="run it with LAMMPS (lmp)")
    lm.set_defaults(func=_lammps)

    st = sub.add_parser(
        "study",
        help="the paper's study over a grid of shapes: tables, figures, index page",
        description="Pairwise MC, a dispersion and packing runs per shape of the grid; "
        "writes Parquet tables, the figures and index.md / index.html into --out.",
    )
    st.add_argument("--quick", action="store_true", help="reduced grid (minutes on 2 cores)")
    st.add_argument("--out", default="study-out", help="output folder (default: study-out)")
    st.add_argument("--replicas", type=int, default=None, help="packing replicas per shape")
    st.add_argument("--seed", type=int, default=0)
    st.add_argument("--quiet", action="store_true", help="no progress bar")
    st.add_argument(
        "--fresh", action="store_true", help="redo every task (default: reuse finished ones)"
    )
    st.add_argument(
        "--workers", type=int, default=None, help="run the tasks on a local Dask cluster of N"
    )
    st.add_argument(
        "--scheduler", default=None, help="run the tasks on this Dask scheduler (tcp://host:port)"
    )
    st.set_defaults(func=_study)

    b = sub.add_parser("bench", help="measurements of sesp itself")
    bsub = b.add_subparsers(dest="bench", required=True)
    ba = bsub.add_parser(
        "accuracy",
        help="what accuracy costs in time: every knob's error vs seconds, and the presets",
        description="Measure the error of every accuracy knob's quantity against an "
        "analytic or converged reference and the seconds it took; run the presets; write "
        "accuracy.md, accuracy.png and accuracy.parquet (about 20 min on 2 cores; "
        "--quick: under 5).",
    )
    ba.add_argument("--quick", action="store_true", help="smaller measurements (≤ 5 min)")
    ba.add_argument("--out", default="docs", help="output folder (default: docs)")
    ba.add_argument("--quiet", action="store_true", help="no progress bar")
    ba.set_defaults(func=_bench_accuracy)
    return p


def _run(args: argparse.Namespace) -> int:
    from . import _convert
    from .scene import Scene, run

    out = None if args.out is None else _convert.new_folder("--out", args.out)
    res = run(Scene.from_toml(Path(args.scene)), progress=None if not args.quiet else False)
    print(res.summary())
    if out is not None:
        for p in res.write(out):
            print(f"wrote {p}")
    return 0


def _study(args: argparse.Namespace) -> int:
    from .study import study

    grid = {} if args.replicas is None else {"replicas": args.replicas}
    r = study(
        args.out,
        quick=args.quick,
        grid=grid,
        seed=args.seed,
        progress=not args.quiet,
        resume=not args.fresh,
        workers=args.workers,
        scheduler=args.scheduler,
    )
    for f in r["findings"]:
        print(f"- {f['claim']}: {f['verdict']}")
    m = r["meta"]
    print(
        f"wrote {Path(args.out) / 'index.md'} and index.html, {len(r['tables'])} tables, "
        f"{len(r['figures'])} figures in {m['seconds']:.0f} s ({m['tasks_run']} tasks run "
        f"{m['executor']}, {m['tasks_reused']} reused; {m['task_seconds']:.0f} s of task "
        "time in all)"
    )
    return 0


def _bench_accuracy(args: argparse.Namespace) -> int:
    from . import _convert
    from .accuracy import report

    _convert.new_folder("--out", args.out)
    r = report(args.out, scale="quick" if args.quick else "full", progress=not args.quiet)
    print(
        f"wrote {Path(args.out) / 'accuracy.md'}, accuracy.png, accuracy.parquet "
        f"({len(r['rows'])} points) in {r['seconds']:.0f} s"
    )
    return 130 if r["interrupted"] else 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``sesp`` command."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except SespError as exc:
        print(f"sesp: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        # sesp.Interrupted says what was finished and how to go on
        print(f"sesp: interrupted{': ' + str(exc) if str(exc) else ''}", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
