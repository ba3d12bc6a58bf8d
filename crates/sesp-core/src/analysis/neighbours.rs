//! Neighbour pairs of points in a periodic box.

use crate::error::{Result, SespError};
use crate::geometry::cells::CellGrid;
use crate::geometry::{PeriodicBox, Pose};
use rayon::prelude::*;

/// Errors unless `r_max` is finite, positive and at most half the shorter box side (so
/// each pair has one minimum image).
pub(crate) fn check_range(pbox: &PeriodicBox, r_max: f64) -> Result<()> {
    let half = 0.5 * pbox.lx.min(pbox.ly);
    if r_max.is_finite() && r_max > 0.0 && r_max <= half {
        Ok(())
    } else {
        Err(SespError::invalid(
            "r_max",
            r_max,
            format!("0 < r_max <= {half} (half the shorter box side)"),
        ))
    }
}

/// Particles per unit of parallel work: fixed, so the output is the same for any
/// thread count, and large enough that per-chunk accumulators cost nothing.
pub(crate) const CHUNK: usize = 256;

/// Calls `visit(acc, i, j, dx, dy)` for every neighbour j ≠ i of i closer than `r_max`
/// (minimum image, (dx, dy) = x_j − x_i). Particles are taken in fixed chunks of
/// [`CHUNK`], in parallel, each chunk accumulating into its own `T::default()`; chunks
/// come back in order of i and each i visits its neighbours in the grid's fixed order,
/// so the output does not depend on the thread count.
pub(crate) fn rows<T: Default + Send>(
    poses: &[Pose],
    pbox: &PeriodicBox,
    r_max: f64,
    visit: impl Fn(&mut T, u32, u32, f64, f64) + Sync,
) -> Result<Vec<T>> {
    check_range(pbox, r_max)?;
    let mut grid = CellGrid::new(pbox, r_max);
    let mut at: Vec<[f64; 2]> = Vec::with_capacity(poses.len());
    for (k, p) in poses.iter().enumerate() {
        if !(p.x.is_finite() && p.y.is_finite() && p.angle.is_finite()) {
            return Err(SespError::invalid(
                "poses",
                format!("row {k}: ({}, {}, {})", p.x, p.y, p.angle),
                "finite (x, y, angle)",
            ));
        }
        // Positions folded into [0, L) once, so a neighbour's minimum image is one
        // compare-and-shift per axis instead of a division.
        let q = [p.x.rem_euclid(pbox.lx), p.y.rem_euclid(pbox.ly)];
        grid.insert(k as u32, q[0], q[1]);
        at.push(q);
    }
    let r2 = r_max * r_max;
    let fold = |d: f64, l: f64| {
        if d > 0.5 * l {
            d - l
        } else if d < -0.5 * l {
            d + l
        } else {
            d
        }
    };
    let index: Vec<usize> = (0..at.len()).collect();
    Ok(index
        .par_chunks(CHUNK)
        .map(|chunk| {
            let mut acc = T::default();
            for &i in chunk {
                let p = at[i];
                grid.any_near(p[0], p[1], |j| {
                    if j as usize != i {
                        let q = at[j as usize];
                        let dx = fold(q[0] - p[0], pbox.lx);
                        let dy = fold(q[1] - p[1], pbox.ly);
                        if dx * dx + dy * dy < r2 {
                            visit(&mut acc, i as u32, j, dx, dy);
                        }
                    }
                    false
                });
            }
            acc
        })
        .collect())
}

/// Every ordered pair (i, j ≠ i) whose origins are closer than `r_max` (minimum image),
/// as `(i, j, dx, dy)` with (dx, dy) = x_j − x_i, grouped by i (in order), each group
/// in the grid's order.
pub fn neighbour_pairs(
    poses: &[Pose],
    pbox: &PeriodicBox,
    r_max: f64,
) -> Result<Vec<(u32, u32, f64, f64)>> {
    let rows = rows(poses, pbox, r_max, |row: &mut Vec<_>, i, j, dx, dy| {
        row.push((i, j, dx, dy))
    })?;
    Ok(rows.into_iter().flatten().collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_brute_force() {
        let bx = PeriodicBox::new(7.0, 5.0).unwrap();
        let poses: Vec<Pose> = (0..200)
            .map(|k| {
                let t = k as f64;
                Pose::new(
                    (t * 2.618).rem_euclid(7.0),
                    (t * 1.414).rem_euclid(5.0),
                    0.0,
                )
            })
            .collect();
        let got = neighbour_pairs(&poses, &bx, 1.3).unwrap();
        let mut want = vec![];
        for i in 0..poses.len() {
            for j in 0..poses.len() {
                let [dx, dy] = bx.wrap([poses[j].x - poses[i].x, poses[j].y - poses[i].y]);
                if i != j && dx * dx + dy * dy < 1.69 {
                    want.push((i as u32, j as u32));
                }
            }
        }
        let mut got_ij: Vec<(u32, u32)> = got.iter().map(|t| (t.0, t.1)).collect();
        got_ij.sort_unstable();
        assert_eq!(got_ij, want);
        assert!(neighbour_pairs(&poses, &bx, 2.6).is_err());
    }
}
