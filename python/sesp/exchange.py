"""Talking to the field's tools: GSD files (HOOMD-blue's format, read by OVITO and freud).

:func:`write_gsd` writes one frame per :class:`~sesp.Configuration`: the box (2D), the
positions of the body origins (centres of curvature) moved to GSD's box centred on 0,
orientations as quaternions about z, one type per shape with ``type_shapes`` polygons
of the true thick outline (a ring's hole joined to its rim by a slit, so the polygon is
simple), so a viewer draws the real particles. GSD stores positions in float32; the
exact float64 poses, the shapes and the provenance ride along in the frame's log under
``sesp/``, and :func:`read_gsd` restores the configuration from them bit for bit. A
file from another program (no ``sesp/`` log) cannot be read back as SeSPs: its polygons
do not say which curve they came from.

Needs the ``gsd`` package (``pip install gsd``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .configuration import Configuration
from .errors import ParameterError
from .shape import Shape

#: chord angle of the outlines written as type_shapes
OUTLINE_STEP = math.pi / 16


def _gsd():
    try:
        import gsd.hoomd
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("GSD files need the gsd package: pip install gsd") from exc
    return gsd.hoomd


def type_shape(shape: Shape) -> dict:
    """The GSD ``type_shapes`` entry of ``shape``: a Disk, or a simple Polygon of its
    outline (counter-clockwise; holes joined to the outer ring by a zero-width slit)."""
    if shape.params["kind"] == "disk":
        return {"type": "Disk", "diameter": float(shape.thickness)}
    rings = shape.outline(OUTLINE_STEP)
    outer, holes = rings[0], rings[1:]
    verts = [outer]
    for h in holes:
        # slit from the outer ring's first vertex to the nearest hole vertex and back
        k = int(np.argmin(np.hypot(*(h - outer[0]).T)))
        hole = np.roll(h, -k, axis=0)
        verts += [hole, hole[:1], outer[:1]]
    v = np.concatenate(verts)
    return {"type": "Polygon", "rounding_radius": 0.0, "vertices": v.tolist()}


def _bytes(obj) -> np.ndarray:
    return np.frombuffer(json.dumps(obj).encode(), dtype=np.uint8)


def _frame(conf: Configuration, step: int, hoomd, type_shapes: list[dict]):
    f = hoomd.Frame()
    f.configuration.step = int(step)
    lx, ly = conf.box
    f.configuration.box = [lx, ly, 0.0, 0.0, 0.0, 0.0]
    f.configuration.dimensions = 2
    f.particles.N = conf.n
    f.particles.types = [f"{s.params['kind']}{i}" for i, s in enumerate(conf.shapes)]
    f.particles.type_shapes = type_shapes
    f.particles.typeid = conf.species.astype(np.uint32)
    xy = conf.poses[:, :2] - np.array([lx, ly]) / 2
    xy -= np.array([lx, ly]) * np.round(xy / np.array([lx, ly]))  # into [-L/2, L/2]
    pos = np.zeros((conf.n, 3), dtype=np.float32)
    pos[:, :2] = xy
    f.particles.position = pos
    half = conf.poses[:, 2] / 2
    q = np.zeros((conf.n, 4), dtype=np.float32)
    q[:, 0], q[:, 3] = np.cos(half), np.sin(half)
    f.particles.orientation = q
    f.log["sesp/poses"] = np.ascontiguousarray(conf.poses, dtype=np.float64)
    f.log["sesp/shapes"] = _bytes([s.to_dict() for s in conf.shapes])
    f.log["sesp/provenance"] = _bytes(conf.provenance)
    return f


def write_gsd(path: str | Path, configurations, steps=None) -> Path:
    """Writes one GSD frame per configuration (one or a list) into ``path``, replacing
    it; ``steps`` numbers the frames (default 0, 1, ...)."""
    hoomd = _gsd()
    confs = [configurations] if isinstance(configurations, Configuration) else configurations
    confs = list(confs)
    if not confs or not all(isinstance(c, Configuration) for c in confs):
        raise ParameterError("configurations must be a Configuration or a non-empty list")
    steps = range(len(confs)) if steps is None else list(steps)
    path = Path(path)
    outlines: dict[tuple, list[dict]] = {}  # a trajectory's frames share their shapes
    with hoomd.open(path, mode="w") as traj:
        for c, s in zip(confs, steps, strict=True):
            key = tuple(c.shapes)
            if key not in outlines:
                outlines[key] = [type_shape(x) for x in c.shapes]
            traj.append(_frame(c, s, hoomd, outlines[key]))
    return path


def read_gsd(path: str | Path, frame: int | None = -1):
    """The configuration of GSD ``frame`` (default the last) of a file :func:`write_gsd`
    wrote; ``frame=None`` returns every frame's, as a list."""
    hoomd = _gsd()
    with hoomd.open(path, mode="r") as traj:
        if frame is None:
            return [_configuration(f, path) for f in traj]
        n = len(traj)
        if not -n <= frame < n:
            raise ParameterError(f"frame = {frame} is out of range: the file has {n} frames")
        return _configuration(traj[frame], path)


def _configuration(f, path) -> Configuration:
    if "sesp/shapes" not in f.log:
        raise ParameterError(
            f"path = {str(path)!r} was not written by sesp (no sesp/shapes log): its "
            "polygons do not say which curves they came from"
        )
    shapes = [Shape.from_dict(d) for d in json.loads(bytes(f.log["sesp/shapes"]).decode())]
    prov = json.loads(bytes(f.log["sesp/provenance"]).decode())
    lx, ly = float(f.configuration.box[0]), float(f.configuration.box[1])
    return Configuration(f.log["sesp/poses"], shapes, (lx, ly), f.particles.typeid, prov)
