"""Particle shapes: a centre line thickened by a half-width.

A SeSP is the part of the Lamé curve |x/A|^n + |y|^m = 1 at polar angles
psi/2 <= phi <= 2*pi - psi/2 seen from the curve's centre, thickened to ``thickness``.
This is the *parametric* form of the paper, x = A sgn(cos t)|cos t|^(2/n),
y = sgn(sin t)|sin t|^(2/m); the paper's implicit equation swaps m, n and A.

Poses everywhere in sesp are ``(x, y, angle)``: (x, y) is the lab-frame position of the
body-frame origin (for a SeSP the curve's centre, its "centre of curvature"), ``angle``
the rotation of the body frame in radians.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from . import _convert, _sesp
from .errors import ParameterError

DEFAULT_TOLERANCE: float = _sesp.DEFAULT_TOLERANCE
"""Default chord tolerance of the adaptive sampling (units of the curve's half-width)."""

#: the keys :meth:`Shape.from_dict` reads for each kind (``kind`` itself aside)
KEYS = {
    "sesp": ("n", "psi", "thickness", "m", "aspect", "tolerance"),
    "disk": ("thickness",),
    "rod": ("length", "thickness"),
    "polyline": ("vertices", "thickness", "closed"),
}
_REQUIRED = {
    "sesp": ("n", "psi"),
    "disk": ("thickness",),
    "rod": ("length", "thickness"),
    "polyline": ("vertices", "thickness"),
}

#: pairs of primitives the exact union tests per second on one core (measured 3-6e6
#: on dense and self-crossing polylines): a polyline whose estimated build exceeds
#: :data:`SLOW_BUILD` seconds warns first
UNION_PAIRS_PER_SECOND = 4e6
SLOW_BUILD = 10.0


class Shape:
    """A thick centre line: the Minkowski sum of a polyline with a disk.

    Build one with :meth:`sesp`, :meth:`disk`, :meth:`rod` or :meth:`polyline`.
    Properties are exact for the thick polyline (its union area, counted once where
    the tube overlaps itself); the polyline is within ``tolerance`` of the exact curve.
    """

    __slots__ = ("_native",)

    def __init__(self, native: _sesp.NativeShape):
        self._native = native

    def __reduce__(self):
        # pickled by its constructor's parameters (results travel to and from workers)
        return (Shape.from_dict, (self.to_dict(),))

    @classmethod
    def sesp(
        cls,
        n: float,
        psi: float | str,
        thickness: float = 0.1,
        m: float | None = None,
        aspect: float = 1.0,
        tolerance: float | None = None,
    ) -> Shape:
        """A superellipse sector particle.

        Args:
            n: superellipse exponent on x (> 0); n=2 is a circle, large n a square.
            psi: opening aperture, a polar angle in [0, 2*pi) centred on +x (radians,
                or a string such as ``"180deg"``); 0 is a closed ring.
            thickness: full thickness of the particle, in curve half-widths,
                1e-9 <= thickness <= 2 (beyond, the tube is wider than the curve).
            m: exponent on y (defaults to n).
            aspect: A, the curve's half-extent along x (the one along y is 1),
                1e-3 <= aspect <= 1e3.
            tolerance: largest distance of the sampled centre line from the exact
                curve (default :data:`DEFAULT_TOLERANCE`), at least 1e-7.
        """
        native = _sesp.NativeShape.sesp(
            _convert.real("n", n),
            _convert.angle("psi", psi),
            _convert.real("thickness", thickness),
            None if m is None else _convert.real("m", m),
            _convert.real("aspect", aspect),
            None if tolerance is None else _convert.real("tolerance", tolerance),
        )
        return cls(native)

    @classmethod
    def disk(cls, radius: float) -> Shape:
        """A disk of ``radius`` centred on the origin."""
        return cls(_sesp.NativeShape.disk(_convert.real("radius", radius)))

    @classmethod
    def rod(cls, length: float, thickness: float) -> Shape:
        """A rod along x centred on the origin; ``length`` is the spine (tip to tip is
        ``length + thickness``)."""
        return cls(
            _sesp.NativeShape.rod(
                _convert.real("length", length), _convert.real("thickness", thickness)
            )
        )

    @classmethod
    def polyline(cls, vertices, thickness: float, closed: bool = False) -> Shape:
        """Any polyline ``vertices`` ((k, 2) array, body frame) thickened to ``thickness``.

        Its exact union costs the square of the vertices within a thickness of each
        other (10⁴ vertices in a unit square at thickness 0.1: ~2·10⁸ pairs, a minute):
        a build estimated to take more than :data:`SLOW_BUILD` seconds warns with the
        estimate first, and Ctrl-C stops it."""
        v = np.ascontiguousarray(
            _convert.real_array("vertices", vertices, "a (k, 2) array of points")
        )
        if v.ndim != 2 or v.shape[1] != 2:
            raise ParameterError(f"vertices has shape {v.shape}; it must be (k, 2)")
        if not isinstance(closed, bool | np.bool_):
            raise ParameterError(f"closed = {closed!r} must be True or False")
        t = _convert.real("thickness", thickness)
        if len(v) > 256 and math.isfinite(t) and t > 0 and np.isfinite(v).all():
            seconds = _sesp.NativeShape.polyline_cost(v, t, bool(closed)) / UNION_PAIRS_PER_SECOND
            if seconds > SLOW_BUILD:
                warnings.warn(
                    f"Shape.polyline: the exact union of {len(v)} vertices at thickness "
                    f"{t:g} tests about {seconds * UNION_PAIRS_PER_SECOND:.2g} pairs of "
                    f"primitives, about {seconds:.0f} s on one core (it grows as the square "
                    "of the vertices within a thickness of each other); Ctrl-C stops it",
                    UserWarning,
                    stacklevel=2,
                )
        return cls(_sesp.NativeShape.polyline(v, t, bool(closed)))

    @property
    def vertices(self) -> np.ndarray:
        """Centre-line vertices, a (k, 2) float64 array in the body frame."""
        return self._native.vertices

    @property
    def thickness(self) -> float:
        """Full thickness (twice the half-width)."""
        return self._native.thickness

    @property
    def closed(self) -> bool:
        """Whether the centre line is a closed loop."""
        return self._native.closed

    @property
    def round(self) -> bool:
        """Whether every normal passes through the origin: a disk or a circular ring
        (n = m = 2, A = 1, ψ = 0). Without friction its rotation is decoupled from its
        contacts, so the rattler rule and rigidity count it as a disk."""
        return self._native.round

    @property
    def area(self) -> float:
        """Exact area of the thick shape (union area)."""
        return self._native.area

    @property
    def centroid(self) -> np.ndarray:
        """Centroid of the thick shape in the body frame, shape (2,)."""
        return np.array(self._native.centroid)

    @property
    def inertia(self) -> float:
        """Polar moment of inertia about the centroid, unit areal density."""
        return self._native.inertia

    @property
    def arc_length(self) -> float:
        """Length of the centre line."""
        return self._native.arc_length

    @property
    def bounding_radius(self) -> float:
        """Largest distance from the body origin to the thick shape (includes the half-width)."""
        return self._native.bounding_radius

    @property
    def params(self) -> dict:
        """The constructor's parameters (``kind`` plus its numbers)."""
        return dict(self._native.params)

    def to_dict(self) -> dict:
        """Everything needed to rebuild this shape with :meth:`from_dict` (JSON-ready):
        what files carry as provenance."""
        p = self.params
        if p["kind"] == "polyline":
            p["vertices"] = self.vertices.tolist()
            p["closed"] = self.closed
        return p

    @classmethod
    def from_dict(cls, d: dict) -> Shape:
        """The shape :meth:`to_dict` described (a scene's ``[[shapes]]`` table): ``kind``
        and that kind's keys (:data:`KEYS`); a missing or unknown key is an error."""
        if not isinstance(d, dict):
            raise ParameterError(
                f"shape = {d!r} must be a table (dict) with a 'kind' and its parameters"
            )
        d = dict(d)
        kind = d.pop("kind", None)
        if not isinstance(kind, str) or kind not in KEYS:
            raise ParameterError(
                f"kind = {kind!r} is not a shape kind: one of 'sesp', 'disk', 'rod', 'polyline'"
            )
        unknown = sorted(set(d) - set(KEYS[kind]))
        if unknown:
            raise ParameterError(
                f"shape keys {unknown} are unknown for kind = {kind!r}; known: {list(KEYS[kind])}"
            )
        missing = [k for k in _REQUIRED[kind] if k not in d]
        if missing:
            raise ParameterError(
                f"shape of kind = {kind!r} lacks {missing}; it needs {list(_REQUIRED[kind])}"
            )
        t = d.get("thickness", 0.1)
        if kind == "sesp":
            return cls.sesp(
                d["n"], d["psi"], t, d.get("m"), d.get("aspect", 1.0), d.get("tolerance")
            )
        if kind == "disk":
            return cls.disk(_convert.real("thickness", t) / 2)
        if kind == "rod":
            return cls.rod(d["length"], t)
        return cls.polyline(d["vertices"], t, d.get("closed", False))

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Shape) and self.to_dict() == other.to_dict()

    def __hash__(self) -> int:
        return hash(repr(sorted(self.params.items())))

    def outline(self, max_step: float = math.pi / 64) -> list[np.ndarray]:
        """Boundary rings of the thick shape as (k, 2) arrays: outer boundaries
        counter-clockwise, holes clockwise; arcs drawn at ``max_step`` radians per chord."""
        return self._native.outline(_convert.real("max_step", max_step))

    def plot(self, ax=None, pose=(0.0, 0.0, 0.0), **kwargs):
        """Draws the true outline at ``pose`` on a matplotlib Axes (created if None)."""
        import matplotlib.pyplot as plt
        from matplotlib.patches import PathPatch
        from matplotlib.path import Path

        if ax is None:
            _, ax = plt.subplots()
        x, y, a = (float(v) for v in pose)
        c, s = math.cos(a), math.sin(a)
        verts, codes = [], []
        for ring in self.outline():
            pts = ring @ np.array([[c, s], [-s, c]]) + (x, y)
            verts.extend(pts)
            verts.append(pts[0])
            codes.extend([Path.MOVETO] + [Path.LINETO] * (len(pts) - 1) + [Path.CLOSEPOLY])
        style = {"facecolor": "tab:blue", "edgecolor": "black", "linewidth": 0.5}
        style.update(kwargs)
        ax.add_patch(PathPatch(Path(np.array(verts), codes), **style))
        ax.set_aspect("equal")
        ax.autoscale_view()
        return ax

    def __repr__(self) -> str:
        p = self.params
        kind = p.pop("kind")
        args = ", ".join(f"{k}={v:.6g}" for k, v in p.items())
        return f"Shape.{kind}({args})"
