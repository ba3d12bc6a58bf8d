"""LAMMPS export: disc chains against known areas, the files LAMMPS reads, and the
protocol run by LAMMPS itself (the lammps wheel is a test dependency)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import sesp
from sesp import lammps

SEMI = sesp.Shape.sesp(2.0, math.pi, 0.2)
DISKS = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]


def straight_chain_area(length: float, t: float, gaps: int) -> float:
    """Union of gaps + 1 discs of diameter t spaced evenly on a segment: each gap adds
    a disc minus its lens with the previous one (exact for a straight chain)."""
    r, d = t / 2, length / gaps
    lens = 2 * r * r * math.acos(d / (2 * r)) - d / 2 * math.sqrt(4 * r * r - d * d)
    return math.pi * r * r + gaps * (math.pi * r * r - lens)


def test_a_disk_is_one_disc_and_a_chain_follows_the_centre_line():
    assert np.array_equal(lammps.disc_chain(DISKS[0]), [[0.0, 0.0]])
    c = lammps.disc_chain(SEMI, spacing=0.5)
    gaps = np.hypot(*np.diff(c, axis=0).T)
    assert gaps.max() <= 0.5 * SEMI.thickness + 1e-12
    assert np.ptp(gaps) < 1e-4  # uniform in arc length (chords of the fine polyline)
    # on the unit semicircle, both ends included
    assert np.abs(np.hypot(*c.T) - 1).max() < 1e-4
    assert np.allclose(c[[0, -1]], SEMI.vertices[[0, -1]])
    ring = sesp.Shape.sesp(2.0, 0.0, 0.2)
    closed = lammps.disc_chain(ring, spacing=0.5)
    assert np.hypot(*(closed[0] - closed[-1])) == pytest.approx(2 * math.pi / len(closed), rel=1e-3)


@pytest.mark.parametrize("spacing", [0.25, 0.5, 1.0])
def test_chain_area_of_a_rod_is_the_exact_union(spacing):
    rod = sesp.Shape.rod(2.0, 0.2)
    gaps = len(lammps.disc_chain(rod, spacing)) - 1
    exact = straight_chain_area(2.0, 0.2, gaps)
    assert lammps.chain_area(rod, spacing) == pytest.approx(exact, rel=1e-3)
    # and short of the capsule by the scallops between discs
    assert exact < rod.area


def test_the_corrugation_costs_what_the_docs_say():
    # semicircle t = 0.2: -4 % at spacing 0.5, -1 % at 0.25 (the straight-chain law
    # gives 4.3 % and 1.05 %; the curvature opens the scallops on the outer side)
    err = {s: lammps.chain_area(SEMI, s) / SEMI.area - 1 for s in (0.25, 0.5)}
    assert -0.045 < err[0.5] < -0.035
    assert -0.012 < err[0.25] < -0.009


def test_the_files_hold_the_configuration(tmp_path):
    run = sesp.pack(SEMI, 16, seed=0, rigidity=False, progress=False, phi_max=0.2)
    conf = run.frames["start"]
    meta = lammps.write_lammps(tmp_path, conf, spacing=0.5)
    per = len(lammps.disc_chain(SEMI, 0.5))
    assert meta["atoms"] == 16 * per and meta["discs"] == [per]
    lines = (tmp_path / "sesp.data").read_text().splitlines()
    k = lines.index("Atoms # hybrid")
    atoms = np.array([[float(v) for v in line.split()] for line in lines[k + 2 :]])
    assert len(atoms) == 16 * per
    lx, ly = conf.box
    assert (atoms[:, 2] >= 0).all() and (atoms[:, 2] < lx).all()
    assert (atoms[:, 3] >= 0).all() and (atoms[:, 3] < ly).all()
    # unwrapped with the image flags, body b's discs are the chain at b's pose
    for b in (0, 7, 15):
        mine = atoms[atoms[:, 7] == b + 1]
        xy = mine[:, 2:4] + mine[:, 8:10] * [lx, ly]
        x, y, a = conf.poses[b]
        c = lammps.disc_chain(SEMI, 0.5)
        want = np.column_stack(
            [
                x + np.cos(a) * c[:, 0] - np.sin(a) * c[:, 1],
                y + np.sin(a) * c[:, 0] + np.cos(a) * c[:, 1],
            ]
        )
        assert np.allclose(xy, want, atol=1e-12)
        assert np.allclose(mine[:, 5], SEMI.thickness)
    assert meta["phi_start"] == pytest.approx(conf.packing_fraction, rel=1e-12)
    script = (tmp_path / "in.sesp").read_text()
    assert script.count("pair_coeff") == 1 and "rigid/small molecule" in script
    mol = (tmp_path / "molecule.0.txt").read_text()
    assert f"{per} atoms" in mol


def test_bad_spacing_is_named():
    with pytest.raises(sesp.ParameterError, match="spacing"):
        lammps.disc_chain(SEMI, spacing=0.0)
    with pytest.raises(sesp.ParameterError, match="spacing"):
        lammps.disc_chain(SEMI, spacing=2.0)


def test_lammps_jams_a_disk_crystal_where_its_discs_touch(tmp_path):
    # a known answer: 16 equal disks on a triangular lattice, compressed affinely, are
    # force-free until neighbours touch at φ = π / (2√3) = 0.9069 and jammed right
    # after, so the bisection must end within its precision above that
    a, cells = 1.2, 4
    pts = [
        ((i + 0.5 * (j % 2)) * a, j * a * math.sqrt(3) / 2)
        for j in range(cells)
        for i in range(cells)
    ]
    box = (cells * a, cells * a * math.sqrt(3) / 2)
    conf = sesp.Configuration(np.column_stack([pts, np.zeros(16)]), DISKS[0], box)
    lammps.write_lammps(tmp_path, conf, phi_step=0.05, precision=1e-3)
    got = lammps.run(tmp_path, timeout=300)
    touch = math.pi / (2 * math.sqrt(3))
    assert touch <= got.onset <= touch + 1e-3
    # the final state read back is the lattice, compressed: poses scale with the box
    scale = got.final.box[0] / box[0]
    assert np.allclose(got.final.poses[:, :2], conf.poses[:, :2] * scale, atol=1e-6)
    below = got.table.filter(~got.table["jammed"])
    # unjammed rows are below contact; their pressure relaxed under 1 % of the criterion
    # (exactly 0 on the way up, what a decompression leaves on the way down)
    assert below["phi"].max() < touch and below["pressure"].max() < 1e-9


@pytest.mark.slow
def test_lammps_runs_semicircle_chains_to_an_onset(tmp_path):
    # rigid chains of 33 discs: the script runs, the bodies stay whole (no lost atoms:
    # LAMMPS stops on those) and it finds an onset near sesp's
    run = sesp.pack(SEMI, 16, seed=0, rigidity=False, progress=False)
    lammps.write_lammps(tmp_path, run.frames["start"], phi_step=0.05, precision=5e-3)
    got = lammps.run(tmp_path, timeout=900)
    assert abs(got.onset - run.onset) < 0.03
    # read back: every disc where its body's fitted pose puts it (rigid to rounding)
    assert got.rigid_error < 1e-9
    assert got.final.packing_fraction == pytest.approx(got.onset, abs=1e-9)


def test_a_lammps_run_stopped_at_its_budget_returns_the_states_it_finished(tmp_path):
    # 64 semicircle chains take minutes to their onset: stopped after 4 s, the run
    # says so, has no onset or final state, and keeps the rows LAMMPS had written
    from sesp.packing import start_configuration

    start = start_configuration([SEMI], [64], 0, 0.1)
    lammps.write_lammps(tmp_path, start, phi_step=0.02, precision=1e-3)
    with pytest.raises(sesp.ParameterError, match="budget"):
        lammps.run(tmp_path, budget=0.0)
    got = lammps.run(tmp_path, budget=4.0)
    assert got.stopped and math.isnan(got.onset) and got.final is None
    assert 4.0 <= got.seconds < 10.0
    assert "stopped at its budget" in repr(got)
    # what was written is the first compression states, each 0.02 denser
    phi = got.table["phi"].to_numpy()
    assert len(phi) >= 1 and np.allclose(np.diff(phi), 0.02, atol=1e-9)
    assert phi[0] == pytest.approx(start.packing_fraction + 0.02, abs=1e-9)


def test_a_packing_scene_exports_its_start_and_knobs(tmp_path):
    from sesp.cli import main
    from sesp.packing import start_configuration

    scene = sesp.Scene(
        "packing",
        DISKS,
        counts=[8, 8],
        observables=["onset"],
        seed=5,
        stiffness=2.0,
        accuracy={"phi_step": 0.03},
        replicas=2,
        name="disks",
    )
    toml = tmp_path / "scene.toml"
    scene.to_toml(toml)
    assert main(["lammps", str(toml), "--out", str(tmp_path / "out"), "--replica", "1"]) == 0
    meta = json.loads((tmp_path / "out" / "sesp.json").read_text())
    start = start_configuration(DISKS, [8, 8], 6, scene.knob("phi_start"))
    assert meta["box"] == list(start.box) and meta["bodies"] == 16
    assert meta["protocol"]["phi_step"] == 0.03 and meta["protocol"]["stiffness"] == 2.0
    # the data file holds replica 1's start (seed 5 + 1), the very dispersion pack uses
    lines = (tmp_path / "out" / "sesp.data").read_text().splitlines()
    k = lines.index("Atoms # hybrid")
    xy = np.array([[float(v) for v in line.split()[2:4]] for line in lines[k + 2 :]])
    assert np.allclose(xy, start.poses[:, :2] % start.box, atol=1e-12)
    pair = sesp.Scene("pairwise", [SEMI, SEMI], observables=["excluded_area"])
    with pytest.raises(sesp.ParameterError, match="only packing scenes"):
        lammps.write_scene(tmp_path / "x", pair)


def test_lammps_reads_the_molecule_templates(tmp_path):
    # the templates are for creating more bodies in LAMMPS (create_atoms ... mol): it
    # must parse them and see the chain's discs, diameters and masses
    import subprocess

    conf = sesp.Configuration([[1.0, 1.0, 0.0], [4.0, 4.0, 1.0]], SEMI, (8.0, 8.0))
    meta = lammps.write_lammps(tmp_path, conf)
    (tmp_path / "in.mol").write_text(
        "units lj\ndimension 2\natom_style hybrid sphere molecular\nread_data sesp.data\n"
        "molecule arc molecule.0.txt\n"
        "create_atoms 0 single 6.0 1.0 0.0 mol arc 7 units box\n"
        "write_dump all custom atoms.txt id mol diameter mass\n"
    )
    exe = lammps.executable()
    env = lammps._environment(exe)
    subprocess.run(
        [str(exe), "-in", "in.mol", "-log", "none", "-screen", "none"],
        cwd=tmp_path,
        env=env,
        check=True,
        timeout=60,
    )
    rows = np.loadtxt(tmp_path / "atoms.txt", skiprows=9)
    per = meta["discs"][0]
    assert len(rows) == 3 * per and set(rows[:, 1]) == {1, 2, 3}
    assert np.allclose(rows[:, 2], SEMI.thickness)
    # the template's masses make the body weigh its true area (in.sesp sets the data
    # file's bodies the same way)
    assert rows[rows[:, 1] == 3, 3].sum() == pytest.approx(SEMI.area, rel=1e-5)  # dump: 6 digits
