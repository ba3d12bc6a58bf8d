"""GSD export and import (sesp.exchange), and sesp.load over a study's tables."""

import math

import gsd.hoomd as gsd_hoomd
import numpy as np
import polars as pl
import pytest

import sesp


def test_configuration_round_trips_through_gsd(tmp_path):
    shapes = [sesp.Shape.sesp(2, math.pi, 0.1), sesp.Shape.sesp(4, 0.0, 0.1), sesp.Shape.disk(0.3)]
    conf = sesp.disperse(shapes, (14.0, 11.0), counts=[10, 6, 8], max_failures=2000, seed=3)
    back = sesp.Configuration.read_gsd(conf.write_gsd(tmp_path / "c.gsd"))
    assert np.array_equal(back.poses, conf.poses)  # the float64 poses, bit for bit
    assert np.array_equal(back.species, conf.species) and back.box == conf.box
    assert back.shapes == conf.shapes and back.provenance == conf.provenance
    assert back.packing_fraction == conf.packing_fraction


def test_gsd_frame_is_what_other_tools_read(tmp_path):
    conf = sesp.disperse(sesp.Shape.sesp(2, math.pi, 0.1), 12.0, max_failures=2000, seed=1)
    path = conf.write_gsd(tmp_path / "c.gsd")
    with gsd_hoomd.open(path) as traj:
        f = traj[0]
    assert f.configuration.dimensions == 2 and f.particles.N == conf.n
    assert np.allclose(f.configuration.box[:2], conf.box)
    # positions in GSD's centred box, float32; orientations are rotations about z
    pos = f.particles.position.astype(np.float64)
    assert np.all(np.abs(pos[:, :2]) <= 6.0 + 1e-5) and np.all(pos[:, 2] == 0)
    d = pos[:, :2] + 6.0 - conf.poses[:, :2]
    d -= 12.0 * np.round(d / 12.0)
    assert np.abs(d).max() < 1e-5
    q = f.particles.orientation.astype(np.float64)
    angle = 2 * np.arctan2(q[:, 3], q[:, 0])
    assert np.allclose(np.angle(np.exp(1j * (angle - conf.poses[:, 2]))), 0, atol=1e-6)
    # the type shape is the true outline: its polygon area is the particle's area
    (shape,) = f.particles.type_shapes
    assert shape["type"] == "Polygon"
    v = np.array(shape["vertices"])
    area = 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    assert area == pytest.approx(conf.shapes[0].area, rel=2e-3)
    # freud takes the frame as a system: same box, same pairs within r
    import freud

    box, points = freud.locality.NeighborQuery.from_system(f).box, f.particles.position
    assert (box.Lx, box.Ly, box.is2D) == (12.0, 12.0, True)
    query = freud.locality.AABBQuery(box, points).query(points, {"r_max": 2.0, "exclude_ii": True})
    d = conf.poses[:, None, :2] - conf.poses[None, :, :2]
    d -= 12.0 * np.round(d / 12.0)
    r = np.hypot(d[..., 0], d[..., 1])
    pairs = int(np.count_nonzero((r < 2.0) & (r > 0)))  # ordered pairs, as freud counts
    assert len(query.toNeighborList()) == pairs > 0


def test_a_ring_polygon_keeps_its_hole():
    ring = sesp.Shape.sesp(2, 0.0, 0.2)
    v = np.array(sesp.exchange.type_shape(ring)["vertices"])
    area = 0.5 * np.sum(v[:, 0] * np.roll(v[:, 1], -1) - np.roll(v[:, 0], -1) * v[:, 1])
    assert area == pytest.approx(ring.area, rel=2e-3)  # annulus, not the full disk
    assert sesp.exchange.type_shape(sesp.Shape.disk(0.5)) == {"type": "Disk", "diameter": 1.0}


def test_packing_frames_as_a_trajectory(tmp_path):
    disks = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]
    run = sesp.pack(disks, [8, 8], seed=1, frame_every=0.2, rigidity=False, progress=False)
    confs = sesp.exchange.read_gsd(run.write_gsd(tmp_path / "p.gsd"), frame=None)
    assert len(confs) == len(run.frames)
    phis = [c.packing_fraction for c in confs]
    assert phis == sorted(phis)
    labels = {c.provenance["label"] for c in confs}
    assert labels == set(run.frames)
    assert np.array_equal(
        confs[-1].poses, max(run.frames.values(), key=lambda c: c.packing_fraction).poses
    )


def test_foreign_gsd_and_bad_frames_are_clear_errors(tmp_path):
    f = gsd_hoomd.Frame()
    f.particles.N = 1
    f.particles.position = np.zeros((1, 3), dtype=np.float32)
    f.configuration.box = [5, 5, 0, 0, 0, 0]
    with gsd_hoomd.open(tmp_path / "x.gsd", mode="w") as t:
        t.append(f)
    with pytest.raises(sesp.ParameterError, match="not written by sesp"):
        sesp.exchange.read_gsd(tmp_path / "x.gsd")
    with pytest.raises(sesp.ParameterError, match="frame"):
        sesp.exchange.read_gsd(tmp_path / "x.gsd", frame=3)


def test_load_gives_lazy_frames_over_a_study(tmp_path):
    pl.DataFrame({"n": [2.0, 4.0], "a_ex": [6.6, 7.1]}).write_parquet(tmp_path / "pairwise.parquet")
    pl.DataFrame({"n": [2.0], "phi": [0.5]}).write_parquet(tmp_path / "packing.parquet")
    tables = sesp.load(tmp_path)
    assert set(tables) == {"pairwise", "packing"}
    assert isinstance(tables["pairwise"], pl.LazyFrame)
    joined = tables["pairwise"].join(tables["packing"], on="n").collect()
    assert joined.to_dicts() == [{"n": 2.0, "a_ex": 6.6, "phi": 0.5}]
    with pytest.raises(sesp.ParameterError, match="no Parquet"):
        sesp.load(tmp_path / "empty")


def test_a_damaged_gsd_file_is_a_sesp_error(tmp_path):
    # bit flips gave UnicodeDecodeError / JSONDecodeError (issue #31), or could read back
    # as other poses: every frame's sesp data now carry a SHA-256
    from damage import flip_bits

    conf = sesp.disperse(sesp.Shape.sesp(2, 3.14, 0.2), 9, max_failures=200, seed=1)
    path = conf.write_gsd(tmp_path / "c.gsd")
    data = path.read_bytes()
    counts = flip_bits(
        data,
        tmp_path / "flip.gsd",
        sesp.exchange.read_gsd,
        lambda c: np.array_equal(c.poses, conf.poses) and c.box == conf.box,
        flips=150,
    )
    assert counts["refused"] > 0, counts
    back = sesp.exchange.read_gsd(path)
    assert back.box == conf.box  # the exact float64 box, not GSD's float32
    with pytest.raises(sesp.ParameterError, match="is not a file"):
        sesp.exchange.read_gsd(tmp_path / "missing.gsd")
