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

import hashlib
import json
import math
from pathlib import Path

import numpy as np

from .configuration import Configuration, _check_in_box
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
    log = {
        "sesp/poses": np.ascontiguousarray(conf.poses, dtype="<f8"),
        "sesp/box": np.array([lx, ly], dtype="<f8"),
        "sesp/species": np.ascontiguousarray(conf.species, dtype="<i4"),
        "sesp/shapes": _bytes([s.to_dict() for s in conf.shapes]),
        "sesp/provenance": _bytes(conf.provenance),
    }
    log["sesp/sha256"] = np.frombuffer(_digest(log).encode(), dtype=np.uint8)
    f.log.update(log)
    return f


#: the frame log entries the checksum covers, in its order
_LOGGED = ("sesp/poses", "sesp/box", "sesp/species", "sesp/shapes", "sesp/provenance")


def _digest(log) -> str:
    """SHA-256 of a frame's exact sesp data (float64 poses and box, species, shapes
    and provenance JSON): GSD itself keeps no checksum, and a flipped bit must not read
    back as another configuration."""
    h = hashlib.sha256(b"sesp gsd frame 1\0")
    for key in _LOGGED:
        a = np.asarray(log[key])
        h.update(key.encode() + b"\0" + str(a.dtype.str).encode() + b"\0")
        h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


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
    wrote; ``frame=None`` returns every frame's, as a list. Each frame's sesp data are
    checked against the SHA-256 written with them; a damaged or foreign file is a
    :class:`ParameterError` naming the path."""
    hoomd = _gsd()
    if frame is not None and (isinstance(frame, bool) or not isinstance(frame, int)):
        raise ParameterError(f"frame = {frame!r} must be an integer or None")
    if not Path(path).is_file():
        raise ParameterError(f"path = {str(path)!r} is not a file")
    try:
        with hoomd.open(path, mode="r") as traj:
            if frame is None:
                return [_configuration(f, path) for f in traj]
            n = len(traj)
            if not -n <= frame < n:
                raise ParameterError(f"frame = {frame} is out of range: the file has {n} frames")
            return _configuration(traj[frame], path)
    except ParameterError:
        raise
    except Exception as e:  # gsd's own errors on a damaged file: OSError, RuntimeError, ...
        raise ParameterError(
            f"path = {str(path)!r} is not a readable sesp GSD file ({type(e).__name__}: {e})"
        ) from None


def _configuration(f, path) -> Configuration:
    if "sesp/shapes" not in f.log:
        raise ParameterError(
            f"path = {str(path)!r} was not written by sesp (no sesp/shapes log): its "
            "polygons do not say which curves they came from"
        )
    if "sesp/sha256" in f.log:
        if any(k not in f.log for k in _LOGGED):
            raise ParameterError(f"path = {str(path)!r}: a frame lacks part of its sesp log")
        stored = bytes(np.asarray(f.log["sesp/sha256"], dtype=np.uint8)).decode("ascii", "replace")
        if stored != _digest(f.log):
            raise ParameterError(
                f"path = {str(path)!r}: a frame's sesp data do not match their checksum "
                "(the file is damaged)"
            )
        lx, ly = (float(v) for v in f.log["sesp/box"])
        species = f.log["sesp/species"]
    else:  # written before the checksum: the box as GSD keeps it (float32)
        lx, ly = float(f.configuration.box[0]), float(f.configuration.box[1])
        species = f.particles.typeid
    try:
        shapes = [Shape.from_dict(d) for d in json.loads(bytes(f.log["sesp/shapes"]).decode())]
        prov = json.loads(bytes(f.log["sesp/provenance"]).decode())
    except (UnicodeDecodeError, json.JSONDecodeError, TypeError) as e:
        raise ParameterError(
            f"path = {str(path)!r}: a frame's sesp log does not parse ({e})"
        ) from None
    conf = Configuration(f.log["sesp/poses"], shapes, (lx, ly), species, prov)
    _check_in_box(conf, str(path))
    return conf
