"""What accuracy costs in time: one report over every accuracy knob.

:func:`report` (``sesp bench accuracy``) measures, for each knob, the error of the
quantity it controls against an analytic or converged reference and the seconds it
took, and writes ``accuracy.md``, ``accuracy.png`` (one panel per quantity: error vs
time, one curve per knob, points labelled by the knob's value) and ``accuracy.parquet``
(every point, with the machine and the sesp version). It then runs the three
:data:`sesp.scene.PRESETS` on the same references, so the presets' errors and times are
measured, not claimed.

References:

- **area** (shape tolerance): the Steiner tube formula, exact for a thick curve whose
  radius of curvature exceeds the half-thickness: area = t·L + πt²/4 (open) or t·L
  (closed), with the centre line's length L from a 10⁶-point polar polyline.
- **A_ex** (samples, sampler): the closed circular ring, A_ex = π(2 + t)² exactly (two
  equal circles cross whenever their centres are closer than two radii).
  (shape tolerance): the same placements at tolerance 1e-7 (bias of the verdicts only).
- **RSA coverage** (failure budget): the disk jamming limit of random sequential
  addition, 0.547069.
- **φ_J, φ_RLP, φ_RCP, z** (packing knobs): the defaults with that knob at its converged
  value (:data:`PACK_REFERENCE`), same seeds; the presets against every knob converged
  at once. Errors are mean paired differences with their standard error.
  ``rcp_overlap`` is part of RCP's definition, not an approximation: its curve shows how
  far φ_RCP moves with it (reference at the default, 0.05).
"""

from __future__ import annotations

import contextlib
import datetime
import inspect
import math
import os
import platform
import time
from pathlib import Path

import numpy as np
import polars as pl

from ._sesp import __version__, num_threads
from .dispersion import disperse
from .overlap import distance, overlaps
from .packing import pack
from .pairwise import pairwise
from .scene import PRESETS
from .shape import Shape

RSA_DISK_LIMIT = 0.547069
QUANTITIES = ("area", "A_ex", "RSA coverage", "φ_J", "φ_RLP", "φ_RCP", "z")
#: how each quantity's error is expressed
ERROR_KIND = {
    "area": "relative",
    "A_ex": "relative",
    "RSA coverage": "absolute (φ)",
    "φ_J": "absolute (φ)",
    "φ_RLP": "absolute (φ)",
    "φ_RCP": "absolute (φ)",
    "z": "absolute (contacts)",
}

#: sizes of each measurement; ``smoke`` exists for the tests
SCALES = {
    "smoke": dict(
        near_pairs=5_000,
        preset_cap=32_768,
        area_tols=[1e-2, 1e-3],
        pair_sizes=[32_768, 65_536],
        pair_seeds=2,
        tol_samples=65_536,
        rsa_box=10.0,
        rsa_budgets=[1e2, 1e3],
        rsa_seeds=2,
        disks=12,
        disk_seeds=2,
        semis=0,
        semi_seeds=0,
        knob_values=1,
        overdamped=False,
    ),
    "quick": dict(
        near_pairs=50_000,
        preset_cap=10**9,
        area_tols=[1e-2, 1e-3, 1e-4, 1e-5],
        pair_sizes=[32_768, 100_000, 300_000, 1_000_000],
        pair_seeds=4,
        tol_samples=500_000,
        rsa_box=15.0,
        rsa_budgets=[1e3, 1e4, 1e5, 1e6],
        rsa_seeds=4,
        disks=32,
        disk_seeds=8,
        semis=0,
        semi_seeds=0,
        knob_values=3,
        overdamped=True,
    ),
    "full": dict(
        near_pairs=100_000,
        preset_cap=10**9,
        area_tols=[1e-2, 1e-3, 1e-4, 3e-5, 1e-5, 3e-6],
        pair_sizes=[32_768, 100_000, 300_000, 1_000_000, 3_000_000, 10_000_000],
        pair_seeds=4,
        tol_samples=2_000_000,
        rsa_box=25.0,
        rsa_budgets=[1e3, 1e4, 1e5, 1e6, 1e7],
        rsa_seeds=4,
        disks=64,
        disk_seeds=8,
        semis=32,
        semi_seeds=3,
        knob_values=3,
        overdamped=True,
    ),
}

#: packing knobs, loosest first (the middle value is pack's default)
PACK_KNOBS = {
    "phi_step": [0.04, 0.02, 0.01],
    "precision": [4e-3, 1e-3, 2.5e-4],
    "tolerance": [1e-3, 1e-4, 1e-5],
    "dt_factor": [1.5, 1.0, 0.5],
    "rcp_overlap": [0.1, 0.05, 0.02],
    "search_tolerance": [1e-2, 1e-3, 1e-4],
    "relaxer": ["fire"],
}
#: :func:`sesp.pack`'s own defaults of those knobs (what "the defaults" means here)
PACK_DEFAULTS = {k: inspect.signature(pack).parameters[k].default for k in PACK_KNOBS}
#: the converged value of each knob: each curve's reference is the defaults with that
#: knob here (rcp_overlap: the definition; relaxer: the paper's overdamped dynamics),
#: the presets' reference every knob here at once
PACK_REFERENCE = {
    "phi_step": 0.005,
    "precision": 6.25e-5,
    "tolerance": 1e-5,
    "dt_factor": 0.5,
    "rcp_overlap": 0.05,
    "search_tolerance": 1e-4,
    "relaxer": "overdamped",
}
#: the preset keys that act on a packing
PACK_PRESET_KEYS = ("phi_step", "precision", "tolerance", "search_tolerance", "dt_factor")
#: the presets' converged reference keeps their own (the default) relaxer: overdamped
#: costs ~30-65x
PRESET_REFERENCE = PACK_REFERENCE | {"relaxer": PACK_DEFAULTS["relaxer"]}


def _row(quantity, knob, value, error, stderr, seconds, case, reference=False):
    return {
        "quantity": quantity,
        "knob": knob,
        "value": str(value),
        "case": case,
        "reference": reference,
        "error": float(error),
        "error_stderr": float(stderr),
        "seconds": float(seconds),
    }


def _polar_length(n: float, psi: float, points: int = 1_000_000) -> float:
    """Length of the centre line of polar aperture ``psi`` (A = 1, m = n)."""
    phi = np.linspace(psi / 2, 2 * math.pi - psi / 2, points)
    r = (np.abs(np.cos(phi)) ** n + np.abs(np.sin(phi)) ** n) ** (-1 / n)
    x, y = r * np.cos(phi), r * np.sin(phi)
    return float(np.hypot(np.diff(x), np.diff(y)).sum())


def measure_area(sc) -> list[dict]:
    """Shape tolerance → worst relative area error against the Steiner formula over
    n ∈ {2, 3, 4}, ψ ∈ {0, π/2, π, 3π/2}, t ∈ {0.05, 0.1}; seconds: ``near_pairs``
    overlap tests of n = 2, ψ = π, t = 0.1 pairs within 0.05 of contact (best of 3), the
    tests a packing's contacts make. (Pairwise Monte Carlo barely notices the tolerance:
    its placements are mostly decided by the bounding capsules; see the A_ex panel.)"""
    grid = [(n, p, t) for n in (2, 3, 4) for p in (0, 0.5, 1, 1.5) for t in (0.05, 0.1)]
    lengths = {(n, p): _polar_length(n, p * math.pi) for n in (2, 3, 4) for p in (0, 0.5, 1, 1.5)}
    probe = Shape.sesp(2, math.pi, 0.1, tolerance=1e-4)
    reach = 2 * probe.bounding_radius
    rng = np.random.default_rng(0)
    k = 40 * sc["near_pairs"]
    poses = np.column_stack(
        [rng.uniform(-reach, reach, k), rng.uniform(-reach, reach, k), rng.uniform(0, 6.3, k)]
    )
    poses = poses[np.abs(distance(probe, (0, 0, 0), probe, poses)) < 0.05][: sc["near_pairs"]]
    rows = []
    for tol in sc["area_tols"]:
        worst = 0.0
        for n, p, t in grid:
            exact = t * lengths[n, p] + (math.pi * t * t / 4 if p > 0 else 0.0)
            s = Shape.sesp(n, p * math.pi, t, tolerance=tol)
            worst = max(worst, abs(s.area - exact) / exact)
        s = Shape.sesp(2, math.pi, 0.1, tolerance=tol)
        sec = math.inf
        for _ in range(3):
            t0 = time.perf_counter()
            overlaps(s, (0, 0, 0), s, poses)
            sec = min(sec, time.perf_counter() - t0)
        rows.append(_row("area", "shape tolerance", f"{tol:g}", worst, 0.0, sec, "n ≤ 4 grid"))
    return rows


def _ring_runs(samples: int, seeds: int, sampler: str = "random") -> tuple[float, float, float]:
    """(RMS relative error, mean relative stderr, mean seconds) of the closed ring's A_ex
    (t = 0.1) against its exact π(2 + t)² over ``seeds`` runs."""
    t = 0.1
    ring = Shape.sesp(2, 0.0, t)
    exact = math.pi * (2 + t) ** 2
    runs = [
        pairwise(ring, samples, seed=s, keep="none", sampler=sampler, progress=False)
        for s in range(seeds)
    ]
    dev = np.array([r.excluded_area / exact - 1 for r in runs])
    se = float(np.mean([r.excluded_area_stderr for r in runs])) / exact
    return math.sqrt(float(np.mean(dev**2))), se, float(np.mean([r.seconds for r in runs]))


def measure_excluded_area(sc) -> list[dict]:
    """Samples per sampler → RMS relative error of the ring's A_ex over seeds; shape
    tolerance → the semicircle's bias against tolerance 1e-7 on the same placements."""
    rows = []
    for sampler in ("random", "stratified"):
        for k in sc["pair_sizes"]:
            rms, se, sec = _ring_runs(k, sc["pair_seeds"], sampler)
            rows.append(_row("A_ex", f"samples ({sampler})", k, rms, se, sec, "ring n=2 ψ=0"))
    k = sc["tol_samples"]

    def verdicts(shape):
        r = pairwise(shape, k, seed=3, keep="all", progress=False)
        return r, r.table["overlap"].to_numpy()

    ref, o_ref = verdicts(Shape.sesp(2, math.pi, 0.1, tolerance=1e-7))
    for tol in sc["area_tols"]:
        shape = Shape.sesp(2, math.pi, 0.1, tolerance=tol)
        r, o = verdicts(shape)
        changed = int(np.count_nonzero(o != o_ref))
        bias = abs(r.excluded_area - ref.excluded_area) / ref.excluded_area
        se = r.square_area * math.sqrt(changed) / k / ref.excluded_area
        sec = pairwise(shape, k, seed=4, keep="none", progress=False).seconds
        rows.append(_row("A_ex", "shape tolerance", f"{tol:g}", bias, se, sec, "n=2 ψ=π"))
    return rows


def _rsa_runs(box: float, max_failures: int, seeds: int) -> tuple[float, float, float]:
    """(|mean φ at stop − 0.547069|, its stderr over seeds, mean seconds) of RSA of
    disks of radius 0.5 in a periodic square of side ``box``."""
    runs = [
        disperse(Shape.disk(0.5), box, max_failures=int(max_failures), seed=s, progress=False)
        for s in range(seeds)
    ]
    phi = np.array([c.packing_fraction for c in runs])
    se = phi.std(ddof=1) / math.sqrt(len(phi)) if len(phi) > 1 else 0.0
    sec = float(np.mean([c.provenance["seconds"] for c in runs]))
    return abs(float(phi.mean()) - RSA_DISK_LIMIT), float(se), sec


def measure_rsa(sc) -> list[dict]:
    """Failure budget → |mean φ at stop − 0.547069| for disks of radius 0.5."""
    case = f"disks L={sc['rsa_box']:g}"
    rows = []
    for f in sc["rsa_budgets"]:
        err, se, sec = _rsa_runs(sc["rsa_box"], f, sc["rsa_seeds"])
        rows.append(_row("RSA coverage", "max_failures", f"{f:.0e}", err, se, sec, case))
    return rows


def _packing_case(kind: str, n: int):
    if kind == "disks":
        return [Shape.disk(0.5), Shape.disk(0.7)], [n // 2, n - n // 2], "bidisperse disks"
    return [Shape.sesp(2, math.pi, 0.2)], [n], "semicircles t=0.2"


def _pack_values(shapes, counts, seed, knobs) -> dict:
    run = pack(shapes, counts, seed=seed, progress=False, **knobs)
    return {
        "φ_J": run.onset,
        "φ_RLP": run.rlp,
        "φ_RCP": run.rcp,
        "z": run.value_at(run.onset),
        "seconds": run.parameters["seconds"],
    }


def _nanmean(xs) -> float:
    """Mean of the finite values; NaN (quietly) when there is none (e.g. φ_RLP of
    arcs whose rigid cluster never spanned)."""
    a = np.asarray(xs, dtype=float)
    a = a[np.isfinite(a)]
    return float(a.mean()) if len(a) else math.nan


def _paired(runs, ref, quantity):
    d = np.array([a[quantity] - b[quantity] for a, b in zip(runs, ref, strict=True)])
    d = d[np.isfinite(d)]
    if not len(d):
        return math.nan, math.nan
    se = d.std(ddof=1) / math.sqrt(len(d)) if len(d) > 1 else 0.0
    return abs(float(d.mean())), float(se)


def _pack_jobs(sc, kind: str) -> dict[str, list]:
    """The knobs measured on ``kind``, each with the values run (reference included)."""
    skip = {"search_tolerance"} if kind == "disks" else {"relaxer"}
    if not sc["overdamped"]:
        skip.add("relaxer")
    # overdamped relaxation of semicircles is ~40-65x slower than FIRE (see
    # docs/accuracy_packing.md): the relaxer is measured on disks only
    knobs = {k: v for k, v in PACK_KNOBS.items() if k not in skip}
    if sc["knob_values"] == 1:
        knobs = {k: v[:1] for k, v in list(knobs.items())[:2]}
    return {
        k: sorted({*vs, PACK_DEFAULTS[k], PACK_REFERENCE[k]}, key=str) for k, vs in knobs.items()
    }


def _pack_size(sc, kind: str) -> tuple[int, int]:
    return (sc["disks"], sc["disk_seeds"]) if kind == "disks" else (sc["semis"], sc["semi_seeds"])


def _pack_settings(sc, kind: str, presets: dict[str, dict]) -> list[dict]:
    """Every distinct setting run on ``kind``: the knob values, the presets' reference
    and the presets (duplicates run once)."""
    out = [PACK_DEFAULTS | {k: v} for k, vs in _pack_jobs(sc, kind).items() for v in vs]
    out += [PRESET_REFERENCE] + [PACK_DEFAULTS | p for p in presets.values()]
    unique: list[dict] = []
    for s in out:
        if s not in unique:
            unique.append(s)
    return unique


def measure_packing(sc, kind: str, presets: dict[str, dict], tick) -> tuple[list, dict]:
    """Each packing knob one at a time away from the defaults against the defaults with
    that knob converged, and each preset against every knob converged at once; the same
    seeds throughout, errors as mean paired differences."""
    n, seeds = _pack_size(sc, kind)
    shapes, counts, case = _packing_case(kind, n)
    done: list[tuple[dict, list]] = []

    def runs(knobs: dict) -> list[dict]:
        for k, r in done:
            if k == knobs:
                return r
        r = []
        for s in range(seeds):
            r.append(_pack_values(shapes, counts, s, knobs))
            tick()
        done.append((knobs, r))
        return r

    quantities = ("φ_J", "φ_RLP", "φ_RCP", "z")
    rows = []
    for knob, values in _pack_jobs(sc, kind).items():
        ref = runs(PACK_DEFAULTS | {knob: PACK_REFERENCE[knob]})
        for v in values:
            rs = runs(PACK_DEFAULTS | {knob: v})
            sec = float(np.mean([r["seconds"] for r in rs]))
            for q in quantities:
                e, se = _paired(rs, ref, q)
                rows.append(_row(q, knob, v, e, se, sec, case, v == PACK_REFERENCE[knob]))
    ref = runs(PRESET_REFERENCE)
    measured = {}
    for name, kn in presets.items():
        rs = runs(PACK_DEFAULTS | kn)
        measured[name] = {q: _paired(rs, ref, q) for q in quantities}
        measured[name]["seconds"] = float(np.mean([r["seconds"] for r in rs]))
    measured["reference"] = {q: _nanmean([r[q] for r in ref]) for q in quantities}
    measured["reference"]["seconds"] = float(np.mean([r["seconds"] for r in ref]))
    return rows, measured


def measure_presets(sc) -> list[dict]:
    """Each preset's pairwise and RSA knobs on the ring and the disks (errors as above)."""
    out = []
    for name, p in PRESETS.items():
        a_err, _, a_sec = _ring_runs(min(p["samples"], sc["preset_cap"]), 2)
        f = min(p["max_failures"], sc["preset_cap"])
        r_err, _, r_sec = _rsa_runs(sc["rsa_box"], f, sc["rsa_seeds"])
        out.append(
            {
                "preset": name,
                "A_ex error": a_err,
                "A_ex seconds": a_sec,
                "RSA error": r_err,
                "RSA seconds": r_sec,
            }
        )
    return out


def _machine() -> dict:
    cpu = platform.processor() or platform.machine()
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    return {
        "machine": f"{platform.machine()} {cpu}",
        "cores": os.cpu_count() or 0,
        "threads": num_threads(),
        "sesp_version": __version__,
        "date": datetime.date.today().isoformat(),
    }


#: the error each preset aims at, in each quantity's own units (ERROR_KIND)
TARGETS = {"fast": 1e-2, "default": 3e-3, "publication": 1e-3}
#: the preset key behind each measured knob
PRESET_KEY = {"samples (random)": "samples", "max_failures": "max_failures"} | {
    k: k for k in PACK_PRESET_KEYS
}


def _suggest(rows: pl.DataFrame, quantity: str, knob: str, case: str, target: float) -> str:
    """The cheapest measured value of ``knob`` whose error on ``quantity`` in ``case``
    is within ``target`` (error + 2σ), the reference itself excluded; '—' if none is."""
    t = rows.filter(
        (pl.col("quantity") == quantity)
        & (pl.col("knob") == knob)
        & (pl.col("case") == case)
        & ~pl.col("reference")
        & (pl.col("error") + 2 * pl.col("error_stderr") <= target)
    ).sort("seconds")
    return t["value"][0] if len(t) else "—"


def report(out: str | Path = "docs", scale: str = "full", progress: bool = True) -> dict:
    """Measure every accuracy knob and the presets; write ``accuracy.md``,
    ``accuracy.png`` and ``accuracy.parquet`` into ``out``. ``scale``: ``"full"``
    (≤ 30 min on 2 cores), ``"quick"`` (≤ 5 min) or ``"smoke"`` (seconds, for tests).

    Ctrl-C stops after the current measurement and writes what was finished.
    Returns {"rows": DataFrame, "presets": list, "packing": per case the presets' errors,
    "seconds": float, "interrupted": bool}.
    """
    if scale not in SCALES:
        raise ValueError(f"scale = {scale!r} must be one of {tuple(SCALES)}")
    sc = SCALES[scale]
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rows: list[dict] = []
    presets: list[dict] = []
    packing: dict[str, dict] = {}
    settings = {name: {k: p[k] for k in PACK_PRESET_KEYS} for name, p in PRESETS.items()}
    kinds = ["disks"] + (["semis"] if sc["semis"] else [])
    n_pack = sum(_pack_size(sc, k)[1] * len(_pack_settings(sc, k, settings)) for k in kinds)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=4 + n_pack, unit="run", desc="accuracy")

    def tick(k: int = 1) -> None:
        if bar is not None:
            bar.update(k)

    interrupted = False
    try:
        for step in (measure_area, measure_excluded_area, measure_rsa):
            rows += step(sc)
            tick()
        presets = measure_presets(sc)
        tick()
        for kind in kinds:
            r, m = measure_packing(sc, kind, settings, tick)
            rows += r
            packing[kind] = m
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if bar is not None:
            bar.close()
    seconds = time.perf_counter() - t0
    meta = _machine()
    table = pl.DataFrame(rows) if rows else pl.DataFrame(schema={"quantity": pl.Utf8})
    if rows:
        table = table.with_columns(**{k: pl.lit(v) for k, v in meta.items()})
    table.write_parquet(out / "accuracy.parquet")
    if rows:
        _plot(table, out / "accuracy.png")
    (out / "accuracy.md").write_text(
        _markdown(table, presets, packing, meta, scale, seconds, interrupted)
    )
    return {
        "rows": table,
        "presets": presets,
        "packing": packing,
        "seconds": seconds,
        "interrupted": interrupted,
    }


def _plot(table: pl.DataFrame, path: Path) -> None:
    """Row 1: area, A_ex, RSA; then one row per packing case: φ_J, φ_RLP, φ_RCP, z."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pack_q = QUANTITIES[3:]
    cases = list(dict.fromkeys(table.filter(pl.col("quantity").is_in(pack_q))["case"]))
    panels = [(q, None) for q in QUANTITIES[:3]] + [None]
    panels += [(q, c) for c in cases for q in pack_q]
    rows = math.ceil(len(panels) / 4)
    fig, axes = plt.subplots(rows, 4, figsize=(18, 4.3 * rows), squeeze=False)
    knobs = list(dict.fromkeys(table["knob"]))
    colour = {k: f"C{i % 10}" for i, k in enumerate(knobs)}
    for ax, panel in zip(axes.flat, panels, strict=False):
        if panel is None:
            ax.axis("off")
            ax.text(
                0,
                0.5,
                "Error against an analytic or converged reference\n"
                "vs the seconds it took (log-log): one curve per\n"
                "knob, points labelled by its value, bars: standard\n"
                "error over seeds. (ref): a curve's converged\n"
                "reference, error 0, drawn at the panel's floor.\n"
                "area: seconds of the near-contact overlap tests.",
                fontsize=9,
                va="center",
            )
            continue
        q, case = panel
        t = table.filter(pl.col("quantity") == q)
        if case is not None:
            t = t.filter(pl.col("case") == case)
        floor = 1e-7 if ERROR_KIND[q] == "relative" else 1e-6
        for (knob, _), g in t.group_by(["knob", "case"], maintain_order=True):
            g = g.sort("seconds")
            y = np.maximum(g["error"].to_numpy(), floor)
            se = np.nan_to_num(g["error_stderr"].to_numpy())
            ax.errorbar(
                g["seconds"].to_numpy(),
                y,
                yerr=[np.minimum(se, y - floor / 2), se],
                marker="o",
                ms=3,
                capsize=2,
                color=colour[knob],
                label=f"{knob}" + (f" ({g['case'][0]})" if case is None and q == "A_ex" else ""),
            )
            for x, yy, v, ref in zip(g["seconds"], y, g["value"], g["reference"], strict=True):
                ax.annotate(
                    v + (" (ref)" if ref else ""),
                    (x, yy),
                    fontsize=6,
                    xytext=(2, 2),
                    textcoords="offset points",
                )
        xs = t["seconds"].to_numpy()
        if len(xs) and xs.max() > 3 * xs.min():
            ax.set_xscale("log")
        else:  # a knob that costs (almost) no time: a log axis would only show noise
            ax.ticklabel_format(axis="x", style="sci", scilimits=(-2, 2))
        ax.set_yscale("log")
        ax.set_title(q if case is None else f"{q}, {case}", fontsize=10)
        ax.set_xlabel("seconds per run")
        ax.set_ylabel(f"error, {ERROR_KIND[q]}")
        if len(t) and np.isfinite(t["error"].to_numpy()).any():
            ax.set_ylim(floor / 2, None)
            ax.legend(fontsize=6)
        else:
            why = "no rigid cluster spanned\nbefore RCP (hypostatic)" if q == "φ_RLP" else ""
            ax.text(0.5, 0.5, f"no value measured\n{why}", ha="center", transform=ax.transAxes)
    for ax in list(axes.flat)[len(panels) :]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def _fmt(x: float) -> str:
    return "—" if not math.isfinite(x) else f"{x:.2g}"


def _markdown(table, presets, packing, meta, scale, seconds, interrupted) -> str:
    cmd = "sesp bench accuracy" + ("" if scale == "full" else f" --{scale}")
    lines = [
        "# What accuracy costs in time",
        "",
        f"Regenerated by `{cmd}` in {seconds / 60:.1f} min on {meta['machine']} "
        f"({meta['cores']} cores, {meta['threads']} threads), sesp {meta['sesp_version']}, "
        f"{meta['date']}." + (" **Interrupted: partial.**" if interrupted else ""),
        "",
        "Seconds are absolute wall times on that machine: compare them with each other "
        "(their ratios are the stable part); errors do not depend on the machine. Every "
        "point is in `accuracy.parquet` with the machine and version. References: see "
        "`python -c 'import sesp.accuracy as a; help(a)'`: the Steiner formula (area), the "
        "ring's exact π(2+t)² (A_ex), tolerance 1e-7 on the same placements (A_ex vs "
        "tolerance), 0.547069 (RSA of disks), a converged packing of the same seeds "
        "(φ_J, φ_RLP, φ_RCP, z).",
        "",
        "![error vs time](accuracy.png)",
        "",
    ]
    if len(table) and "knob" in table.columns:
        lines += ["## Every point", ""]
        lines += [
            "| quantity | knob | value | case | error | ± | seconds |",
            "|---|---|---|---|---|---|---|",
        ]
        for r in table.iter_rows(named=True):
            lines.append(
                f"| {r['quantity']} | {r['knob']} | {r['value']} | {r['case']} | "
                f"{_fmt(r['error'])} | {_fmt(r['error_stderr'])} | {r['seconds']:.3g} |"
            )
        lines += [
            "",
            "## Settings the curves suggest, and the presets",
            "",
            "Each preset aims at an error: "
            + ", ".join(f"{k} {v:g}" for k, v in TARGETS.items())
            + " (in each quantity's units above). A cell is the cheapest measured value "
            "whose error + 2σ is within that target, the reference excluded ('—': none "
            "is, so trajectory noise or the measured range hides the knob's effect), then "
            "`→` the preset's own value where a preset sets that knob.",
            "",
            "| quantity | knob | case | "
            + " | ".join(f"{k} ({v:g})" for k, v in TARGETS.items())
            + " |",
            "|---|---|---|---|---|---|",
        ]
        groups = table.group_by(["quantity", "knob", "case"], maintain_order=True)
        for (q, knob, case), _ in groups:
            cells = []
            for name, x in TARGETS.items():
                cell = _suggest(table, q, knob, case, x)
                if knob in PRESET_KEY:
                    cell += f" → {PRESETS[name][PRESET_KEY[knob]]:g}"
                cells.append(cell)
            lines.append(f"| {q} | {knob} | {case} | " + " | ".join(cells) + " |")
    if presets:
        lines += [
            "",
            "## The presets (`sesp.Scene(preset=...)`), measured",
            "",
            "| preset | "
            + " | ".join(f"{k}" for k in PRESETS["default"])
            + " | A_ex error (ring) | s | RSA coverage error | s |",
            "|---|" + "---|" * (len(PRESETS["default"]) + 4),
        ]
        for p in presets:
            knobs = " | ".join(f"{v:g}" for v in PRESETS[p["preset"]].values())
            lines.append(
                f"| {p['preset']} | {knobs} | {_fmt(p['A_ex error'])} | "
                f"{p['A_ex seconds']:.3g} | {_fmt(p['RSA error'])} | {p['RSA seconds']:.3g} |"
            )
    for kind, m in packing.items():
        ref = m["reference"]
        label = _packing_case(kind, 2)[2]
        lines += [
            "",
            f"### Packing presets on {label}",
            "",
            "Errors: mean paired difference from the reference ± its standard error over "
            "seeds (the trajectory noise a finite packing carries). Converged reference, "
            "every knob at its converged value with FIRE (means over seeds): "
            f"φ_J = {ref['φ_J']:.4f}, φ_RLP = "
            f"{ref['φ_RLP']:.4f}, φ_RCP = {ref['φ_RCP']:.4f}, z = {ref['z']:.3f}, "
            f"{ref['seconds']:.2f} s per run.",
            "",
            "| preset | φ_J error | φ_RLP error | φ_RCP error | z error | seconds "
            "| time / default |",
            "|---|---|---|---|---|---|---|",
        ]
        for name in PRESETS:
            r = m[name]
            cells = " | ".join(f"{_fmt(r[q][0])} ± {_fmt(r[q][1])}" for q in QUANTITIES[3:])
            lines.append(
                f"| {name} | {cells} | {r['seconds']:.3g} | "
                f"{r['seconds'] / m['default']['seconds']:.2f} |"
            )
    lines.append("")
    return "\n".join(lines)
