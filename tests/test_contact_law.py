"""The packings' contact law seen from Python (`sesp.contact_forces`), against its
closed forms: Hertz between disks, k′ L δ between flat faces (k′ = 3/(4√2) k), one bar
for a curved contact and two for faces pressed together (docs/decisions.md)."""

import math

import pytest

import sesp

FOUNDATION = 0.75 / math.sqrt(2.0)


def test_disks_stay_exactly_hertzian():
    a, b = sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)
    delta = 0.01
    t = sesp.contact_forces(a, (0, 0, 0), b, (1.2 - delta, 0, 0), stiffness=2.0)
    assert t.height == 1
    assert t["fx"][0] == pytest.approx(2.0 * delta**1.5, rel=1e-12)
    assert t["fy"][0] == pytest.approx(0.0, abs=1e-15)
    assert t["depth"][0] == pytest.approx(delta, rel=1e-12)
    assert t["bars"][0] == 1


def test_faces_pressed_together_are_a_line_spring_of_two_bars():
    """Two near-squares (n = 50) side by side, pressed by δ: a linear spring (F doubles
    with δ, where Hertz would grow 2^1.5 = 2.83-fold) of stiffness k′ L, L ≈ 2 the flat
    part of the side; the force along the face normal, no torque about the line
    through both centres, two bars."""
    square = sesp.Shape.sesp(50, 0, 0.1)
    gap = 2.0 + square.thickness
    forces = []
    for delta in (1e-3, 2e-3):
        t = sesp.contact_forces(square, (0, 0, 0), square, (gap - delta, 0, 0))
        assert t.height == 1
        row = t.row(0, named=True)
        assert row["bars"] == 2
        assert 1.8 < row["length"] < 2.0
        assert 1.8 < row["fx"] / (FOUNDATION * delta) < 2.0
        assert abs(row["fy"]) < 1e-9 * row["fx"]
        assert abs(row["torque_b"]) < 1e-9 * row["fx"]
        forces.append(row["fx"])
    assert forces[1] / forces[0] == pytest.approx(2.0, abs=0.05)


def test_a_face_turned_by_a_hair_changes_by_a_hair():
    """The point-contact law jumped between the face's ends here; this one responds
    linearly: the torque changes by the face's rotational stiffness k′ L³/12 times the
    turn, the same either way, and the force by less."""
    square = sesp.Shape.sesp(50, 0, 0.1)
    gap = 2.0 + square.thickness - 5e-3
    hair = 1e-7
    rows = [
        sesp.contact_forces(square, (0, 0, 0), square, (gap, 0, turn)).row(0, named=True)
        for turn in (-hair, 0.0, hair)
    ]
    rotational = FOUNDATION * 2.0**3 / 12.0
    for key in ("fx", "fy", "torque_a", "torque_b"):
        minus, mid, plus = (r[key] for r in rows)
        assert abs(plus - mid) < 1.5 * rotational * hair, key
        assert abs((plus - mid) - (mid - minus)) < 1e-3 * rotational * hair, key


def test_a_curved_contact_is_one_bar():
    arc = sesp.Shape.sesp(2, "180deg", 0.1)
    # two semicircles back to back, curved sides touching at x = ±1 (+ half-widths)
    t = sesp.contact_forces(arc, (0, 0, math.pi), arc, (2.1 - 1e-3, 0, 0))
    assert t.height == 1 and t["bars"][0] == 1
    assert t["fx"][0] > 0


def test_bad_stiffness_is_refused():
    disk = sesp.Shape.disk(0.5)
    with pytest.raises(sesp.ParameterError, match="stiffness"):
        sesp.contact_forces(disk, (0, 0, 0), disk, (0.9, 0, 0), stiffness=-1.0)
