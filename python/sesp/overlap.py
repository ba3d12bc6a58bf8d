"""Overlap, distance and contacts between placed shapes.

Poses are ``(x, y, angle)`` of each body's origin (see :mod:`sesp.shape`); arrays of
shape (N, 3) are evaluated row by row in parallel in the engine, with the GIL released.
A ``box`` (L or (Lx, Ly)) makes space periodic with the minimum-image convention.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _convert, _sesp
from .errors import ParameterError
from .shape import Shape


def _shapes(a: object, b: object) -> None:
    for name, s in (("a", a), ("b", b)):
        if not isinstance(s, Shape):
            raise ParameterError(f"{name} = {s!r} must be a sesp.Shape (e.g. sesp.Shape.sesp(...))")


def overlaps(a: Shape, pose_a, b: Shape, pose_b, box=None):
    """Whether thick shapes ``a`` at ``pose_a`` and ``b`` at ``pose_b`` intersect.

    Single poses give a bool; (N, 3) arrays (or one pose against N) give a bool array.
    Two shapes overlap iff their centre lines come closer than the sum of half-widths.
    """
    _shapes(a, b)
    pa, pb, single = _convert.pose_pair(pose_a, pose_b)
    out = _sesp.overlaps_many(a._native, pa, b._native, pb, _convert.box(box))
    return bool(out[0]) if single else out


def distance(a: Shape, pose_a, b: Shape, pose_b, box=None):
    """Signed surface distance: centre-line distance minus the half-widths (< 0 overlapping)."""
    _shapes(a, b)
    pa, pb, single = _convert.pose_pair(pose_a, pose_b)
    out = _sesp.distance_many(a._native, pa, b._native, pb, _convert.box(box))
    return float(out[0]) if single else out


@dataclass(frozen=True)
class Contacts:
    """Every contact between two placed shapes (one row per contact).

    Attributes:
        points: (k, 2) midpoints of the overlap regions, lab frame, next to a's origin.
        normals: (k, 2) unit normals from a towards b.
        depths: (k,) overlap depths (> 0).
        segments: (k, 2) indices of the touching centre-line segments of a and b.
    """

    points: np.ndarray
    normals: np.ndarray
    depths: np.ndarray
    segments: np.ndarray

    def __len__(self) -> int:
        return len(self.depths)


def contacts(a: Shape, pose_a, b: Shape, pose_b, box=None) -> Contacts:
    """Every place where ``a`` and ``b`` touch; a concave pair can touch at several."""
    _shapes(a, b)
    pa, _ = _convert.poses("pose_a", pose_a)
    pb, _ = _convert.poses("pose_b", pose_b)
    if len(pa) != 1 or len(pb) != 1:
        raise ParameterError("contacts takes one pose (x, y, angle) per shape")
    out = _sesp.contacts(a._native, tuple(pa[0]), b._native, tuple(pb[0]), _convert.box(box))
    return Contacts(*out)


def contact_forces(a: Shape, pose_a, b: Shape, pose_b, box=None, stiffness: float = 1.0):
    """The contact patches of ``a`` and ``b`` under the packings' contact law (the
    elastic foundation along both centre lines; Hertz between two disks), as a Polars
    table with one row per connected overlap: its centre of pressure ``x, y``, the unit
    direction ``nx, ny`` of the force on ``b``, the force ``fx, fy`` on ``b`` and the
    torques ``torque_a, torque_b`` about each body's origin (scaled by ``stiffness``),
    the elastic ``energy``, the deepest overlap ``depth``, the normal ``stiffness``,
    the overlap ``length`` along the centre lines and the ``bars`` the patch counts as
    in the rigidity analysis (2 for an extended contact such as two faces pressed
    together). The forces are the exact gradients of the energy (docs/decisions.md)."""
    import polars as pl

    pa, _ = _convert.poses("pose_a", pose_a)
    pb, _ = _convert.poses("pose_b", pose_b)
    if len(pa) != 1 or len(pb) != 1:
        raise ParameterError("contact_forces takes one pose (x, y, angle) per shape")
    k = _convert.positive("stiffness", stiffness)
    out = _sesp.patches(a._native, tuple(pa[0]), b._native, tuple(pb[0]), _convert.box(box))
    return pl.DataFrame(
        {
            "x": out["point"][:, 0],
            "y": out["point"][:, 1],
            "nx": out["normal"][:, 0],
            "ny": out["normal"][:, 1],
            "fx": k * out["force"][:, 0],
            "fy": k * out["force"][:, 1],
            "torque_a": k * out["torque"][:, 0],
            "torque_b": k * out["torque"][:, 1],
            "energy": k * out["energy"],
            "depth": out["depth"],
            "stiffness": k * out["stiffness"],
            "length": out["length"],
            "bars": out["bars"].astype(np.int64),
        }
    )
