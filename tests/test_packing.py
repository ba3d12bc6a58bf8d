"""Packings by quasi-static compression: jamming of bidisperse disks, API, determinism."""

from __future__ import annotations

import math
import subprocess
import sys
import warnings

import numpy as np
import pytest
from subprocesses import outputs_by_threads

import sesp

DISKS = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]  # 1 : 1.4


@pytest.mark.slow
@pytest.mark.parametrize("relaxer", ["fire", "fire-mass", "lbfgs", "lbfgs-mass", "lbfgs-network"])
def test_bidisperse_disks_jam_at_084_with_z_4(relaxer):
    """Frictionless bidisperse disks (1:1.4, 50:50, N = 256) jam at φ_J ≈ 0.84 with an
    isostatic contact network, z → 4 without rattlers (O'Hern et al. 2003), whichever
    FIRE relaxes them."""
    run = sesp.pack(DISKS, [128, 128], seed=0, progress=False, relaxer=relaxer)
    assert abs(run.rlp - 0.84) < 0.01, run.rlp
    # isostatic disks: the spanning rigid cluster and the pressure onset coincide
    assert abs(run.onset - run.rlp) <= 1e-3
    assert abs(run._z_at(run.rlp) - 4.0) < 0.2
    assert run.rcp > run.rlp
    assert run.table["converged"].all()


def test_auto_relaxer_is_lbfgs_without_friction_and_fire_with_it():
    """The default relaxer minimises the energy where there is one (frictionless) and
    runs FIRE where tangential springs make the forces non-conservative; the run records
    the one that ran."""
    plain = sesp.pack(DISKS, [8, 8], seed=1, progress=False, until="onset")
    assert plain.parameters["relaxer"] == "lbfgs"
    rough = sesp.pack(DISKS, [8, 8], seed=1, progress=False, until="onset", friction=0.5)
    assert rough.parameters["relaxer"] == "fire"
    same = sesp.pack(DISKS, [8, 8], seed=1, progress=False, until="onset", relaxer="lbfgs")
    assert same.table.drop("seconds").equals(plain.table.drop("seconds"), null_equal=True)


def test_small_disk_packing_and_table():
    run = sesp.pack(DISKS, [16, 16], seed=1, progress=False)
    t = run.table
    assert {"phi", "z", "z_nonrattler", "pressure", "max_overlap", "steps"} <= set(t.columns)
    assert t["phi"].is_sorted() and t["phi"][0] == pytest.approx(0.1)
    assert 0.75 < run.rlp < 0.9 and 3.5 < run._z_at(run.rlp) < 4.5
    below = t.filter(t["phi"] < run.rlp)
    assert (below["pressure"] / 1.0 <= 1e-7).all()  # unjammed states carry no load
    assert set(run.frames) >= {"start", "rlp", "rcp", "last"}
    f = run.frames["rlp"]
    assert f.packing_fraction == pytest.approx(run.rlp, rel=1e-9)
    assert len(run.contacts["rlp"]) > 0
    assert run.table.filter(t["phi"] <= run.rcp)["max_overlap"].max() <= 0.05


DETERMINISM = """
import sesp
run = sesp.pack([sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)], [12, 12], seed=3,
                progress=False, phi_max=0.6)
t = run.table.drop("seconds")
print(sesp.num_threads(), t.hash_rows().sum(), repr(run.frames["last"].poses.sum()))
"""


def test_same_run_on_one_and_two_threads():
    out = outputs_by_threads(DETERMINISM)
    assert [o[0] for o in out] == ["1", "2"] and out[0][1:] == out[1][1:]


DETERMINISM_LBFGS = """
import math, sesp
run = sesp.pack(sesp.Shape.sesp(2, math.pi, 0.2), 24, seed=2, relaxer="{relaxer}",
                rigidity=False, until="onset", progress=False)
t = run.table.drop("seconds")
print(sesp.num_threads(), t.hash_rows().sum(), repr(run.frames["last"].poses.sum()))
"""


def test_lbfgs_relaxes_flat_faces_and_cusps_to_rest():
    """On the C¹ contact law L-BFGS needs no warning for faces and cusps: every state
    it accepts is at rest, none stalled (on point contacts their energy was kinked)."""
    for n in (0.5, 8):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            run = sesp.pack(
                sesp.Shape.sesp(n, math.pi, 0.2),
                16,
                relaxer="lbfgs",
                phi_max=0.12,
                rigidity=False,
                progress=False,
            )
        t = run.table
        assert t.height > 0 and t["converged"].all() and not t["stalled"].any(), n


@pytest.mark.parametrize("relaxer", ["lbfgs", "lbfgs-mass", "lbfgs-network"])
def test_lbfgs_same_run_on_one_and_two_threads(relaxer):
    """L-BFGS's dot products, masses and line search are sums in body order: the same
    bits."""
    out = outputs_by_threads(DETERMINISM_LBFGS.format(relaxer=relaxer))
    assert [o[0] for o in out] == ["1", "2"] and out[0][1:] == out[1][1:]


@pytest.mark.parametrize(
    "kwargs,name",
    [
        ({"phi_start": 0.7}, "phi_start"),
        ({"stiffness": 0}, "stiffness"),
        ({"stiffness": -1}, "stiffness"),
        ({"relaxer": "verlet"}, "relaxer"),
        ({"relaxer": "lbfgs", "friction": 0.3}, "relaxer = 'lbfgs' with friction"),
        ({"relaxer": "lbfgs-mass", "friction": 0.3}, "relaxer = 'lbfgs-mass' with friction"),
        ({"relaxer": "lbfgs-network", "friction": 0.3}, "relaxer = 'lbfgs-network' with friction"),
        ({"counts": [3]}, "counts"),
        ({"phi_step": 0}, "phi_step"),
        ({"tolerance": float("nan")}, "tolerance"),
        # issue #31: an OverflowError, "pose_a = (NaN, ...)", a BoxTooSmallError about a
        # box the user never gave, millions placed before a no, a TypeError
        ({"counts": [2**64, 0]}, r"counts\[0\] = 18446744073709551616 must be"),
        ({"counts": ["a", 1]}, r"counts\[0\] = 'a'"),
        ({"counts": True}, "counts = True"),
        ({"stiffness": 1e300}, r"stiffness = 1e\+300 is out of range: 1e-12 <= stiffness"),
        ({"shapes": sesp.Shape.sesp(2, 3.14), "counts": 4}, r"counts = \[4\]: the start box"),
        ({"shapes": sesp.Shape.disk(0.5), "counts": 10**12}, r"counts = \[1000000000000\].*needs"),
        ({"phi_step": 1e-12}, r"phi_step = 1e-12 is out of range.*increments"),
        ({"checkpoint": 5}, "checkpoint = 5 must be a file path"),
        ({"early_verdict": "yes"}, "early_verdict = 'yes' must be True or False"),
        ({"checkpoint": "no/such/folder/run.ckpt"}, "folder 'no/such/folder' does not exist"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, name):
    args = {"shapes": DISKS, "counts": [8, 8], "progress": False}
    args.update(kwargs)
    with pytest.raises(sesp.ParameterError, match=name):
        sesp.pack(**args)


def test_write_parquet(tmp_path):
    import json

    import polars as pl

    run = sesp.pack(DISKS, [8, 8], seed=2, progress=False, phi_max=0.5)
    path = run.write_parquet(tmp_path / "pack.parquet")
    meta = json.loads(pl.read_parquet_metadata(path)["sesp"])
    assert meta["kind"] == "packing" and meta["parameters"]["seed"] == 2
    assert np.allclose(meta["frames"]["last"]["poses"], run.frames["last"].poses)
    assert pl.read_parquet(path).equals(run.table)


def test_cli_pack(tmp_path):
    out = tmp_path / "pack.parquet"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "sesp",
            "pack",
            "--disks",
            "--count",
            "24",
            "--quiet",
            "--out",
            str(out),
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    assert res.stdout.startswith("RLP (spanning rigid cluster)") and out.stat().st_size > 1000
    # the same run with RLP by the rigidity matrix, and with no rigidity at all
    base = [sys.executable, "-m", "sesp", "pack", "--disks", "--count", "24", "--quiet"]
    by = {
        how: subprocess.run(
            [*base, "--rigidity", how], capture_output=True, text=True, check=True
        ).stdout
        for how in ("pebble", "matrix", "none")
    }
    rlp = {how: text.split("φ = ")[1].split(",")[0] for how, text in by.items()}
    assert rlp["matrix"] == rlp["pebble"] and rlp["none"] == "nan", rlp


def test_jammed_disks_have_a_spanning_rigid_cluster():
    """At the jamming onset the non-rattlers form a rigid cluster that wraps the box
    both ways ((2, 3) game on the centres), with z_nr near the isostatic 4."""
    run = sesp.pack(DISKS, [32, 32], seed=0, progress=False)
    r = run.rigidity("rlp")
    assert r.spans == (True, True)
    assert r.largest_cluster_fraction() > 0.8
    assert r.rattler.sum() == round(
        run.table.filter(run.table["phi"] == run.rlp)["rattler_fraction"][0] * 64
    )
    last = run.rigidity("last")
    assert last.spans == (True, True)


def _net_forces(frame, contacts):
    """Net force and torque (about each origin) per body from a contacts table, summed
    in NumPy: an independent check of the Rust relaxation's rest claim."""
    n = len(frame.poses)
    i, j = contacts["i"].to_numpy(), contacts["j"].to_numpy()
    fj = np.column_stack([contacts["fx"].to_numpy(), contacts["fy"].to_numpy()])
    force = np.zeros((n, 2))
    torque = np.zeros(n)
    np.add.at(force, j, fj)
    np.add.at(force, i, -fj)
    np.add.at(torque, i, contacts["torque_i"].to_numpy())
    np.add.at(torque, j, contacts["torque_j"].to_numpy())
    return force, torque, np.hypot(fj[:, 0], fj[:, 1]).mean()


@pytest.mark.slow
@pytest.mark.parametrize("relaxer", ["fire", "fire-mass", "lbfgs", "lbfgs-mass", "lbfgs-network"])
def test_semicircles_jam_hypostatic_and_at_rest(relaxer):
    """Frictionless semicircular arcs (n = 2, ψ = π, t = 0.2): the relaxations reach rest
    by the documented force criterion (checked here from the contact table), and the
    jammed network is hypostatic or isostatic, z ≤ 2·3 without rattlers (the small excess
    allowed is the pressure above onset, P/k ~ 1e-6, 0.1 contacts per body at most)."""
    shape = sesp.Shape.sesp(2, np.pi, thickness=0.2)
    run = sesp.pack(shape, 64, seed=1, progress=False, relaxer=relaxer)
    assert 0.38 < run.onset < 0.5, run.onset  # (the paper's LAMMPS runs: onset near 0.37)
    assert run.rcp > run.onset
    # a spanning rigid cluster needs z ≈ 6: hypostatic packings reach it later, if at all
    assert np.isnan(run.rlp) or run.rlp >= run.onset
    assert run.table["converged"].all()
    z = run._z_at(run.onset)
    assert 4.0 < z <= 6.1, z
    frame, cts = run.frames["onset"], run.contacts["onset"]
    force, torque, mean = _net_forces(frame, cts)
    # R of the polyline the run searched contacts with (search_tolerance 1e-3): its
    # bounding radius includes the chord error, 1.101 against 1.10001
    searched = sesp.Shape.sesp(2, np.pi, thickness=0.2, tolerance=1e-3)
    r = searched.bounding_radius
    # |F| ≤ 1e-4 F̄ and |τ| / R ≤ 1e-4 F̄ on every body (the default tolerance)
    assert np.hypot(force[:, 0], force[:, 1]).max() <= 1.0001e-4 * mean
    assert np.abs(torque / r).max() <= 1.0001e-4 * mean


def test_rings_touch_like_disks_of_their_outer_radius():
    """A closed ring (n = 2, ψ = 0) is, for contacts, a disk of its outer radius: in a
    jammed disk packing with the disks swapped for rings, every contact keeps its depth
    and normal (to rounding), and no torque arises (all normals pass the centres)."""
    t = 0.2
    disk = sesp.Shape.disk(1 + t / 2)
    run = sesp.pack(disk, 24, seed=3, progress=False)
    frame = run.frames["rlp"]
    ring = sesp.Shape.sesp(2, 0.0, thickness=t)
    poses, box = frame.poses, frame.box
    checked = 0
    for a in range(len(poses)):
        for b in range(a + 1, len(poses)):
            cd = sesp.contacts(disk, poses[a], disk, poses[b], box)
            cr = sesp.contacts(ring, poses[a], ring, poses[b], box)
            assert len(cd) == len(cr), (a, b)
            if len(cd):
                checked += 1
                assert cr.depths[0] == pytest.approx(cd.depths[0], abs=1e-10)
                assert np.allclose(cr.normals[0], cd.normals[0], atol=1e-9)
                arm = cr.points[0] - poses[a, :2]
                assert abs(arm[0] * cr.normals[0, 1] - arm[1] * cr.normals[0, 0]) < 1e-9
    assert checked >= len(poses)  # a jammed network: at least one contact per body


@pytest.mark.slow
def test_circular_rings_jam_like_monodisperse_disks():
    """Closed circular rings (n = 2, ψ = 0) pack like disks of their outer radius: their
    normals all pass through the centres, so frictionless contacts hold only their two
    translations (:attr:`Shape.round`). Counted as bodies needing 4 contacts, every
    jammed ring was a rattler and the run reached RCP with no onset. Now the onset has a
    backbone with the disks' isostatic z >= 4 (below 5: the bisection's 1e-3 in φ is
    0.7 % of φ_J ≈ 0.15, so the onset state is pressed a little past it), a spanning
    rigid cluster ((2, 3) game) comes with it, and the outer disks' fraction there is a
    monodisperse disk packing's random jamming, 0.82-0.85 (partly ordered up to the
    crystal's 0.907; bounds here 0.78-0.90 for 64 bodies)."""
    t = 0.1
    ring = sesp.Shape.sesp(2, 0.0, t)
    assert ring.round and sesp.Shape.disk(0.5).round
    assert not sesp.Shape.sesp(2, 0.1, t).round and not sesp.Shape.sesp(4, 0.0, t).round
    run = sesp.pack(ring, 64, seed=1, phi_start=0.05, progress=False)
    jammed = _assert_at_rest_with_a_backbone(run)
    outer = math.pi * (1 + t / 2) ** 2 / ring.area
    assert 0.78 < run.onset * outer < 0.90, run.onset * outer
    onset = jammed.row(0, named=True)
    assert 3.9 <= onset["z_nonrattler"] < 5.0, onset
    assert run.rlp == pytest.approx(run.onset, abs=2e-3), (run.rlp, run.onset)


@pytest.mark.parametrize("stiffness", [1e-3, 1e3])
def test_stiffness_spanning_six_decades_gives_the_same_jamming(stiffness):
    """Hertz k only sets the force scale: with the onset criterion on P/k and the time
    step from the contact stiffness, k = 1e-3 and 1e3 jam where k = 1 does (the
    trajectories differ only by rounding, so to the bisection's precision)."""
    ref = sesp.pack(DISKS, [16, 16], seed=2, progress=False)
    run = sesp.pack(DISKS, [16, 16], seed=2, stiffness=stiffness, progress=False)
    assert np.isfinite(run.table["pressure"].to_numpy()).all()
    assert run.table["converged"].all()
    assert abs(run.rlp - ref.rlp) <= 2e-3, (run.rlp, ref.rlp)
    assert abs(run._z_at(run.rlp) - ref._z_at(ref.rlp)) < 0.3


def test_too_few_particles_end_the_run_instead_of_raising():
    """Six semicircles reach a box smaller than twice their widest pair before jamming:
    the run stops there (box_limited), keeping its rows, instead of failing mid-run."""
    run = sesp.pack(sesp.Shape.sesp(2, np.pi, thickness=0.2), 6, seed=0, progress=False)
    assert run.box_limited
    assert len(run.table) > 3 and run.table["converged"].all()
    side = min(run.frames["last"].box)
    assert side >= 4 * sesp.Shape.sesp(2, np.pi, thickness=0.2).bounding_radius * 0.999


def _assert_at_rest_with_a_backbone(run):
    """Every accepted increment at rest by the force criterion and none stalled; the
    onset found, no later than RCP; every jammed state with fewer than half its bodies
    rattlers. Returns the jammed rows."""
    t = run.table
    assert t["converged"].all(), t.filter(~t["converged"])["phi", "steps", "stalled"]
    assert not t["stalled"].any()
    assert np.isfinite(run.onset) and run.onset <= run.rcp, (run.onset, run.rcp)
    jammed = t.filter(t["jammed"])
    assert jammed.height > 0 and (jammed["rattler_fraction"] < 0.5).all()
    return jammed


@pytest.mark.slow
def test_flat_faced_chevrons_relax_to_rest_at_every_increment():
    """n = 1 (straight faces): under point contacts a face pressed on a face had no
    single deepest point, the energy was kinked at its minimum and every jammed
    increment stalled. Under the elastic-foundation law the energy is smooth: every
    accepted increment is at rest by the force and torque criterion, no stall guard
    fires, and the onset comes before RCP with a backbone of non-rattlers."""
    chevron = sesp.Shape.sesp(1, "180deg", 0.3)
    run = sesp.pack(chevron, 16, seed=0, progress=False)
    _assert_at_rest_with_a_backbone(run)
    assert 0.4 < run.onset < run.rcp < 0.7, (run.onset, run.rcp)


@pytest.mark.slow
@pytest.mark.parametrize(
    "n",
    [0.5, 1, 8, pytest.param(50, marks=pytest.mark.longest)],
    ids=lambda n: f"n={n:g}",
)
def test_faces_and_cusps_relax_to_rest_at_every_increment(n):
    """64 half-shapes (psi = pi, t = 0.2) of cusps (n = 0.5), straight faces (n = 1) and
    squircle sides (n = 8, and n = 50: near-square, centre-line corners of radius 0.028),
    compressed to RCP with the default relaxer: every accepted increment is at rest by the
    force criterion, none stalled; the onset comes no later than RCP, and a jammed state
    has a backbone (fewer than half its bodies rattlers)."""
    run = sesp.pack(sesp.Shape.sesp(n, math.pi, 0.2), 64, seed=1, progress=False)
    _assert_at_rest_with_a_backbone(run)


@pytest.mark.slow
def test_closed_squircles_jam_with_a_backbone():
    """Closed squircle rings (n = 8, psi = 0) press side to side. On point contacts each
    face gave one contact, every body was a rattler and the run ended with no onset; on
    the patch law a face contact counts two bars, so the jammed state has a backbone
    and every row is at rest."""
    run = sesp.pack(sesp.Shape.sesp(8, 0.0, 0.1), 32, seed=1, phi_start=0.05, progress=False)
    jammed = _assert_at_rest_with_a_backbone(run)
    assert (jammed["z_nonrattler"] >= 3.0).all()


def test_frames_at_chosen_increments():
    """frame_every keeps the first accepted state at or past each multiple of φ, with its
    contacts; nothing extra without it."""
    run = sesp.pack(DISKS, [10, 10], seed=2, progress=False, frame_every=0.1)
    chosen = sorted(k for k in run.frames if k.startswith("phi="))
    phis = run.table["phi"].to_list()
    for k, target in zip(chosen, [0.2, 0.3, 0.4, 0.5, 0.6, 0.7], strict=False):
        phi = run.frames[k].packing_fraction
        # at or past the multiple, and no accepted increment between the two
        assert phi >= target - 1e-9 and not any(target - 1e-9 <= p < phi - 1e-9 for p in phis)
        assert k in run.contacts
    assert len(chosen) >= 6
    plain = sesp.pack(DISKS, [10, 10], seed=2, progress=False)
    assert not any(k.startswith("phi=") for k in plain.frames)
    assert plain.table.equals(run.table.with_columns(plain.table["seconds"]))
    with pytest.raises(sesp.ParameterError, match="frame_every"):
        sesp.pack(DISKS, [10, 10], frame_every=1.5)


def test_rlp_by_the_rigidity_matrix_matches_the_game_for_disks():
    """pack(rigidity="matrix") decides each state's rigidity by the rank of its
    rigidity matrix. Frictionless disks are generic enough for the count, so RLP is the
    same state, with the same spanning cluster; elsewhere the choice is checked."""
    disks = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]
    game = sesp.pack(disks, [12, 12], seed=3, progress=False)
    matrix = sesp.pack(disks, [12, 12], seed=3, rigidity="matrix", progress=False)
    assert not math.isnan(game.rlp) and matrix.rlp == game.rlp
    assert matrix.table["spans"].to_list() == game.table["spans"].to_list()
    assert np.allclose(matrix.table["rigid_fraction"], game.table["rigid_fraction"])
    with pytest.raises(sesp.errors.ParameterError, match="rigidity"):
        sesp.pack(disks, [12, 12], rigidity="svd", progress=False)
    with pytest.raises(sesp.errors.ParameterError, match="rigidity.*3000 bodies"):
        sesp.pack(disks, [1600, 1600], rigidity="matrix", progress=False, max_steps=10)


def test_very_many_increments_warn_with_the_estimate():
    with pytest.warns(UserWarning, match=r"phi_step = 1e-05 takes up to 4.2e\+04 increments"):
        with pytest.raises(KeyboardInterrupt):
            sesp.pack(DISKS, [8, 8], phi_step=1e-5, phi_max=0.52, progress=_stop)


def _stop(done, total):
    raise KeyboardInterrupt


def test_the_steps_after_the_last_row_are_counted():
    # the trial past RCP that ends a run is in no row; its steps were counted nowhere
    run = sesp.pack(DISKS, [8, 8], seed=1, progress=False)
    assert not math.isnan(run.rcp) and not run.interrupted
    assert run.steps_after_last_row > 0
