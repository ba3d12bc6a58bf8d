//! L-BFGS's initial inverse Hessian from the contact network.
//!
//! Near jamming the elastic energy's Hessian spans stiff contacts and soft collective
//! motions; L-BFGS's curvature pairs learn only part of it, and a jammed trial just
//! above the onset creeps for thousands of steps. Here H0 = P⁻¹, P the network's
//! Gauss–Newton stiffness Σ_bars K_b u_b u_bᵀ (K_b a patch's normal stiffness shared by
//! its bars, u_b the bar's relative normal displacement per unit of the two bodies' q
//! coordinates) plus a floor × the mean contact stiffness on the diagonal, factorised by
//! a sparse Cholesky (faer, sequential: the same bits on any thread count). This is the
//! force-field preconditioner of Packwood et al., J. Chem. Phys. 144, 164109 (2016),
//! built from the contacts that hold; measured in docs/benchmarks.md.

use super::forces::PairContact;
use super::relax::lever;
use crate::geometry::Pose;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::Llt;
use faer::sparse::{SparseColMat, Triplet};
use std::collections::BTreeMap;

/// The floor on P's diagonal, in mean contact stiffnesses: bodies without contacts
/// (rattlers) and floppy motions get a finite step. Below 1 the soft directions are
/// amplified and unjammed states near the onset relax more slowly (256 n = 1
/// half-shapes: floors 0.03 and 0.1 took up to 2.7× plain L-BFGS's steps on them; 1 and 3
/// fewer, within 4 % of each other; docs/benchmarks.md).
pub const FLOOR: f64 = 3.0;

/// L-BFGS steps before the network preconditioner starts: relaxations that end
/// sooner (every dilute one) are those of plain L-BFGS, bit for bit.
pub const AFTER_STEPS: u64 = 200;

/// A factorised network stiffness P.
pub struct NetworkStiffness {
    llt: Llt<usize, f64>,
}

impl NetworkStiffness {
    /// P of `network` at `poses` (q = (x, y, g θ); bodies that do not `turn` get no
    /// lever arm), with contact stiffness scale `k`; None where the factorisation fails.
    pub fn new(
        network: &[PairContact],
        poses: &[Pose],
        g: &[f64],
        turns: &[bool],
        k: f64,
    ) -> Option<Self> {
        let n = poses.len();
        let mut blocks: BTreeMap<(usize, usize), [[f64; 3]; 3]> = BTreeMap::new();
        let mut total = 0.0;
        let mut counted = 0usize;
        for c in network {
            let stiffness = k * c.patch.stiffness;
            if !(stiffness > 0.0 && stiffness.is_finite()) {
                continue;
            }
            total += stiffness;
            counted += 1;
            let bars = c.patch.bars.clamp(1, 2) as usize;
            let origin = &poses[c.i as usize];
            let (i, j) = (c.i as usize, c.j as usize);
            for bar in 0..bars {
                let point = c.patch.bar_points[bar];
                let normal = c.patch.bar_normals[bar];
                let arm_i = [point[0] - origin.x, point[1] - origin.y];
                let arm_j = [arm_i[0] - c.branch[0], arm_i[1] - c.branch[1]];
                let u_i = [
                    -normal[0],
                    -normal[1],
                    -lever(arm_i, normal, g[i], turns[i]),
                ];
                let u_j = [normal[0], normal[1], lever(arm_j, normal, g[j], turns[j])];
                let share = stiffness / bars as f64;
                for (row, u_row) in [(i, u_i), (j, u_j)] {
                    for (col, u_col) in [(i, u_i), (j, u_j)] {
                        if row < col {
                            continue;
                        }
                        let block = blocks.entry((row, col)).or_insert([[0.0; 3]; 3]);
                        for (a, line) in block.iter_mut().enumerate() {
                            for (b, entry) in line.iter_mut().enumerate() {
                                *entry += share * u_row[a] * u_col[b];
                            }
                        }
                    }
                }
            }
        }
        let mean = if counted == 0 {
            1.5 * k
        } else {
            total / counted as f64
        };
        for body in 0..n {
            let block = blocks.entry((body, body)).or_insert([[0.0; 3]; 3]);
            for (a, line) in block.iter_mut().enumerate() {
                line[a] += FLOOR * mean;
            }
        }
        let mut triplets = Vec::with_capacity(9 * blocks.len());
        for (&(row, col), block) in &blocks {
            for (a, line) in block.iter().enumerate() {
                for (b, &entry) in line.iter().enumerate() {
                    let (r, c) = (3 * row + a, 3 * col + b);
                    if r >= c && entry != 0.0 {
                        triplets.push(Triplet::new(r, c, entry));
                    }
                }
            }
        }
        let matrix =
            SparseColMat::<usize, f64>::try_new_from_triplets(3 * n, 3 * n, &triplets).ok()?;
        let llt = matrix.sp_cholesky(faer::Side::Lower).ok()?;
        Some(NetworkStiffness { llt })
    }

    /// P⁻¹ v.
    pub fn solve(&self, v: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let mut rhs = faer::Mat::<f64>::from_fn(3 * v.len(), 1, |i, _| v[i / 3][i % 3]);
        self.llt.solve_in_place(&mut rhs);
        (0..v.len())
            .map(|b| [rhs[(3 * b, 0)], rhs[(3 * b + 1, 0)], rhs[(3 * b + 2, 0)]])
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::System;
    use crate::geometry::{PeriodicBox, Shape};

    /// Two disks pressed along x: P is k_c u uᵀ + floor, so P⁻¹ of the pair's push
    /// (−1, 0 | 1, 0) is that push over (2 K + floor K), and a push across the
    /// contact is only floored.
    #[test]
    fn two_pressed_disks_invert_along_their_normal() {
        let shapes = [Shape::disk(0.5).unwrap()];
        let sys = System {
            shapes: &shapes,
            species: &[0, 0],
            poses: vec![Pose::new(1.0, 1.0, 0.0), Pose::new(1.95, 1.0, 0.0)],
            pbox: PeriodicBox::new(10.0, 10.0).unwrap(),
        };
        let net = sys.network().unwrap();
        assert_eq!(net.len(), 1);
        let k = 2.0;
        let kc = k * net[0].patch.stiffness;
        let g = [0.35, 0.35];
        let p = NetworkStiffness::new(&net, &sys.poses, &g, &[false, false], k).unwrap();
        let along = p.solve(&[[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]);
        let want = 1.0 / (2.0 * kc + FLOOR * kc);
        assert!((along[1][0] - want).abs() < 1e-12 * want, "{along:?}");
        assert!((along[0][0] + want).abs() < 1e-12 * want);
        let across = p.solve(&[[0.0, 1.0, 0.0], [0.0, 0.0, 0.0]]);
        assert!(
            (across[0][1] - 1.0 / (FLOOR * kc)).abs() < 1e-12 / kc,
            "{across:?}"
        );
        assert!(across[1][1].abs() < 1e-15);
    }
}
