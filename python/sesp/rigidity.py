"""Rigidity: the (k, l) pebble game, rigid clusters and floppy modes.

``pebble_game(n_bodies, bars, k=3, l=3)`` plays the game on a multigraph (parallel
bars allowed). (3, 3) is the count of body-bar frameworks in the plane (each body has
3 degrees of freedom; Tay's theorem: generically rigid iff the count holds), (2, 3)
that of bar-joint frameworks (Laman). The engine is Rust (Jacobs & Hendrickson's game
with each (3, 3) rigid cluster contracted to one body as soon as it is found).

``analyse(conf, contacts, method="pebble")`` turns a packing's contacts into bars and
finds its rigid clusters; ``method="matrix"`` uses the numerical rank of the rigidity
matrix of the actual geometry instead of the count (a check where geometry is not
generic: contact normals on a circular arc all pass through its centre).

``floppy_modes`` counts every zero mode, including the l trivial rigid motions of the
whole framework in the free plane (3 for both games); in a periodic box only the 2
translations are trivial, so subtract 2, not 3, there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import polars as pl

from . import _sesp
from ._convert import fraction
from .errors import ParameterError


class _Clusters:
    """What both rigidity results answer from their cluster labels."""

    cluster_sizes: np.ndarray
    body_cluster: np.ndarray

    @property
    def n_clusters(self) -> int:
        """Number of rigid clusters."""
        return len(self.cluster_sizes)

    def largest_cluster_fraction(self) -> float:
        """Bodies in the largest rigid cluster over all bodies (0 when there is none)."""
        n = len(self.body_cluster)
        return float(self.cluster_sizes[0]) / n if len(self.cluster_sizes) and n else 0.0


@dataclass(frozen=True)
class PebbleResult(_Clusters):
    """Outcome of :func:`pebble_game`.

    Attributes:
        independent: bool per bar (False: redundant, the bar over-constrains).
        floppy_modes: k * n_bodies - (number of independent bars), trivial motions
            included.
        bar_cluster: rigid cluster of each bar, numbered by size (0 the largest); -1 for
            a bar in no rigid cluster (in (3, 3) a lone bar between two bodies).
        body_cluster: the largest rigid cluster each body belongs to, -1 for none (in
            (3, 3) clusters are body-disjoint; in (2, 3) a hinge joint belongs to
            several and gets the largest).
        cluster_sizes: bodies in each cluster.
        k, l: the game played.
    """

    independent: np.ndarray
    floppy_modes: int
    bar_cluster: np.ndarray
    body_cluster: np.ndarray
    cluster_sizes: np.ndarray
    k: int
    l: int  # noqa: E741  (the game's name for it)

    @property
    def redundant(self) -> np.ndarray:
        """bool per bar: the over-constraining bars (they mark overconstrained regions)."""
        return ~self.independent


@dataclass(frozen=True)
class MatrixResult(_Clusters):
    """Outcome of the rigidity-matrix method (``analyse(..., method="matrix")``).

    Attributes:
        rank: numerical rank of the rigidity matrix (the independent bars).
        floppy_modes: d * n_bodies - rank (d = 3 per body, 2 per disk joint), trivial
            motions included as in :class:`PebbleResult`. On the torus the trivial
            ones are the 2 translations.
        bar_cluster, body_cluster, cluster_sizes: as in :class:`PebbleResult`; a
            bar is in a cluster iff its two bodies move as one rigid body in every
            zero mode.
        gap: (largest singular value counted as zero, smallest counted as non-zero),
            both over the largest: orders of magnitude apart means a clear rank.
        motion_gap: (largest relative motion of a pair called mutually rigid,
            smallest of a pair called not), over the zero modes (unit vectors; the cut
            is at 1e-6): orders of magnitude apart means clear clusters.
        tol: the relative singular value below which a mode counts as zero.
    """

    rank: int
    floppy_modes: int
    bar_cluster: np.ndarray
    body_cluster: np.ndarray
    cluster_sizes: np.ndarray
    gap: tuple[float, float]
    motion_gap: tuple[float, float]
    tol: float


def pebble_game(n_bodies: int, bars, k: int = 3, l: int = 3) -> PebbleResult:  # noqa: E741
    """The (k, l) pebble game on ``n_bodies`` bodies joined by ``bars`` (an (E, 2)
    integer array of body indices; parallel bars allowed). See :class:`PebbleResult`."""
    for name, v in (("n_bodies", n_bodies), ("k", k), ("l", l)):
        if isinstance(v, bool | np.bool_) or not isinstance(v, int | np.integer) or v < 0:
            raise ParameterError(f"{name} = {v!r} must be a non-negative integer")
    # the engine's ranges, checked here too: beyond 2**32 the numbers would not reach it
    if not 1 <= k <= 64:
        raise ParameterError(f"k = {k!r} is out of range: 1 <= k <= 64")
    if not l < 2 * k:
        raise ParameterError(f"l = {l!r} is out of range: 0 <= l < 2k = {2 * k}")
    if n_bodies >= 2**32 - 1:
        raise ParameterError(f"n_bodies = {n_bodies!r} is out of range: fewer than 2^32 - 1 bodies")
    b = np.asarray(bars)
    if b.size == 0:
        b = np.zeros((0, 2), dtype=np.int64)
    if b.ndim != 2 or b.shape[1] != 2 or not np.issubdtype(b.dtype, np.integer):
        raise ParameterError(f"bars must be an (E, 2) integer array, not {b.dtype} {b.shape}")
    raw = _sesp.pebble_game(int(n_bodies), np.ascontiguousarray(b, dtype=np.int64), int(k), int(l))
    return _result(raw, k, l)


def _result(raw: dict, k: int, l: int) -> PebbleResult:  # noqa: E741
    return PebbleResult(
        independent=raw["independent"],
        floppy_modes=int(raw["floppy_modes"]),
        bar_cluster=raw["bar_cluster"],
        body_cluster=raw["body_cluster"],
        cluster_sizes=raw["cluster_sizes"],
        k=int(k),
        l=int(l),
    )


@dataclass(frozen=True)
class RigidityAnalysis:
    """Rigid clusters of a packing's contact network (see :func:`analyse`).

    Attributes:
        game: the pebble game (:class:`PebbleResult`) or the rigidity matrix
            (:class:`MatrixResult`) on the non-rattlers' bars.
        rattler: bool per body, removed before the game.
        wraps: per cluster, (wraps along x, wraps along y) the periodic box.
        bars: the (E, 2) bars played.
    """

    game: PebbleResult | MatrixResult
    rattler: np.ndarray
    wraps: list
    bars: np.ndarray

    def largest_cluster_fraction(self) -> float:
        """Bodies in the largest rigid cluster over all bodies (rattlers included)."""
        return self.game.largest_cluster_fraction()

    @property
    def spans(self) -> tuple[bool, bool]:
        """Whether the largest rigid cluster wraps the box along x and along y."""
        return tuple(self.wraps[0]) if self.wraps else (False, False)


def analyse(
    conf, contacts, method: str = "pebble", tol: float = 1e-8, friction: bool = False
) -> RigidityAnalysis:
    """Rigid clusters of a packing (frictionless by default): each contact is a bar, or
    two for an extended contact (column ``bars``: faces pressed together resist relative
    rotation too); bodies held by fewer than 3 (disks and circular rings,
    :attr:`Shape.round`) or 4 bars are rattlers, removed iteratively (removing one may
    make its neighbours rattlers). Packings of round bodies only play the (2, 3) game on
    the centres with one bar per touching pair (their rotation is decoupled); others the
    (3, 3) body-bar game.

    ``conf`` is a :class:`~sesp.Configuration`, ``contacts`` its contact table
    (``PackingRun.contacts[label]``: columns i, j, bx, by, optionally bars, and for the
    matrix method each bar's point and normal: x1, y1, nx1, ny1 and, for two bars,
    x2, y2, nx2, ny2; a table without them gives x, y, nx, ny, one bar each).

    ``method="pebble"`` (default) counts (milliseconds at 10^4 bodies);
    ``method="matrix"`` takes the numerical rank and null space of the rigidity matrix
    of this geometry (each bar along its contact normal through its contact point;
    dense SVD, O((3N)^3): 0.5 s at 300 bodies, 4 s at 600, limited to 3 000). ``tol`` is
    the matrix method's relative singular value below which a mode counts as zero;
    ``game.gap`` reports how clear the rank was.

    ``friction=True`` analyses a frictional packing: a contact that does not slide holds
    the relative motion at its point along the normal and the tangent (two bars), a
    sliding one (``sliding`` column true; without the column no contact slides) only
    along the normal (one bar). Tangential forces couple rotation, so disks are bodies
    like any other ((3, 3) game), and a body with fewer than 2 contacts is a rattler."""
    if method not in ("pebble", "matrix"):
        raise ParameterError(f"method = {method!r} must be 'pebble' or 'matrix'")
    if not isinstance(friction, bool):
        raise ParameterError(f"friction = {friction!r} must be True or False")
    sliding = None
    if friction:
        sliding = (
            contacts["sliding"].cast(pl.Boolean).to_list()
            if "sliding" in contacts.columns
            else [False] * len(contacts)
        )
    pairs = contacts.select("i", "j").to_numpy().astype(np.int64).reshape(-1, 2)
    branch = contacts.select("bx", "by").to_numpy().astype(np.float64).reshape(-1, 2)
    bars = [int(b) for b in contacts["bars"].to_list()] if "bars" in contacts.columns else None
    # a circular ring counts as a disk: its normals all pass through its centre
    is_round = [s.round for s in conf.shapes]
    disk = [is_round[int(k)] for k in conf.species]
    k, l = (2, 3) if all(disk) and not friction else (3, 3)  # noqa: E741
    if method == "pebble":
        raw = _sesp.network_rigidity(
            disk,
            np.ascontiguousarray(pairs),
            np.ascontiguousarray(branch),
            conf.box,
            sliding,
            bars,
        )
        return RigidityAnalysis(_result(raw, k, l), raw["rattler"], raw["wraps"], raw["bars"])
    tol = fraction("tol", tol)

    def rows(*names):
        return np.ascontiguousarray(
            contacts.select(*names).to_numpy().astype(np.float64).reshape(-1, 2)
        )

    first = "x1" in contacts.columns
    point = rows("x1", "y1") if first else rows("x", "y")
    normal = rows("nx1", "ny1") if first else rows("nx", "ny")
    two = bars is not None and any(b > 1 for b in bars)
    second_point = rows("x2", "y2") if two else None
    second_normal = rows("nx2", "ny2") if two else None
    raw = _sesp.network_rigidity_matrix(
        disk,
        np.ascontiguousarray(conf.poses[:, :2]),
        np.ascontiguousarray(pairs),
        np.ascontiguousarray(branch),
        np.ascontiguousarray(point),
        np.ascontiguousarray(normal),
        conf.box,
        tol,
        sliding,
        bars,
        second_point,
        second_normal,
    )
    game = MatrixResult(
        rank=int(raw["rank"]),
        floppy_modes=int(raw["floppy_modes"]),
        bar_cluster=raw["bar_cluster"],
        body_cluster=raw["body_cluster"],
        cluster_sizes=raw["cluster_sizes"],
        gap=tuple(raw["gap"]),
        motion_gap=tuple(raw["motion_gap"]),
        tol=tol,
    )
    return RigidityAnalysis(game, raw["rattler"], raw["wraps"], raw["bars"])
