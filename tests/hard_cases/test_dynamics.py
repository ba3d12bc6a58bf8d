"""Hard cases of the packing dynamics (docs/hard_cases.md); deep initial overlaps and
crossing centre lines are Rust tests (dynamics::relax), next to the relaxer."""

import math

import sesp


def test_a_time_step_at_the_stability_bound_jams_where_the_default_does():
    # dt_factor 1/0.74 is the Gershgorin bound itself: FIRE's restarts must keep every
    # relaxation at rest, and the trajectory the same packing
    disks = [sesp.Shape.disk(0.5), sesp.Shape.disk(0.7)]
    runs = {
        f: sesp.pack(disks, [12, 12], seed=2, dt_factor=f, rigidity=False, progress=False)
        for f in (1.0, 1 / 0.74)
    }
    for f, run in runs.items():
        assert run.table["converged"].all(), f
        assert math.isfinite(run.onset) and math.isfinite(run.rcp), f
    assert abs(runs[1.0].onset - runs[1 / 0.74].onset) < 0.01


def test_hooked_frictional_arcs_lock_inside_the_cone():
    # Semicircles with μ = 0.5: pairs hooked at two contacts whose forces nearly cancel
    # hold each other by friction, and every growth increment presses them deeper
    # (frictionless, they slide apart). The relaxations must still come to rest with
    # every contact inside the Coulomb cone and finite values throughout.
    import numpy as np

    semi = sesp.Shape.sesp(2, math.pi, 0.1)
    run = sesp.pack(
        [semi],
        [32],
        seed=0,
        friction=0.5,
        phi_step=0.02,
        precision=1e-3,
        tolerance=1e-3,
        progress=False,
    )
    assert run.table["converged"].all() and not run.table["stalled"].any()
    assert np.isfinite(run.table["energy"].to_numpy()).all()
    c = run.contacts["rcp"]
    cap = 0.5 * c["depth"].to_numpy() ** 1.5
    assert np.all(np.abs(c["ft"].to_numpy()) <= cap * (1 + 1e-9))
    # the deepest contact belongs to a pair held at two contacts, neither slipping
    k = int(np.argmax(c["depth"].to_numpy()))
    pair = c.filter((c["i"] == c["i"][k]) & (c["j"] == c["j"][k]))
    assert pair.height >= 2 and not pair["sliding"].any()
