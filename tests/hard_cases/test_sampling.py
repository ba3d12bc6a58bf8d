"""Hard cases of random sequential addition (docs/hard_cases.md)."""

import math

import numpy as np
import pytest

import sesp


def test_rsa_at_saturation_leaves_no_room():
    # After 10^6 consecutive rejections the free area is below ~1e-5 of the box: a
    # fresh probe of 2e5 random disk positions finds (almost) nowhere to put one.
    disk = sesp.Shape.disk(0.5)
    conf = sesp.disperse(disk, 10.0, max_failures=1_000_000, seed=5, progress=False)
    assert 0.50 < conf.packing_fraction < 0.56
    rng = np.random.default_rng(0)
    probes = np.column_stack([rng.uniform(0, 10, 200_000), rng.uniform(0, 10, 200_000)])
    centres = conf.poses[:, :2]
    free = np.ones(len(probes), dtype=bool)
    for c in centres:  # minimum-image distance to every placed disk
        d = probes - c
        d -= 10.0 * np.round(d / 10.0)
        free &= np.hypot(d[:, 0], d[:, 1]) >= 1.0
    assert free.sum() <= 5, free.sum()


def test_box_barely_larger_than_two_particles():
    s = sesp.Shape.sesp(2, math.pi, 0.1)
    least = 2 * 2 * s.bounding_radius
    conf = sesp.disperse(s, least * (1 + 1e-9), max_failures=1000, seed=1, progress=False)
    assert conf.n >= 1
    with pytest.raises(sesp.BoxTooSmallError, match="box"):
        sesp.disperse(s, least * (1 - 1e-6), max_failures=1000, seed=1, progress=False)
