"""Structure analysis: g(r), SODA tables, and the decomposed SODA maps.

All distances are between the body-frame origins (for SeSPs the centres of curvature),
in units of the curve's half-width. Neighbour searches and per-pixel sums run in Rust;
here they are normalised and turned into Polars tables.

Orientation map (per pixel, over the SODA points within ``radius`` of its centre):
    hue = circular mean of dtheta; saturation = 1 - min(sigma / sigma_u, 1), with
    sigma = sqrt(-2 ln R) the circular standard deviation (scipy.stats.circstd's
    definition; R is the mean resultant length) and sigma_u the same quantity for m
    uniformly random angles, whose expected R is sqrt(pi / (4 m)) (Rayleigh). So a pixel
    whose neighbours agree is fully saturated, one whose neighbours are as spread as
    random angles is grey. Pixels with fewer than 2 points have saturation 0.
Density map: number of SODA points within ``radius`` of each pixel centre over its mean
    across the map (n / n_mean).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import polars as pl

from . import _convert, _sesp
from .configuration import Configuration
from .errors import ParameterError
from .pairwise import PairResult


def _frames(data) -> list[Configuration]:
    if isinstance(data, Configuration):
        return [data]
    if isinstance(data, Sequence) and data and all(isinstance(c, Configuration) for c in data):
        return list(data)
    raise ParameterError("data must be a Configuration, a list of them, or a PairResult")


def _default_r_max(frames: list[Configuration]) -> float:
    reach = 2 * max(s.bounding_radius for c in frames for s in c.shapes)
    return min(min(min(c.box) for c in frames) / 2, 5 * reach)


def gofr(data, r_max: float | None = None, bins: int = 100) -> pl.DataFrame:
    """Radial distribution function of the centres of curvature, g -> 1 at large r.

    ``data``: a :class:`Configuration` or a list of them (frames; g is their mean and
    ``stderr`` the standard error across frames, NaN for one frame), or a
    :class:`PairResult` (the allowed fraction of pair placements by distance, which is
    the pair's g(r) at infinite dilution; ``r_max`` is then its reach and ``bins`` must
    divide 960 unless every sample was kept). Columns ``r_lo, r_hi, r, g, stderr``.

    Normalised per frame by N (N - 1) / A times the shell area, i.e. freud's
    ``RDF(..., normalization_mode="finite_size")``.
    """
    if isinstance(data, PairResult):
        t = data.allowed_fraction_by_radius(bins)
        return t.select("r_lo", "r_hi", "r", pl.col("allowed_fraction").alias("g"), "stderr")
    frames = _frames(data)
    b = _convert.count("bins", bins)
    r_max = _default_r_max(frames) if r_max is None else _convert.real("r_max", r_max)
    edges = np.linspace(0.0, r_max, b + 1)
    shell = math.pi * (edges[1:] ** 2 - edges[:-1] ** 2)
    gs = []
    for c in frames:
        h = _sesp.distance_histogram(c.poses, c.box, r_max, b).astype(np.float64)
        n = c.n
        if n < 2:
            raise ParameterError(f"data has a frame with {n} particle(s); g(r) needs >= 2")
        gs.append(h / (n * (n - 1) / c.box_area * shell))
    g = np.mean(gs, axis=0)
    err = np.std(gs, axis=0, ddof=1) / math.sqrt(len(gs)) if len(gs) > 1 else np.full(b, np.nan)
    return pl.DataFrame(
        {
            "r_lo": edges[:-1],
            "r_hi": edges[1:],
            "r": 0.5 * (edges[:-1] + edges[1:]),
            "g": g,
            "stderr": err,
        }
    )


def soda(data, r_max: float | None = None) -> pl.DataFrame:
    """SODA table: for every ordered pair (i, j) within ``r_max`` of each other, j's
    origin in i's body frame (``x, y``) and ``dtheta`` = theta_j - theta_i in [0, 2 pi).

    ``data``: a Configuration, a list of them (a ``frame`` column is added), or a
    PairResult (its allowed placements within r_max; needs keep="allowed" or "all").
    ``r_max`` defaults to 1.5 times the contact range (three times the largest bounding
    radius): the touching neighbours and the next ones out; at most half the shortest
    box side.
    """
    if isinstance(data, PairResult):
        if data.table is None:
            raise ParameterError("data is a PairResult run with keep='none': no samples kept")
        rm = data.reach if r_max is None else _convert.real("r_max", r_max)
        t = data.table.filter(~pl.col("overlap"))
        return t.filter(pl.col("x") ** 2 + pl.col("y") ** 2 < rm * rm).select("x", "y", "dtheta")
    frames = _frames(data)
    if r_max is None:
        r_max = min(
            3 * max(s.bounding_radius for c in frames for s in c.shapes),
            0.5 * min(min(c.box) for c in frames),
        )
    r_max = _convert.real("r_max", r_max)
    parts = []
    for k, c in enumerate(frames):
        d = _sesp.soda(c.poses, c.box, r_max)
        t = pl.DataFrame(d)
        if len(frames) > 1:
            t = t.with_columns(pl.lit(k).alias("frame"))
        parts.append(t)
    return pl.concat(parts)


@dataclass(frozen=True)
class SodaMap:
    """A map over ``extent`` = (x0, x1, y0, y1): ``values`` is (rows = y, columns = x)
    with row 0 at y0; ``radius`` is the averaging radius."""

    values: np.ndarray
    extent: tuple[float, float, float, float]
    radius: float
    kind: str
    saturation: np.ndarray | None = None
    count: np.ndarray | None = None


def _sums(table: pl.DataFrame, extent, pixels, radius):
    if not isinstance(table, pl.DataFrame) or not {"x", "y", "dtheta"} <= set(table.columns):
        raise ParameterError("soda must be a SODA table (columns x, y, dtheta)")
    x = table["x"].to_numpy().astype(np.float64)
    y = table["y"].to_numpy().astype(np.float64)
    t = table["dtheta"].to_numpy().astype(np.float64)
    if extent is None:
        half = float(max(np.abs(x).max(initial=0), np.abs(y).max(initial=0))) or 1.0
        extent = (-half, half, -half, half)
    extent = tuple(float(v) for v in extent)
    if isinstance(pixels, int | np.integer):
        nx = ny = _convert.count("pixels", pixels)
    else:
        nx, ny = (_convert.count("pixels", p) for p in pixels)
    radius = (extent[1] - extent[0]) / 40 if radius is None else _convert.real("radius", radius)
    n, c, s = _sesp.soda_maps(x, y, t, list(extent), nx, ny, radius)
    return extent, radius, n.astype(np.float64), c, s


def orientation_map(soda, extent=None, pixels=400, radius=None) -> SodaMap:
    """Per pixel, the circular mean of dtheta (``values``, in [0, 2 pi)) and the
    saturation 1 - min(sigma / sigma_u, 1) of the SODA points within ``radius``
    (module docs). ``pixels`` is n or (nx, ny); ``extent`` defaults to a square holding
    every point; ``radius`` to 1/40 of the extent's width."""
    extent, radius, n, c, s = _sums(soda, extent, pixels, radius)
    with np.errstate(invalid="ignore", divide="ignore"):
        big_r = np.hypot(c, s) / n
        sigma = np.sqrt(-2 * np.log(np.clip(big_r, 1e-300, 1.0)))
        sigma_u = np.sqrt(-2 * np.log(np.sqrt(math.pi / (4 * n))))
        sat = 1 - np.minimum(sigma / sigma_u, 1.0)
    sat = np.where(n >= 2, sat, 0.0)
    hue = np.where(n >= 1, np.mod(np.arctan2(s, c), 2 * math.pi), 0.0)
    return SodaMap(hue, extent, radius, "orientation", saturation=sat, count=n)


def density_map(soda, extent=None, pixels=400, radius=None) -> SodaMap:
    """Per pixel, the number of SODA points within ``radius`` over its mean across the
    map (n / n_mean; the map's mean is 1). Arguments as :func:`orientation_map`; a wide
    ``extent`` gives the paper's zoomed-out map with the second-order contact peaks."""
    extent, radius, n, _, _ = _sums(soda, extent, pixels, radius)
    mean = n.mean()
    if mean == 0:
        raise ParameterError("soda has no points inside extent: nothing to map")
    return SodaMap(n / mean, extent, radius, "density", count=n)


def rcm(run, excluded_area=None, samples: int = 1_000_000, seed: int = 0) -> pl.DataFrame:
    """The Random Contact Model view of a packing run: contacts per particle z against
    ρ·⟨A_ex⟩ at every increment (the model's line is z = ρ·⟨A_ex⟩).

    ⟨A_ex⟩ = Σ_ab x_a x_b A_ex(a, b) over the run's species fractions x_a. Pass it as a
    number or a :class:`~sesp.PairResult` (one shape), or leave it None to measure it
    here by pairwise Monte Carlo (``samples`` per species pair, ``seed``).

    Returns a Polars table: ``phi, number_density, excluded_area, rho_aex, z,
    z_nonrattler, is_onset, is_rlp, is_rcp`` (the flags mark the run's transitions)."""
    from .pairwise import pairwise

    shapes = run.frames["start"].shapes
    counts = np.asarray(run.parameters["counts"], dtype=float)
    x = counts / counts.sum()
    if excluded_area is None:
        aex = 0.0
        for a, sa in enumerate(shapes):
            for b, sb in enumerate(shapes):
                if x[a] == 0 or x[b] == 0 or b < a:
                    continue
                value = pairwise(sa, samples, seed=seed, other=sb, progress=False).excluded_area
                aex += (1 if a == b else 2) * x[a] * x[b] * value
    elif isinstance(excluded_area, PairResult):
        aex = excluded_area.excluded_area
    else:
        aex = _convert.real("excluded_area", excluded_area)
        if not aex > 0:
            raise ParameterError(f"excluded_area = {aex!r} must be > 0")
    t = run.table

    def at(phi):
        return (pl.col("phi") - phi).abs() < 1e-12 if math.isfinite(phi) else pl.lit(False)

    return t.select(
        "phi",
        "number_density",
        pl.lit(float(aex)).alias("excluded_area"),
        (pl.col("number_density") * aex).alias("rho_aex"),
        "z",
        "z_nonrattler",
        at(run.onset).alias("is_onset"),
        at(run.rlp).alias("is_rlp"),
        at(run.rcp).alias("is_rcp"),
    )


def critical_fractions(runs) -> pl.DataFrame:
    """φ_RLP, the pressure onset and φ_RCP per shape from packing runs (replicas of one
    shape are averaged): a Polars table ``n, psi, thickness, replicas, rlp, rlp_stderr,
    rlp_replicas, onset, onset_stderr, rcp, rcp_stderr`` sorted by ψ then n. ``rlp`` is
    the mean over the replicas where a rigid cluster spanned (``rlp_replicas`` of them;
    NaN where none did). Runs must be of a single SeSP shape each."""
    groups: dict[tuple, list] = {}
    for run in runs:
        shapes = run.frames["start"].shapes
        if len(shapes) != 1 or shapes[0].to_dict()["kind"] != "sesp":
            raise ParameterError("critical_fractions takes runs of one SeSP shape each")
        d = shapes[0].to_dict()
        groups.setdefault((d["n"], d["psi"], d["thickness"]), []).append(run)

    def mean_err(values):
        v = np.array([x for x in values if math.isfinite(x)])
        if len(v) == 0:
            return math.nan, math.nan, 0
        err = v.std(ddof=1) / math.sqrt(len(v)) if len(v) > 1 else math.nan
        return float(v.mean()), float(err), len(v)

    rows = []
    for (n, psi, t), rs in groups.items():
        rlp = mean_err([r.rlp for r in rs])
        onset = mean_err([r.onset for r in rs])
        rcp = mean_err([r.rcp for r in rs])
        rows.append(
            {
                "n": n,
                "psi": psi,
                "thickness": t,
                "replicas": len(rs),
                "rlp": rlp[0],
                "rlp_stderr": rlp[1],
                "rlp_replicas": rlp[2],
                "onset": onset[0],
                "onset_stderr": onset[1],
                "rcp": rcp[0],
                "rcp_stderr": rcp[1],
            }
        )
    if not rows:
        raise ParameterError("critical_fractions needs at least one packing run")
    return pl.DataFrame(rows).sort("psi", "n")
