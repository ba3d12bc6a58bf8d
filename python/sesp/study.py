"""The whole study of the paper from one call: ``sesp study`` / :func:`study`.

For a grid of shapes (default n ∈ {0.5, 1, 2, 4, 8} × ψ ∈ {0, π/2, π, 3π/2}, thickness
0.1) it runs, per shape, three scenes (:mod:`sesp.scene`): pairwise Monte Carlo (A_ex,
SODA, g(r)), a dispersion at saturation (φ, SODA, g(r)) and packing runs with replicas
(onset, RLP, RCP, coordination, SODA, g(r) at RLP and RCP). It writes one tidy Parquet
table per method (scenes and versions in the metadata), the paper's figures and an
``index.md`` / ``index.html`` page with a table of the numbers and a check of the
paper's qualitative findings against this data.
"""

from __future__ import annotations

import hashlib
import html
import math
import os
import sys
import time
from pathlib import Path

import numpy as np
import polars as pl

from . import _convert, _parquet, _sesp
from ._files import atomic_write
from .errors import Interrupted, ParameterError
from .scene import PRESETS, Scene, SceneResult, merge, run_replica
from .shape import Shape

FULL = {
    "n": (0.5, 1.0, 2.0, 4.0, 8.0),
    "psi": (0.0, math.pi / 2, math.pi, 3 * math.pi / 2),
    "thickness": 0.1,
    "replicas": 3,
    "preset": "default",
    "pair_samples": 1_000_000,
    "dispersion_box": 14.0,
    "dispersion_failures": 100_000,
    "phi_cap": 0.6,
    "rcp_overlap": 0.5,
}

QUICK = {
    "n": (1.0, 2.0, 4.0),
    "psi": (math.pi / 2, math.pi),
    "thickness": 0.1,
    "replicas": 1,
    "preset": "fast",
    "pair_samples": 200_000,
    "dispersion_box": 10.0,
    "dispersion_failures": 20_000,
    "phi_cap": 0.55,
    "rcp_overlap": 0.5,
}


def packing_count(shape: Shape, phi_cap: float, minimum: int = 32) -> int:
    """Particles of a packing whose box stays wider than 4 bounding radii up to
    ``phi_cap`` (the protocol ends box-limited below that)."""
    side = 4.0 * shape.bounding_radius * 1.02
    return max(minimum, math.ceil(phi_cap * side * side / shape.area))


def packing_start(shape: Shape, default: float = 0.1) -> float:
    """φ₀ of a packing run: ``default``, lowered for closed convex rings (ψ = 0, n ≥ 1),
    which cannot enter each other's hulls: random sequential addition then saturates
    below 0.547 × (area / hull area), which is about 0.1 for thin rings (n = 2, t = 0.1
    saturated at 0.0969), so the start is held to 3/4 of that bound."""
    p = shape.params
    if p.get("kind") != "sesp" or p.get("psi") != 0.0 or p.get("n", 0.0) < 1.0:
        return default

    def enclosed(ring: np.ndarray) -> float:  # shoelace area of a boundary ring
        x, y = ring[:, 0], ring[:, 1]
        return 0.5 * abs(float(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1))))

    # the outer boundary encloses the most area: the hull of a convex ring
    hull = max(enclosed(r) for r in shape.outline())
    return min(default, 0.75 * 0.547 * shape.area / hull)


def scenes(grid: dict, seed: int = 0) -> list[tuple[Shape, list[Scene]]]:
    """The three scenes of every shape of ``grid`` (a dict like :data:`FULL`)."""
    out = []
    for psi in grid["psi"]:
        for n in grid["n"]:
            s = Shape.sesp(n, psi, grid["thickness"], tolerance=1e-4)
            label = f"n={n:g} psi={psi / math.pi:g}pi"

            def scene(protocol, observables, accuracy, label=label, s=s, **kw):
                return Scene(
                    protocol,
                    [s],
                    observables=observables,
                    preset=grid["preset"],
                    accuracy=accuracy,
                    seed=seed,
                    name=f"{protocol} {label}",
                    **kw,
                )

            pair = scene(
                "pairwise", ["excluded_area", "soda", "gofr"], {"samples": grid["pair_samples"]}
            )
            disp = scene(
                "dispersion",
                ["packing_fraction", "soda", "gofr", "frames"],
                {"max_failures": grid["dispersion_failures"]},
                box=grid["dispersion_box"],
            )
            packing = scene(
                "packing",
                [
                    "rlp",
                    "rcp",
                    "onset",
                    "coordination",
                    "pressure",
                    "soda",
                    "gofr",
                    "frames",
                ],
                {"rcp_overlap": grid["rcp_overlap"]}
                | ({"phi_start": phi0} if (phi0 := packing_start(s)) < 0.1 else {}),
                counts=[packing_count(s, grid["phi_cap"])],
                replicas=grid["replicas"],
            )
            out.append((s, [pair, disp, packing]))
    return out


def task_key(scene: Scene, replica: int) -> str:
    """The file name (without suffix) of one task's result: a hash of the sesp version,
    the replica and the scene (shapes, knobs, seed), so a changed scene is a new task."""
    text = f"sesp {_sesp.__version__}\nreplica {replica}\n{scene.to_toml()}"
    return hashlib.sha256(text.encode()).hexdigest()[:24]


#: suffix of a task's result file (a container, :mod:`sesp._container`: data, never
#: code; the pickles of earlier versions, ``*.pkl``, are never read)
TASK_SUFFIX = ".task"


def _task_path(tasks_dir: Path, scene: Scene, replica: int) -> Path:
    return tasks_dir / f"{task_key(scene, replica)}{TASK_SUFFIX}"


def read_task(path: str | Path) -> SceneResult:
    """A task's result as :func:`run_task` wrote it (checked against its hashes; a
    damaged file is a :class:`ParameterError` naming it)."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as e:
        raise ParameterError(f"task = {str(path)!r} cannot be read ({e})") from None
    return SceneResult.from_bytes(data, str(path))


def _remove_temporaries(tasks_dir: Path) -> None:
    """Deletes the temporary files of tasks killed mid-write (never a finished result)."""
    for f in tasks_dir.glob("*.tmp-*"):
        f.unlink(missing_ok=True)


def _checkpoint_path(result: Path) -> Path:
    """Where a task's long packing checkpoints (beside its result, removed with it)."""
    return result.with_suffix(".checkpoint")


def run_task(scene: Scene, replica: int, path: str) -> str:
    """Runs one scene replica and writes its result to ``path`` atomically (a temporary
    file in the same folder, synced, then renamed): a killed task leaves no result, never
    a partial one. A packing checkpoints each increment beside it, so a killed task
    resumes where it stopped. What a worker runs."""
    target = Path(path)
    ck = _checkpoint_path(target)
    res = run_replica(scene, replica, checkpoint=ck)
    atomic_write(target, res.to_bytes())
    ck.unlink(missing_ok=True)
    return str(target)


def _write_parquet(table: pl.DataFrame, path: Path, meta: dict) -> None:
    """Parquet (with its checksum, :mod:`sesp._parquet`) written atomically: a reader
    sees the old file or the whole new one."""
    atomic_write(path, _parquet.to_bytes(table, meta))


def _execute(todo, workers, scheduler, done) -> tuple[bool, str]:
    """Runs the (scene, replica, path) tasks in-process, on a LocalCluster of ``workers``
    or on the Dask scheduler at ``scheduler``; ``done(task)`` after each. Returns
    (interrupted, where they ran)."""
    if workers is None and scheduler is None:
        try:
            for t in todo:
                run_task(*t)
                done(t)
        except (KeyboardInterrupt, Interrupted):
            return True, "in-process"
        return False, "in-process"
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError as exc:
        raise ParameterError(
            "workers / scheduler run the tasks on Dask, which is not installed: "
            "pip install 'sesp[dask]'"
        ) from exc

    cluster = None
    if scheduler is None:
        # one task per worker process, rayon threads sharing the cores between them;
        # the workers inherit the variable when they start
        threads = max(1, (os.cpu_count() or 1) // workers)
        old = os.environ.get("RAYON_NUM_THREADS")
        os.environ["RAYON_NUM_THREADS"] = str(threads)
        try:
            cluster = LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            )
        finally:
            if old is None:
                os.environ.pop("RAYON_NUM_THREADS", None)
            else:
                os.environ["RAYON_NUM_THREADS"] = old
        client = Client(cluster)
        where = f"LocalCluster({workers} workers x {threads} threads)"
    else:
        client = Client(scheduler)
        where = f"scheduler {scheduler}"
    futures = {}
    try:
        for t in todo:
            fut = client.submit(run_task, *t, key=f"sesp-{Path(t[2]).stem}", pure=False)
            futures[fut] = t
        for fut in as_completed(list(futures)):
            fut.result()
            done(futures[fut])
    except KeyboardInterrupt:
        client.cancel(list(futures))
        return True, where
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return False, where


def study(
    out: str | Path = "study-out",
    quick: bool = False,
    grid: dict | None = None,
    seed: int = 0,
    progress: bool = True,
    resume: bool = True,
    workers: int | None = None,
    scheduler: str | None = None,
) -> dict:
    """Runs the study and writes its artefacts into ``out``; returns the tables.

    ``quick`` takes the reduced grid :data:`QUICK` (the README's main job, minutes on two
    cores); ``grid`` overrides any entry of the chosen grid.

    One task is one scene replica; each writes its result into ``out/tasks/`` under
    :func:`task_key` as soon as it finishes. With ``resume`` (default) a rerun reuses
    the finished tasks and runs only the others; ``resume=False`` redoes them all. Tasks
    run in-process by default, on a Dask ``LocalCluster`` of ``workers`` processes, or
    on the Dask scheduler at ``scheduler`` (``"tcp://host:port"``; its workers must see
    ``out``). The tables are the same bits whichever way the tasks ran. Ctrl-C (or a
    killed process) loses only the tasks in flight; tables and the index are written
    for the shapes whose scenes had finished, and a rerun completes the rest. After
    Ctrl-C it raises :class:`sesp.Interrupted` saying how many tasks finished, with the
    partial result (this function's return value) in ``.partial``. Task results are
    data (:meth:`sesp.scene.SceneResult.to_bytes`), never code; ``grid``'s keys and
    values are checked before any task runs."""
    if workers is not None and (
        isinstance(workers, bool) or not isinstance(workers, int) or workers < 1
    ):
        raise ParameterError(f"workers = {workers!r} must be a positive integer or None")
    if workers is not None and scheduler is not None:
        raise ParameterError("give workers (a local cluster) or scheduler, not both")
    g = dict(QUICK if quick else FULL)
    g.update(_check_grid(grid))
    seed = _convert.seed_value(seed)
    out = _convert.new_folder("out", out)
    tasks_dir = out / "tasks"
    tasks_dir.mkdir(parents=True, exist_ok=True)
    _remove_temporaries(tasks_dir)
    plan = scenes(g, seed)
    t_start = time.perf_counter()
    tasks = [
        (scene, k, str(_task_path(tasks_dir, scene, k)))
        for _, sc in plan
        for scene in sc
        for k in range(scene.replicas)
    ]
    if not resume:
        for t in tasks:
            Path(t[2]).unlink(missing_ok=True)
            _checkpoint_path(Path(t[2])).unlink(missing_ok=True)
    todo = [t for t in tasks if not Path(t[2]).exists()]
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(tasks), initial=len(tasks) - len(todo), unit="task", desc="study")
    finished: list = []

    def done(t) -> None:
        finished.append(t)
        if bar is not None:
            bar.set_postfix_str(f"{t[0].name} #{t[1]}")
            bar.update(1)

    try:
        interrupted, where = _execute(todo, workers, scheduler, done)
    finally:
        if bar is not None:
            bar.close()
    _remove_temporaries(tasks_dir)
    results = _assemble(plan, tasks_dir)
    complete = sum(len(per) for _, per in results) == sum(len(sc) for _, sc in plan)
    tables = _tables(results)
    on_disk = sum(1 for t in tasks if Path(t[2]).exists())
    meta = {
        "sesp_version": _sesp.__version__,
        "python": sys.version.split()[0],
        "grid": {k: list(v) if isinstance(v, tuple) else v for k, v in g.items()},
        "quick": quick,
        "seed": seed,
        "interrupted": interrupted or not complete,
        "executor": where,
        "tasks": len(tasks),
        "tasks_reused": len(tasks) - len(todo),
        "tasks_run": len(finished),
        "tasks_finished": on_disk,
        "seconds": time.perf_counter() - t_start,
        # every finished task's own time, the reused ones' included
        "task_seconds": sum(t for _, per in results for r in per.values() for *_, t in r.stages),
        "scenes": [s.to_dict() for _, sc in plan for s in sc],
    }
    for name, t in tables.items():
        _write_parquet(t, out / f"{name}.parquet", meta)
    figures = _figures(results, tables, out)
    findings = _findings(tables)
    meta["seconds"] = time.perf_counter() - t_start
    _page(out, tables, figures, findings, meta)
    result = {"tables": tables, "figures": figures, "findings": findings, "meta": meta}
    if interrupted:
        raise Interrupted(
            f"study interrupted: {on_disk} of {len(tasks)} tasks finished "
            f"({len(finished)} in this run, {len(tasks) - len(todo)} reused); the partial "
            f"tables and index are in {str(out)!r}. Rerun the same command to resume: the "
            "finished tasks are kept, a stopped packing continues from its checkpoint",
            result,
        )
    return result


def _check_grid(grid: object) -> dict:
    """``grid``'s overrides, each checked: unknown keys and values of the wrong type or
    range are errors before anything runs."""
    if grid is None:
        return {}
    if not isinstance(grid, dict):
        raise ParameterError(f"grid = {grid!r} must be a dict of overrides of {sorted(FULL)}")
    unknown = sorted(set(grid) - set(FULL))
    if unknown:
        raise ParameterError(f"grid keys {unknown} are unknown; known: {sorted(FULL)}")
    out = dict(grid)
    for key in ("n", "psi"):
        if key in out:
            v = out[key]
            if isinstance(v, str | bytes) or not hasattr(v, "__iter__"):
                raise ParameterError(f"grid['{key}'] = {v!r} must be a list of numbers")
            vals = [_convert.real(f"grid['{key}']", x) for x in v]
            if not vals:
                raise ParameterError(f"grid['{key}'] is empty: give at least one value")
            out[key] = tuple(vals)
    for key in ("thickness", "dispersion_box", "rcp_overlap"):
        if key in out:
            out[key] = _convert.positive(f"grid['{key}']", out[key])
    if "phi_cap" in out:
        out["phi_cap"] = _convert.fraction("grid['phi_cap']", out["phi_cap"])
    for key in ("replicas", "pair_samples", "dispersion_failures"):
        if key in out:
            out[key] = _convert.count(f"grid['{key}']", out[key])
    if "preset" in out and out["preset"] not in PRESETS:
        raise ParameterError(f"grid['preset'] = {out['preset']!r} must be one of {tuple(PRESETS)}")
    return out


def _assemble(plan, tasks_dir: Path) -> list[tuple[Shape, dict]]:
    """Per shape, the merged results of its scenes that finished, in plan order; stops
    at the first shape with an unfinished scene (the figures expect that prefix)."""
    results = []
    for shape, sc in plan:
        per: dict = {}
        for scene in sc:
            paths = [_task_path(tasks_dir, scene, k) for k in range(scene.replicas)]
            if not all(p.exists() for p in paths):
                break
            per[scene.protocol] = merge([read_task(p) for p in paths])
        if per:
            results.append((shape, per))
        if len(per) < len(sc):
            break
    return results


def _tables(results) -> dict[str, pl.DataFrame]:
    parts: dict[str, list[pl.DataFrame]] = {}

    def add(name, t):
        parts.setdefault(name, []).append(t)

    for _, per in results:
        for proto, res in per.items():
            values = res.tables["values"]
            secs = res.seconds()
            values = values.with_columns(pl.lit(sum(secs.values())).alias("seconds"))
            add(proto, values)
            if "gofr" in res.tables:
                add("gofr", res.tables["gofr"].drop("replica"))
            if proto == "packing":
                add("increments", res.tables["packing"])
    tables = {k: pl.concat(v, how="diagonal_relaxed") for k, v in parts.items()}
    if "packing" in tables:
        tables["critical_fractions"] = _critical(tables["packing"])
    if "packing" in tables and "pairwise" in tables:
        tables["rcm"] = _rcm(tables["increments"], tables["pairwise"], tables["packing"])
    return tables


def _critical(packing: pl.DataFrame) -> pl.DataFrame:
    def agg(col):
        v = pl.col(col).filter(pl.col(col).is_not_nan())
        return [
            v.mean().alias(col),
            (v.std() / v.count().sqrt()).alias(f"{col}_stderr"),
            v.count().alias(f"{col}_replicas"),
        ]

    return (
        packing.group_by("n", "psi", "thickness")
        .agg(pl.len().alias("replicas"), *agg("rlp"), *agg("onset"), *agg("rcp"))
        .sort("psi", "n")
        .with_columns(pl.col(pl.Float64).fill_null(float("nan")))
    )


def _rcm(increments, pairwise, packing) -> pl.DataFrame:
    aex = pairwise.select("n", "psi", "excluded_area")
    marks = packing.select("n", "psi", "replica", "onset", "rlp", "rcp")
    t = increments.join(aex, on=["n", "psi"]).join(marks, on=["n", "psi", "replica"])
    close = lambda c: ((pl.col("phi") - pl.col(c)).abs() < 1e-12).fill_null(False)  # noqa: E731
    return t.select(
        "n",
        "psi",
        "replica",
        "phi",
        "number_density",
        "excluded_area",
        (pl.col("number_density") * pl.col("excluded_area")).alias("rho_aex"),
        "z",
        "z_nonrattler",
        close("onset").alias("is_onset"),
        close("rlp").alias("is_rlp"),
        close("rcp").alias("is_rcp"),
    )


# -- figures ------------------------------------------------------------------------


def _figures(results, tables, out: Path) -> dict[str, str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from . import analysis, plot

    figs: dict[str, str] = {}
    if not results:
        return figs
    # configurations: one RCP (else last) frame per shape, rows ψ, columns n
    ns = sorted({_n(s) for s, _ in results})
    psis = sorted({_psi(s) for s, _ in results})
    fig, axes = plt.subplots(
        len(psis),
        len(ns),
        figsize=(2.6 * len(ns), 2.6 * len(psis)),
        squeeze=False,
        constrained_layout=True,
    )
    for ax in axes.flat:
        ax.set_axis_off()
    for s, per in results:
        if "packing" not in per:
            continue
        frames = per["packing"].frames[0]
        label = next((x for x in ("rcp", "last") if x in frames), None)
        if label is None:
            continue
        ax = axes[psis.index(_psi(s)), ns.index(_n(s))]
        ax.set_axis_on()
        frames[label].plot(ax=ax, images=False)
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(
            f"n={_n(s):g}, ψ={_psi(s) / math.pi:g}π, {label} "
            f"φ={frames[label].packing_fraction:.3f}",
            fontsize=7,
        )
    figs["configurations"] = _save(fig, out, "configurations")

    if "critical_fractions" in tables:
        ax = plot.critical_fractions(tables["critical_fractions"])
        ax.set_title("critical packing fractions")
        figs["critical_fractions"] = _save(ax.figure, out, "critical_fractions")

    if "rcm" in tables:
        fig, ax = plt.subplots(figsize=(5.5, 4.5), constrained_layout=True)
        t = tables["rcm"].filter(pl.col("replica") == 0)
        keys = t.select("n", "psi").unique(maintain_order=True).rows()
        plot.rcm(
            [t.filter((pl.col("n") == n) & (pl.col("psi") == p)) for n, p in keys],
            labels=[f"n={n:g}, ψ={p / math.pi:g}π" for n, p in keys],
            ax=ax,
        )
        ax.set_title("z against ρ·A_ex (Random Contact Model)")
        figs["rcm"] = _save(fig, out, "rcm")

    # g(r), SODA and its decomposition for the four methods, on one shape
    shape, per = _showcase(results)
    methods = _method_data(per)
    if methods:
        # the paper's first figure: one configuration of each method
        fig, axs = plt.subplots(
            1,
            len(methods),
            figsize=(3.6 * len(methods), 3.8),
            constrained_layout=True,
            squeeze=False,
        )
        for ax, (label, d) in zip(axs[0], methods.items(), strict=True):
            if label == "pairwise":
                plot.pair_placements(d, ax=ax)
            else:
                conf = d[0] if isinstance(d, list) else d
                conf.plot(ax=ax)
                ax.set_title(f"{label}: N = {conf.n}, φ = {conf.packing_fraction:.3f}", fontsize=9)
            ax.set_xticks([])
            ax.set_yticks([])
        fig.suptitle(
            f"the four methods, n = {_n(shape):g}, ψ = {_psi(shape) / math.pi:g}π", fontsize=10
        )
        figs["methods"] = _save(fig, out, "methods")

        fig = plt.figure(figsize=(15, 4.2), constrained_layout=True)
        axs = fig.subplots(1, 1 + len(methods))
        gtabs = [analysis.gofr(d, bins=48 if k == "pairwise" else 60) for k, d in methods.items()]
        plot.gofr(gtabs, labels=list(methods), ax=axs[0])
        axs[0].set_title(f"g(r), n={_n(shape):g}, ψ={_psi(shape) / math.pi:g}π")
        reach = 2 * shape.bounding_radius
        ext = (-reach, reach, -reach, reach)
        for ax, (label, d) in zip(axs[1:], methods.items(), strict=True):
            table = analysis.soda(d, r_max=_rmax(d, reach * 1.42))
            plot.soda(table, shape=shape, ax=ax, size=0.4 if label == "pairwise" else 3, extent=ext)
            ax.set_title(f"SODA: {label}")
        figs["gofr_soda"] = _save(fig, out, "gofr_soda")

        fig = plt.figure(figsize=(3.2 * len(methods), 6.2), constrained_layout=True)
        sub = fig.subfigures(1, len(methods), squeeze=False)[0]
        for sf, (label, d) in zip(sub, methods.items(), strict=True):
            table = analysis.soda(d, r_max=_rmax(d, reach * 1.42))
            # a packing frame holds a few hundred neighbour pairs, the pairwise table
            # hundreds of thousands: coarser pixels and a wider average for the former
            sparse = label != "pairwise"
            pixels = 80 if sparse else 160
            radius = (ext[1] - ext[0]) / (12 if sparse else 40)
            om = analysis.orientation_map(table, extent=ext, pixels=pixels, radius=radius)
            dm = analysis.density_map(table, extent=ext, pixels=pixels, radius=radius)
            a1, a2 = sf.subplots(2, 1)
            _decomposed(a1, a2, om, dm, shape)
            sf.suptitle(label, fontsize=9)
        figs["soda_decomposed"] = _save(fig, out, "soda_decomposed")

        if "rcp" in methods or "last" in methods:
            d = methods.get("rcp", methods.get("last"))
            # as wide as the frames allow: the square's corners inside the SODA radius
            r_soda = _rmax(d, 3 * reach * 1.42)
            wide = r_soda / 1.42
            table = analysis.soda(d, r_max=r_soda)
            dm = analysis.density_map(
                table, extent=(-wide, wide, -wide, wide), pixels=200, radius=wide / 30
            )
            fig, ax = plt.subplots(figsize=(5.4, 4.6), constrained_layout=True)
            im = ax.imshow(dm.values, origin="lower", extent=dm.extent, cmap="gray")
            shape.plot(ax, facecolor="tab:red", edgecolor="tab:red")
            fig.colorbar(im, ax=ax, label="n / n_mean")
            ax.set_title("extended density map (packing), second neighbours", fontsize=9)
            ax.set_xlabel("x / curve half-width")
            ax.set_ylabel("y / curve half-width")
            figs["density_extended"] = _save(fig, out, "density_extended")
    plt.close("all")
    return figs


def _rmax(data, want: float) -> float:
    """``want``, capped at half the shortest box side of configurations."""
    frames = data if isinstance(data, list) else [data]
    boxes = [min(f.box) for f in frames if hasattr(f, "box")]
    return min([want] + [0.5 * b * (1 - 1e-9) for b in boxes])


def _decomposed(a1, a2, om, dm, shape):
    from matplotlib.colors import hsv_to_rgb

    hsv = np.stack([om.values / (2 * math.pi), om.saturation, np.ones_like(om.values)], -1)
    a1.imshow(hsv_to_rgb(hsv), origin="lower", extent=om.extent, interpolation="nearest")
    a2.imshow(dm.values, origin="lower", extent=dm.extent, cmap="gray", interpolation="nearest")
    for a, title, colour in ((a1, "orientation", "black"), (a2, "density", "tab:red")):
        shape.plot(a, facecolor=colour, edgecolor=colour, linewidth=0.3)
        a.set_title(title, fontsize=8)
        a.set_xticks([])
        a.set_yticks([])


def _method_data(per) -> dict:
    m: dict = {}
    if "pairwise" in per:
        m["pairwise"] = per["pairwise"].runs[0]
    if "dispersion" in per:
        m["dispersion"] = per["dispersion"].runs[0]
    if "packing" in per:
        frames = [f for f in per["packing"].frames]
        for label in ("rlp", "onset", "rcp"):
            fs = [f[label] for f in frames if label in f]
            if fs and not (label == "onset" and "rlp" in m):
                m[label] = fs if len(fs) > 1 else fs[0]
        if "rcp" not in m:
            fs = [f["last"] for f in frames if "last" in f]
            if fs:
                m["last"] = fs if len(fs) > 1 else fs[0]
        if "rlp" in m and "onset" in m:
            del m["onset"]
    return m


def _showcase(results):
    for s, per in results:
        if abs(_n(s) - 2) < 1e-9 and abs(_psi(s) - math.pi) < 1e-9:
            return s, per
    return results[0]


def _n(s: Shape) -> float:
    return float(s.params["n"])


def _psi(s: Shape) -> float:
    return float(s.params["psi"])


def _save(fig, out: Path, name: str) -> str:
    import matplotlib.pyplot as plt

    p = out / f"{name}.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    return p.name


# -- findings -----------------------------------------------------------------------


def _monotone(xs, ys, sign):
    pairs = [(x, y) for x, y in sorted(zip(xs, ys, strict=True)) if math.isfinite(y)]
    if len(pairs) < 2:
        return None
    d = np.diff([y for _, y in pairs])
    return bool(np.all(sign * d > 0))


def _trends(crit, claim, group, groups, along, sign, name) -> list[dict]:
    """One verdict per critical fraction: within each of ``groups`` (values of column
    ``group``), is it strictly monotone along ``along`` in direction ``sign``?"""
    out = []
    for col, frac in (("rlp", "φ_RLP"), ("onset", "φ_onset"), ("rcp", "φ_RCP")):
        rows = []
        for g in groups:
            t = crit.filter(pl.col(group) == g)
            m = _monotone(t[along].to_list(), t[col].to_list(), sign)
            if m is not None:
                rows.append((g, m))
        out.append(
            _verdict(f"{frac} {claim}", rows, lambda r: f"{name(r[0])}: {'yes' if r[1] else 'no'}")
        )
    return out


def _findings(tables) -> list[dict]:
    out = []
    crit = tables.get("critical_fractions")
    if crit is not None:
        ns = sorted(set(crit["n"].to_list()))
        psis = sorted(set(crit["psi"].to_list()))
        out += _trends(crit, "increases with aperture ψ", "n", ns, "psi", +1, lambda n: f"n={n:g}")
        # all but the most open aperture (the paper's exception)
        out += _trends(
            crit,
            "decreases with corner sharpness n (all but the most open ψ)",
            "psi",
            psis[:-1] if len(psis) > 1 else psis,
            "n",
            -1,
            lambda psi: f"ψ={psi / math.pi:g}π",
        )
    rcm = tables.get("rcm")
    if rcm is not None:
        rows = []
        for (n, psi), t in rcm.group_by(["n", "psi"], maintain_order=True):

            def dev(flag, t=t):
                s = t.filter(pl.col(flag))
                if not len(s):
                    return math.nan
                return float(((s["z"] - s["rho_aex"]).abs() / s["rho_aex"]).mean())

            lo = dev("is_rlp")
            lo = dev("is_onset") if math.isnan(lo) else lo
            hi = dev("is_rcp")
            if math.isfinite(lo) and math.isfinite(hi):
                rows.append((n, psi, lo, hi))
        out.append(
            _verdict(
                "z departs from ρ·A_ex near RLP (or onset), and more near RCP",
                [(r, r[3] > r[2] and r[2] > 0.05) for r in rows],
                lambda x: (
                    f"n={x[0][0]:g} ψ={x[0][1] / math.pi:g}π: |z−ρA|/ρA "
                    f"{x[0][2]:.2f} → {x[0][3]:.2f}"
                ),
            )
        )
    g = tables.get("gofr")
    if g is not None:
        rows = []
        for (n, psi), t in g.group_by(["n", "psi"], maintain_order=True):
            peaks = {}
            for (method,), u in t.group_by(["method"]):
                u = u.group_by("r").agg(pl.col("g").mean()).sort("r")
                k = int(np.argmax(u["g"].to_numpy()))
                peaks[method] = (float(u["r"][k]), float(u["g"][k]))
            pk = peaks.get("rcp") or peaks.get("last")
            dp = peaks.get("dispersion")
            if pk and dp:
                rows.append(((n, psi, dp, pk), pk[1] > dp[1] and pk[0] <= dp[0]))
        out.append(
            _verdict(
                "g(r)'s first peak is higher and further left for packings than dispersions",
                rows,
                lambda x: (
                    f"n={x[0][0]:g} ψ={x[0][1] / math.pi:g}π: peak "
                    f"{x[0][2][1]:.2f}@{x[0][2][0]:.2f} → {x[0][3][1]:.2f}@{x[0][3][0]:.2f}"
                ),
            )
        )
    return out


def _verdict(claim, rows, describe) -> dict:
    if not rows:
        return {"claim": claim, "verdict": "not testable here", "detail": "no data"}
    ok = sum(1 for r in rows if r[-1])
    verdict = "holds" if ok == len(rows) else ("partly" if ok else "does not hold")
    return {
        "claim": claim,
        "verdict": f"{verdict} ({ok}/{len(rows)})",
        "detail": "; ".join(describe(r) for r in rows),
    }


# -- page ---------------------------------------------------------------------------


def _number_table(tables) -> pl.DataFrame:
    keys = ["n", "psi"]
    t = None
    if "pairwise" in tables:
        t = tables["pairwise"].select(*keys, pl.col("excluded_area").alias("A_ex"))
    if "dispersion" in tables:
        d = (
            tables["dispersion"]
            .group_by(keys)
            .agg(pl.col("packing_fraction").mean().alias("phi_dispersion"))
        )
        t = d if t is None else t.join(d, on=keys, how="full", coalesce=True)
    if "critical_fractions" in tables:
        c = tables["critical_fractions"].select(
            *keys,
            "replicas",
            pl.col("onset").alias("phi_onset"),
            pl.col("rlp").alias("phi_RLP"),
            pl.col("rcp").alias("phi_RCP"),
        )
        t = c if t is None else t.join(c, on=keys, how="full", coalesce=True)
    if "packing" in tables:
        z = (
            tables["packing"]
            .group_by(keys)
            .agg(pl.col("z_rcp").mean().alias("z_RCP"), pl.col("seconds").sum().alias("pack_s"))
        )
        t = z if t is None else t.join(z, on=keys, how="full", coalesce=True)
    if t is None:
        return pl.DataFrame()
    return (
        t.sort("psi", "n")
        .with_columns((pl.col("psi") / math.pi).alias("psi/pi"))
        .drop("psi")
        .select("n", "psi/pi", pl.exclude("n", "psi/pi"))
    )


def _page(out: Path, tables, figures, findings, meta) -> None:
    nums = _number_table(tables)
    head = list(nums.columns)

    def cell(v):
        if isinstance(v, float):
            return "–" if math.isnan(v) else f"{v:.4g}"
        return str(v)

    md = [
        "# sesp study",
        "",
        f"sesp {meta['sesp_version']}, {'quick' if meta['quick'] else 'full'} grid: "
        f"n ∈ {list(meta['grid']['n'])}, ψ/π ∈ "
        f"{[round(p / math.pi, 3) for p in meta['grid']['psi']]}, thickness "
        f"{meta['grid']['thickness']}, {meta['grid']['replicas']} packing replica(s), "
        f"preset {meta['grid']['preset']!r}; {meta['task_seconds']:.0f} s of task time in "
        f"all, {meta['seconds']:.0f} s this run ({meta['tasks_reused']} of "
        f"{meta['tasks']} tasks reused from earlier runs)"
        + (
            f" (interrupted: partial, {meta['tasks_finished']} of {meta['tasks']} tasks "
            "finished; rerun to resume)"
            if meta["interrupted"]
            else ""
        )
        + ".",
        "",
        "## Numbers",
        "",
        "| " + " | ".join(head) + " |",
        "|" + "---|" * len(head),
    ]
    for row in nums.iter_rows():
        md.append("| " + " | ".join(cell(v) for v in row) + " |")
    md += [
        "",
        "φ_RLP is the first state whose largest rigid cluster spans the box; "
        "frictionless SeSPs jam hypostatically, so it is often not reached (–) and "
        "φ_onset (first state with P/k > 1e-7) stands beside it. φ_RCP is the last state "
        f"whose deepest overlap stays below {meta['grid']['rcp_overlap']:g} of the "
        "thickness: the paper's 'before particles are forced to intersect' (a thin wall "
        "indented by half its thickness). z_RCP counts every contact per particle.",
        "",
        "## The paper's findings in this data",
        "",
    ]
    for f in findings:
        md.append(f"- **{f['claim']}**: {f['verdict']}. {f['detail']}")
    md += ["", "## Figures", ""]
    for name, file in figures.items():
        md += [f"### {name.replace('_', ' ')}", "", f"![{name}]({file})", ""]
    md += [
        "## Tables",
        "",
        "Parquet files (scenes and versions in the metadata under "
        "`sesp`): " + ", ".join(f"`{k}.parquet`" for k in tables),
        "",
    ]
    (out / "index.md").write_text("\n".join(md) + "\n")
    body = [
        f"<h1>sesp study</h1><p>{html.escape(md[2])}</p><h2>Numbers</h2><table border=1 "
        "cellpadding=3><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>"
    ]
    for row in nums.iter_rows():
        body.append("<tr>" + "".join(f"<td>{cell(v)}</td>" for v in row) + "</tr>")
    body.append("</table><h2>The paper's findings in this data</h2><ul>")
    for f in findings:
        body.append(
            f"<li><b>{html.escape(f['claim'])}</b>: {html.escape(f['verdict'])}. "
            f"{html.escape(f['detail'])}</li>"
        )
    body.append("</ul><h2>Figures</h2>")
    for name, file in figures.items():
        body.append(f"<h3>{html.escape(name)}</h3><img src='{file}' style='max-width:100%'>")
    (out / "index.html").write_text(
        "<!doctype html><meta charset=utf-8><title>sesp study</title>" + "".join(body)
    )


def load(study_dir: str | Path) -> dict[str, pl.LazyFrame]:
    """The tables of a study directory (what :func:`study` wrote) as Polars LazyFrames
    over its Parquet files, keyed by table name: nothing is read until collected, so a
    filter or a join runs on the files. Their metadata (``sesp`` key: the grid, versions,
    seconds) is in ``pl.read_parquet_metadata(path)``."""
    d = Path(study_dir)
    files = sorted(d.glob("*.parquet"))
    if not files:
        raise ParameterError(f"study_dir = {str(d)!r} holds no Parquet tables")
    return {f.stem: pl.scan_parquet(f) for f in files}
