"""A configuration: particles in a periodic box, the object every method hands on.

Dispersions, packings and the analysis all speak :class:`Configuration`: poses (N, 3)
of the body-frame origins (for a SeSP, the centres of curvature), a species index per
particle into a list of shapes (mixtures allowed), the periodic box, and provenance
(method, parameters, seed, sesp version). It round-trips through Parquet with its
metadata and draws itself with matplotlib.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import polars as pl

from . import _convert, _parquet, _sesp
from .errors import ParameterError
from .shape import Shape


def shape_list(shapes: object) -> list[Shape]:
    """One shape or a non-empty sequence of them, as a list."""
    if isinstance(shapes, Shape):
        return [shapes]
    if isinstance(shapes, Sequence) and shapes and all(isinstance(s, Shape) for s in shapes):
        return list(shapes)
    raise ParameterError("shapes must be a sesp.Shape or a non-empty list of them")


def _check_in_box(conf: Configuration, where: str) -> None:
    """Poses read from a file lie in the box or its neighbouring images (a packing's bodies
    drift a little past the edges between wraps; nothing sesp writes lies farther)."""
    if not len(conf.poses):
        return
    lx, ly = conf.box
    x, y = conf.poses[:, 0], conf.poses[:, 1]
    bad = (x < -lx) | (x >= 2 * lx) | (y < -ly) | (y >= 2 * ly)
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        raise ParameterError(
            f"path = {where!r}: pose {row} = {conf.poses[row].tolist()} lies outside the "
            f"box {lx:g} x {ly:g} and its neighbouring images (a damaged file?)"
        )


class Configuration:
    """Particles in a periodic box [0, Lx) x [0, Ly).

    Args:
        poses: (N, 3) array of (x, y, angle) of each body-frame origin.
        shapes: one :class:`Shape` or the list indexed by ``species``.
        box: L or (Lx, Ly).
        species: (N,) integer index into ``shapes`` (default: all 0).
        provenance: how the configuration was made (method, parameters, seed, ...).
    """

    def __init__(self, poses, shapes, box, species=None, provenance: dict | None = None):
        p = _convert.real_array("poses", poses, "an (N, 3) array of (x, y, angle)")
        if p.size == 0:
            p = p.reshape(0, 3)
        if p.ndim != 2 or p.shape[1] != 3:
            raise ParameterError(f"poses has shape {p.shape}; it must be (N, 3)")
        if not np.isfinite(p).all():
            row = int(np.flatnonzero(~np.isfinite(p).all(axis=1))[0])
            raise ParameterError(
                f"poses[{row}] = {p[row].tolist()}: every pose must be finite (x, y, angle)"
            )
        self.poses = np.ascontiguousarray(p)
        self.shapes = shape_list(shapes)
        self.box = _convert.box_sides(box)
        if species is None:
            sp = np.zeros(len(p), dtype=np.int32)
        else:
            sp = np.asarray(species)
            if sp.shape != (len(p),) or (
                len(sp) and (sp.dtype.kind not in "iu" or sp.dtype == np.bool_)
            ):
                raise ParameterError(f"species must be {len(p)} integers, one per pose")
            if len(sp) and (sp.min() < 0 or sp.max() >= len(self.shapes)):
                raise ParameterError(
                    f"species must lie in [0, {len(self.shapes)}) (one index per shape)"
                )
            sp = sp.astype(np.int32)
        self.species = sp
        self.provenance = dict(provenance or {})

    # -- numbers ----------------------------------------------------------------------

    @property
    def n(self) -> int:
        """Number of particles."""
        return len(self.poses)

    def __len__(self) -> int:
        return self.n

    @property
    def box_area(self) -> float:
        """Lx * Ly."""
        return self.box[0] * self.box[1]

    @property
    def areas(self) -> np.ndarray:
        """Exact area of each particle."""
        a = np.array([s.area for s in self.shapes])
        return a[self.species]

    @property
    def packing_fraction(self) -> float:
        """Sum of the particles' exact areas over the box area."""
        return float(self.areas.sum() / self.box_area)

    @property
    def number_density(self) -> float:
        """Particles per unit area."""
        return self.n / self.box_area

    @property
    def counts(self) -> np.ndarray:
        """Number of particles of each species."""
        return np.bincount(self.species, minlength=len(self.shapes))

    @property
    def stop_reason(self) -> str | None:
        """Why the method that made this stopped (``provenance["stop_reason"]``)."""
        return self.provenance.get("stop_reason")

    @property
    def attempts(self) -> int | None:
        """Proposals made by a dispersion (``provenance["attempts"]``)."""
        return self.provenance.get("attempts")

    # -- files ------------------------------------------------------------------------

    def _table_and_meta(self) -> tuple[pl.DataFrame, dict]:
        meta = {
            "sesp_version": _sesp.__version__,
            "kind": "configuration",
            "box": list(self.box),
            "shapes": [s.to_dict() for s in self.shapes],
            "provenance": self.provenance,
        }
        table = pl.DataFrame(
            {
                "x": self.poses[:, 0],
                "y": self.poses[:, 1],
                "angle": self.poses[:, 2],
                "species": self.species,
            }
        )
        return table, meta

    def write_parquet(self, path: str | Path) -> Path:
        """Writes columns ``x, y, angle, species`` with the shapes, box and provenance as
        JSON under the file metadata key ``sesp`` and a SHA-256 of both (``sesp_sha256``);
        :meth:`read_parquet` restores it and checks it."""
        path = _convert.new_file("path", path)
        table, meta = self._table_and_meta()
        _parquet.write(table, path, meta)
        return path

    def to_parquet_bytes(self) -> bytes:
        """What :meth:`write_parquet` writes, as bytes."""
        return _parquet.to_bytes(*self._table_and_meta())

    @classmethod
    def read_parquet(cls, path: str | Path | bytes) -> Configuration:
        """A configuration written by :meth:`write_parquet` (a path, or its bytes). A file
        that fails its checksum, holds something else or poses that are not finite or
        lie beyond the box's neighbours is refused (:class:`ParameterError`)."""
        where = "<bytes>" if isinstance(path, bytes | bytearray) else str(path)
        m, t = _parquet.read(path)
        if m.get("kind") != "configuration":
            raise ParameterError(f"path = {where!r} does not hold a configuration")
        try:
            poses = t.select("x", "y", "angle").to_numpy()
            species = t["species"].to_numpy()
            shapes = [Shape.from_dict(d) for d in m["shapes"]]
            box, provenance = tuple(m["box"]), dict(m["provenance"])
        except (pl.exceptions.PolarsError, KeyError, TypeError, ValueError) as e:
            raise ParameterError(
                f"path = {where!r} is not a readable configuration ({type(e).__name__}: {e})"
            ) from None
        conf = cls(poses, shapes, box, species, provenance)
        _check_in_box(conf, where)
        return conf

    def write_gsd(self, path: str | Path) -> Path:
        """Writes a one-frame GSD file (OVITO, freud, HOOMD-blue read it; see
        :mod:`sesp.exchange`); :meth:`read_gsd` restores this configuration exactly."""
        from .exchange import write_gsd

        return write_gsd(path, self)

    @classmethod
    def read_gsd(cls, path: str | Path, frame: int = -1) -> Configuration:
        """The configuration of ``frame`` (default the last) of a GSD file sesp wrote."""
        from .exchange import read_gsd

        return read_gsd(path, frame)

    # -- drawing ----------------------------------------------------------------------

    def plot(self, ax=None, color_by: str = "auto", images: bool = True, **kwargs):
        """Draws every particle as its true outline, with the periodic images of those
        that cross an edge (``images``), clipped to the box.

        ``color_by``: ``"angle"`` (cyclic colormap), ``"species"``, ``"auto"``
        (species for mixtures, angle otherwise), or one matplotlib colour per particle
        (e.g. rigid clusters, :func:`sesp.plot.rigid_clusters`). Extra keywords go to
        the patches."""
        import matplotlib.pyplot as plt
        from matplotlib.collections import PatchCollection
        from matplotlib.colors import to_rgba
        from matplotlib.patches import PathPatch, Rectangle
        from matplotlib.path import Path as MplPath

        given = None
        if not isinstance(color_by, str):
            if len(color_by) != self.n:
                raise ParameterError(
                    f"color_by has {len(color_by)} colours; it needs one per particle ({self.n})"
                )
            given = [to_rgba(c) for c in color_by]
            color_by = "given"
        elif color_by not in ("auto", "angle", "species"):
            raise ParameterError(f"color_by = {color_by!r} must be 'auto', 'angle' or 'species'")
        if color_by == "auto":
            color_by = "species" if len(self.shapes) > 1 else "angle"
        if ax is None:
            _, ax = plt.subplots(figsize=(6, 6 * self.box[1] / self.box[0]))
        lx, ly = self.box
        rings = [s.outline() for s in self.shapes]
        reach = [s.bounding_radius for s in self.shapes]
        patches, values = [], []
        for body, ((x, y, a), k) in enumerate(zip(self.poses, self.species, strict=True)):
            c, s = math.cos(a), math.sin(a)
            rot = np.array([[c, s], [-s, c]])
            r = reach[k]
            xs = [0.0] + ([lx] if x < r else []) + ([-lx] if x > lx - r else [])
            ys = [0.0] + ([ly] if y < r else []) + ([-ly] if y > ly - r else [])
            shifts = [(dx, dy) for dx in xs for dy in ys] if images else [(0.0, 0.0)]
            for dx, dy in shifts:
                verts, codes = [], []
                for ring in rings[k]:
                    pts = ring @ rot + (x + dx, y + dy)
                    verts.extend(pts)
                    verts.append(pts[0])
                    codes += [MplPath.MOVETO] + [MplPath.LINETO] * (len(pts) - 1)
                    codes.append(MplPath.CLOSEPOLY)
                patches.append(PathPatch(MplPath(np.array(verts), codes)))
                values.append(a % (2 * math.pi) if color_by == "angle" else body if given else k)
        style = {"edgecolor": "black", "linewidth": 0.3}
        style.update(kwargs)
        coll = PatchCollection(patches, **style)
        if color_by == "angle":
            coll.set_array(np.array(values))
            coll.set_cmap("twilight")
            coll.set_clim(0, 2 * math.pi)
        elif given is not None:
            coll.set_facecolor([given[v] for v in values])
        else:
            coll.set_facecolor([plt.cm.tab10(v % 10) for v in values])
        frame = Rectangle((0, 0), lx, ly, fill=False, edgecolor="grey", linewidth=0.8)
        ax.add_patch(frame)
        coll.set_clip_path(frame)
        ax.add_collection(coll)
        ax.set_xlim(0, lx)
        ax.set_ylim(0, ly)
        ax.set_aspect("equal")
        ax.set_title(f"N = {self.n}, φ = {self.packing_fraction:.4f}")
        return ax

    def __repr__(self) -> str:
        how = self.provenance.get("method", "?")
        return (
            f"<Configuration N={self.n} species={len(self.shapes)} box={self.box[0]:g}x"
            f"{self.box[1]:g} φ={self.packing_fraction:.4f} method={how}>"
        )
