"""Pairwise Monte Carlo: the excluded area and the map of allowed pair configurations.

One particle is fixed at the origin of its body frame; a second (the same shape, or
``other``) is placed at random: its origin uniform in the square [-h, h]^2 and its
angle uniform in [0, 2*pi), both in the first particle's frame. The fraction of
placements that overlap times (2h)^2 is the excluded area A_ex, the number behind the
Random Contact Model. The sampling runs in Rust (rayon, GIL released); the same seed
gives the same result for any thread count.

    >>> import sesp
    >>> r = sesp.pairwise(sesp.Shape.sesp(2, "180deg"), 100_000, keep="none")
    >>> round(r.excluded_area, 1)  # doctest: +SKIP
    6.1
"""

from __future__ import annotations

import math
import numbers
import time
from pathlib import Path

import numpy as np
import polars as pl

from . import _convert, _parquet, _sesp
from ._convert import count, seed_value
from ._progress import progress_callback
from .errors import ParameterError
from .shape import Shape

KEEP = ("allowed", "all", "none")
SAMPLERS = ("random", "stratified")


class PairResult:
    """The outcome of :func:`pairwise`.

    Attributes:
        shape, other: the fixed and the placed particle (``other is shape`` when equal).
        samples, seed, half_width, keep, sampler: what was run.
        overlaps: number of overlapping placements.
        excluded_area, excluded_area_stderr: A_ex and its standard error (binomial for
            ``sampler="random"``, the spread of 4096-sample chunks for "stratified").
        reach: sum of the bounding radii; no placement farther than this overlaps.
        table: Polars DataFrame ``x, y, dtheta, overlap`` of the kept placements in the
            fixed particle's frame (``None`` for ``keep="none"``).
        seconds: wall time of the run.
    """

    def __init__(
        self,
        raw: dict,
        shape: Shape,
        other: Shape,
        seed: int,
        keep: str,
        sampler: str,
        seconds: float,
    ):
        self.shape = shape
        self.other = other
        self.seed = seed
        self.keep = keep
        self.sampler = sampler
        self.seconds = seconds
        self.samples = int(raw["samples"])
        self.overlaps = int(raw["overlaps"])
        self.half_width = float(raw["half_width"])
        self.reach = float(raw["reach"])
        self.excluded_area = float(raw["excluded_area"])
        self.excluded_area_stderr = float(raw["excluded_area_stderr"])
        self.chunk_size = int(raw["chunk_size"])
        self._angle_counts = np.asarray(raw["angle_counts"], dtype=np.uint64).reshape(-1, 2)
        self._radius_counts = np.asarray(raw["radius_counts"], dtype=np.uint64).reshape(-1, 2)
        # (full chunks, Σ overlaps, Σ overlaps²): the stratified error bar's sums; a run
        # keeps nothing per chunk, so 1e15 samples with keep="none" take no memory
        self._chunk_stats = tuple(int(v) for v in raw["chunk_stats"])
        if keep == "none":
            self.table = None
        else:
            self.table = pl.DataFrame(
                {
                    "x": np.asarray(raw["x"], dtype=np.float64),
                    "y": np.asarray(raw["y"], dtype=np.float64),
                    "dtheta": np.asarray(raw["dtheta"], dtype=np.float64),
                    "overlap": np.asarray(raw["overlap"], dtype=bool),
                }
            )

    @property
    def square_area(self) -> float:
        """Area (2h)^2 of the sampled square."""
        return 4.0 * self.half_width**2

    # -- binned views -----------------------------------------------------------------

    def _binned(self, name: str, bins: object, fine: np.ndarray, column: str, hi: float):
        """[placements, overlaps] per bin: summed from the fine histogram when ``bins``
        divides it, else counted from a table that holds every placement."""
        b = count(name, bins)
        k = len(fine)
        if k % b == 0:
            c = fine.reshape(b, k // b, 2).sum(axis=1)
            return b, c[:, 0].astype(np.float64), c[:, 1].astype(np.float64)
        if self.keep != "all":
            divisors = [d for d in range(1, k + 1) if k % d == 0]
            raise ParameterError(
                f"{name} = {bins!r}: without every sample kept, bins must divide {k} "
                f"(e.g. {', '.join(map(str, divisors[6:16]))}); or run with keep='all'"
            )
        t = self.table
        if column == "r":
            v = np.hypot(t["x"].to_numpy(), t["y"].to_numpy())
        else:
            v = t["dtheta"].to_numpy()
        hit = t["overlap"].to_numpy()
        edges = np.linspace(0.0, hi, b + 1)
        n, _ = np.histogram(v, edges)
        o, _ = np.histogram(v[hit], edges)
        return b, n.astype(np.float64), o.astype(np.float64)

    def excluded_area_by_orientation(self, bins: int = 36) -> pl.DataFrame:
        """A_ex(dtheta): the excluded area at fixed relative orientation, per bin of
        dtheta over [0, 2*pi), with binomial standard errors (conservative for the
        stratified sampler). Columns ``dtheta_lo, dtheta_hi, dtheta, excluded_area,
        stderr, samples``; the mean over bins is :attr:`excluded_area`."""
        b, n, o = self._binned("bins", bins, self._angle_counts, "dtheta", 2 * math.pi)
        edges = np.linspace(0.0, 2 * math.pi, b + 1)
        with np.errstate(invalid="ignore", divide="ignore"):
            p = o / n
            err = np.sqrt(p * (1 - p) / n)
        return pl.DataFrame(
            {
                "dtheta_lo": edges[:-1],
                "dtheta_hi": edges[1:],
                "dtheta": 0.5 * (edges[:-1] + edges[1:]),
                "excluded_area": self.square_area * p,
                "stderr": self.square_area * err,
                "samples": n.astype(np.int64),
            }
        )

    def allowed_fraction_by_radius(self, bins: int = 48) -> pl.DataFrame:
        """The fraction of placements that do not overlap, per bin of the distance r
        between the two origins (centres of curvature) over [0, reach); beyond reach
        it is 1. Columns ``r_lo, r_hi, r, allowed_fraction, stderr, samples``."""
        b, n, o = self._binned("bins", bins, self._radius_counts, "r", self.reach)
        edges = np.linspace(0.0, self.reach, b + 1)
        with np.errstate(invalid="ignore", divide="ignore"):
            p = 1 - o / n
            err = np.sqrt(p * (1 - p) / n)
        return pl.DataFrame(
            {
                "r_lo": edges[:-1],
                "r_hi": edges[1:],
                "r": 0.5 * (edges[:-1] + edges[1:]),
                "allowed_fraction": p,
                "stderr": err,
                "samples": n.astype(np.int64),
            }
        )

    # -- files ------------------------------------------------------------------------

    def _metadata(self) -> dict:
        return {
            "sesp_version": _sesp.__version__,
            "method": "pairwise",
            "shape": self.shape.to_dict(),
            "other": self.other.to_dict(),
            "seed": self.seed,
            "samples": self.samples,
            "half_width": self.half_width,
            "keep": self.keep,
            "sampler": self.sampler,
            "overlaps": self.overlaps,
            "excluded_area": self.excluded_area,
            "excluded_area_stderr": self.excluded_area_stderr,
            "reach": self.reach,
            "chunk_size": self.chunk_size,
            "seconds": self.seconds,
            "angle_counts": self._angle_counts.tolist(),
            "radius_counts": self._radius_counts.tolist(),
            "chunk_stats": list(self._chunk_stats),
        }

    def _table(self) -> pl.DataFrame:
        if self.table is not None:
            return self.table
        return pl.DataFrame(
            schema={"x": pl.Float64, "y": pl.Float64, "dtheta": pl.Float64, "overlap": pl.Boolean}
        )

    def write_parquet(self, path: str | Path) -> Path:
        """Writes the kept samples (an empty table for ``keep="none"``) with the run's
        parameters, counts and histograms as JSON under the file metadata key ``sesp``
        and a SHA-256 of both (``sesp_sha256``); :meth:`read_parquet` restores the whole
        result and checks it."""
        path = _convert.new_file("path", path)
        _parquet.write(self._table(), path, self._metadata())
        return path

    def to_parquet_bytes(self) -> bytes:
        """What :meth:`write_parquet` writes, as bytes."""
        return _parquet.to_bytes(self._table(), self._metadata())

    @classmethod
    def read_parquet(cls, path: str | Path | bytes) -> PairResult:
        """A result written by :meth:`write_parquet` (a path, or its bytes); one that
        fails its checksum or holds something else is refused (:class:`ParameterError`)."""
        where = "<bytes>" if isinstance(path, bytes | bytearray) else str(path)
        m, t = _parquet.read(path)
        if m.get("method") != "pairwise":
            raise ParameterError(f"path = {where!r} holds {m.get('method')!r}, not pairwise")
        try:
            shape = Shape.from_dict(m["shape"])
            other = Shape.from_dict(m["other"])
            raw = dict(m)
            if "chunk_stats" not in raw:  # written before the chunks were summed
                c = np.asarray(raw.get("chunk_overlaps", []), dtype=np.uint64)
                raw["chunk_stats"] = (len(c), int(c.sum()), int((c.astype(object) ** 2).sum()))
            raw.update({c: t[c].to_numpy() for c in ("x", "y", "dtheta", "overlap")})
            return cls(
                raw,
                shape,
                shape if other == shape else other,
                m["seed"],
                m["keep"],
                m["sampler"],
                m["seconds"],
            )
        except (pl.exceptions.PolarsError, KeyError, TypeError, ValueError) as e:
            if isinstance(e, ParameterError):
                raise
            raise ParameterError(
                f"path = {where!r} is not a readable pairwise result ({type(e).__name__}: {e})"
            ) from None

    # -- display ----------------------------------------------------------------------

    def summary(self) -> str:
        """One line: A_ex ± error, the shapes, samples, seed and speed."""
        rate = self.samples / self.seconds if self.seconds > 0 else float("inf")
        pair = repr(self.shape) if self.other == self.shape else f"{self.shape!r} × {self.other!r}"
        rel = self.excluded_area_stderr / self.excluded_area if self.excluded_area else math.nan
        return (
            f"A_ex = {self.excluded_area:.5f} ± {self.excluded_area_stderr:.5f} "
            f"({100 * rel:.3f} %) for {pair}; {self.samples:,} {self.sampler} samples, "
            f"seed {self.seed}, {self.seconds:.2f} s ({rate:.3g} samples/s)"
        )

    def __repr__(self) -> str:
        return f"<PairResult {self.summary()}>"


def pairwise(
    shape: Shape,
    samples: int,
    seed: int = 0,
    other: Shape | None = None,
    half_width: float | None = None,
    keep: str = "allowed",
    sampler: str = "random",
    progress=None,
) -> PairResult:
    """Pairwise Monte Carlo of ``other`` (default: ``shape``) around a fixed ``shape``.

    Args:
        shape: the fixed particle, at the origin of its body frame.
        samples: number of random placements (a positive integer; ``1e6`` is accepted).
        seed: seed of the random streams; the same seed gives the same result bit for
            bit with any number of threads.
        other: the placed particle (default: the same shape).
        half_width: h of the sampled square [-h, h]^2; default and minimum: the sum of
            the two bounding radii, so every overlapping placement lies inside.
        keep: which placements :attr:`PairResult.table` holds: ``"allowed"`` (the SODA
            plot's points), ``"all"``, or ``"none"`` (only the numbers; no table cost).
        sampler: ``"random"`` (independent placements, binomial error bars) or
            ``"stratified"`` (one jittered placement per stratum of a 16^3 grid in
            (x, y, dtheta) per 4096 samples; the same A_ex with a ~2.5x smaller error bar
            for the same samples; needs samples >= 32768).
        progress: ``None`` shows a progress bar for runs of 5 million samples or more,
            ``True``/``False`` force it on/off, a callable gets ``(done, total)``.

    Ctrl-C stops the run within a fraction of a second and raises KeyboardInterrupt.
    """
    if not isinstance(shape, Shape):
        raise ParameterError(f"shape must be a sesp.Shape, not {type(shape).__name__}")
    if other is None:
        other = shape
    elif not isinstance(other, Shape):
        raise ParameterError(f"other must be a sesp.Shape or None, not {type(other).__name__}")
    n = count("samples", samples)
    seed = seed_value(seed)
    if keep not in KEEP:
        raise ParameterError(f"keep = {keep!r} must be one of {', '.join(map(repr, KEEP))}")
    if sampler not in SAMPLERS:
        raise ParameterError(
            f"sampler = {sampler!r} must be one of {', '.join(map(repr, SAMPLERS))}"
        )
    if half_width is not None:
        if isinstance(half_width, bool) or not isinstance(half_width, numbers.Real):
            raise ParameterError(f"half_width = {half_width!r} must be a real number or None")
        half_width = float(half_width)
    t0 = time.perf_counter()
    with progress_callback(progress, n, n >= 5_000_000, "pairwise", "samples", "A_ex") as cb:
        raw = _sesp.pairwise(shape._native, other._native, n, seed, half_width, keep, sampler, cb)
    seconds = time.perf_counter() - t0
    return PairResult(raw, shape, other, seed, keep, sampler, seconds)
