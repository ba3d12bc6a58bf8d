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
