"""Where the contact law's energy jumps: a developer's check of a stalled packing state.

A relaxation that stalls with exact gradients usually sits on a jump of the energy: a
pair whose overlap loses or gains a piece under a tiny move. For a state kept by
`sesp.pack(..., frame_every=0.005)` (its `frames[...]` poses and box, saved with
`numpy.savez(path, poses=..., box=...)`), this lists

- the pairs whose energy or force changes by more than `--jump` (relative to the
  body's largest pair force) when one body moves by `--step` along x, y or its angle;
- the pairs whose energy differs between the search tolerance (1e-3, what `pack` uses)
  and a fine polyline (1e-5), relative, above `--sampling`.

    python scripts/contact_jumps.py state.npz --n 50 --psi pi --thickness 0.2
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import sesp


def pair_table(shape, poses, box, i, pose_i):
    """Force on i, energy and patch count of every pair of body i at `pose_i`."""
    reach = 2 * shape.bounding_radius + 0.1
    out = {}
    for j in range(len(poses)):
        if j == i:
            continue
        d = pose_i[:2] - poses[j, :2]
        d -= np.round(d / box) * box
        if np.hypot(*d) > reach:
            continue
        c = sesp.contact_forces(shape, pose_i, shape, poses[j], box)
        if c.height:
            force = -np.array([c["fx"].sum(), c["fy"].sum()])
            out[j] = (force, float(c["energy"].sum()), c.height)
    return out


def jumps(shape, poses, box, tables, step, limit):
    """(body, pair, coordinate, relative force jump, energies, patch counts) above limit."""
    found = []
    for i, base in enumerate(tables):
        if not base:
            continue
        scale = max(np.hypot(*f) for f, _, _ in base.values())
        for coordinate in range(3):
            moved_pose = poses[i].copy()
            moved_pose[coordinate] += step
            moved = pair_table(shape, poses, box, i, moved_pose)
            for j in sorted(set(base) | set(moved)):
                f0, e0, n0 = base.get(j, (np.zeros(2), 0.0, 0))
                f1, e1, n1 = moved.get(j, (np.zeros(2), 0.0, 0))
                jump = np.hypot(*(f1 - f0)) / scale
                if jump > limit:
                    found.append((i, j, "xyθ"[coordinate], jump, e0, e1, n0, n1))
    return found


def sampling(fine, poses, box, tables, limit):
    """(pair, relative energy difference, coarse and fine energies) above limit."""
    found = []
    for i, rows in enumerate(tables):
        for j, (_, energy, _) in rows.items():
            if j < i:
                continue
            c = sesp.contact_forces(fine, poses[i], fine, poses[j], box)
            exact = float(c["energy"].sum())
            gap = abs(energy - exact) / max(exact, 1e-300)
            if gap > limit:
                found.append((i, j, gap, energy, exact))
    return found


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("state", help="an .npz with arrays poses (N, 3) and box (2,)")
    parser.add_argument("--n", type=float, required=True)
    parser.add_argument("--psi", default="pi", help="radians, or 'pi' times a factor: 0.5pi")
    parser.add_argument("--thickness", type=float, default=0.2)
    parser.add_argument("--step", type=float, default=1e-9, help="the tiny move")
    parser.add_argument("--jump", type=float, default=1e-2, help="force jump to report")
    parser.add_argument("--sampling", type=float, default=1e-3, help="energy gap to report")
    args = parser.parse_args()
    psi = args.psi.strip()
    psi = float(psi[:-2] or 1) * math.pi if psi.endswith("pi") else float(psi)
    with np.load(args.state, allow_pickle=False) as data:
        poses, box = np.array(data["poses"], dtype=float), np.array(data["box"], dtype=float)
    coarse = sesp.Shape.sesp(args.n, psi, args.thickness, tolerance=1e-3)
    fine = sesp.Shape.sesp(args.n, psi, args.thickness, tolerance=1e-5)
    print(f"{len(poses)} bodies, box {box[0]:.6g} x {box[1]:.6g}")
    # each body's pairs at the search tolerance, shared by both checks
    tables = [pair_table(coarse, poses, box, i, poses[i]) for i in range(len(poses))]
    found = jumps(coarse, poses, box, tables, args.step, args.jump)
    for i, j, axis, jump, e0, e1, n0, n1 in found:
        print(
            f"jump: body {i} moved in {axis} by {args.step:g}: pair {i}-{j} force changes by "
            f"{jump:.2e} of its largest pair force, energy {e0:.4e} -> {e1:.4e}, "
            f"patches {n0} -> {n1}"
        )
    for i, j, gap, energy, exact in sampling(fine, poses, box, tables, args.sampling):
        print(f"sampling: {i}-{j} energy {energy:.4e} at 1e-3, {exact:.4e} at 1e-5 ({gap:.1e})")


if __name__ == "__main__":
    main()
