//! Rigidity by the numerical rank of the rigidity matrix: the check on the pebble
//! game where geometry is not generic.
//!
//! A counting game assumes generic geometry. Contacts on a circular arc have normals
//! through the arc's centre, so bars that a count calls independent can be dependent
//! (a disk-like body pinned only by normals through its centre still turns). The
//! rigidity matrix R has one row per bar and d columns per body; its null space holds
//! every infinitesimal motion that keeps the bars' lengths, so d·n − rank(R) is the
//! true number of zero modes of this geometry, and two bodies are mutually rigid iff
//! every null vector moves them as one rigid body.
//!
//! Rank and null space come from a dense SVD (faer), O((d·n)³): seconds at a thousand
//! bodies, hence the size limit [`MAX_COLUMNS`]. A singular value counts as zero below
//! `tol` times the largest; [`MatrixRigidity::gap`] reports how clear that decision
//! was.

use crate::error::{Result, SespError};
use faer::Mat;

/// Largest d·n the dense SVD is run on (3 000 bodies with 3 degrees of freedom: about
/// 0.6 GB and minutes); the pebble game has no such limit.
pub const MAX_COLUMNS: usize = 9000;

/// Relative motion (over all null vectors, root sum of squares) below which two bodies
/// count as mutually rigid. Null vectors have unit norm and are accurate to ~1e-12
/// here, while a floppy pair moves by at least ~1/√(d·n) in some mode.
const RIGID_MOTION: f64 = 1e-6;

/// One bar of a framework in the plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameworkBar {
    /// The two bodies (or joints) it joins.
    pub i: u32,
    /// See `i`.
    pub j: u32,
    /// Unit direction of the bar (the contact normal; for joints, along i → j).
    pub normal: [f64; 2],
    /// Where the bar acts, relative to body i's reference point (ignored for joints).
    pub arm: [f64; 2],
    /// Body j's reference point minus body i's (minimum image).
    pub branch: [f64; 2],
}

/// Rigidity of one framework from its rigidity matrix.
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixRigidity {
    /// Numerical rank of the rigidity matrix: the independent bars.
    pub rank: u64,
    /// d·n − rank: every zero mode, trivial motions included (as the pebble game's).
    pub floppy_modes: u64,
    /// Per bar: its rigid cluster (0 the largest), −1 for a bar whose bodies are not
    /// mutually rigid.
    pub bar_cluster: Vec<i64>,
    /// Per body: the largest cluster it belongs to, −1 for none.
    pub body_cluster: Vec<i64>,
    /// Bodies in each cluster.
    pub cluster_sizes: Vec<u64>,
    /// Largest singular value counted as zero and smallest counted as non-zero, both
    /// over the largest (0 and 1 where there is none): a wide gap is a clear rank.
    pub gap: [f64; 2],
    /// Largest relative motion (root sum of squares over the zero modes) of a pair
    /// called mutually rigid and smallest of a pair called not (0 and ∞ where there is
    /// none): a wide gap is a clear cluster decomposition. The cut is at 1e-6.
    pub motion_gap: [f64; 2],
}

/// Rank, zero modes and rigid clusters of `bars` on `n` bodies with 3 degrees of
/// freedom each (`joints` false: body-bar, a bar at `arm` along `normal`) or on `n`
/// joints with 2 (`joints` true: bar-joint, the bar along `normal`). Clusters are the
/// connected sets of bars whose ends are mutually rigid (body-bar), or of bars sharing
/// a joint with the pair rigid together (bar-joint, where every bar is a cluster of
/// its own at least, as in the (2, 3) game).
pub fn matrix_rigidity(
    n: usize,
    joints: bool,
    bars: &[FrameworkBar],
    tol: f64,
) -> Result<MatrixRigidity> {
    let d = if joints { 2 } else { 3 };
    if !(tol > 0.0 && tol < 1.0) {
        return Err(SespError::invalid("tol", tol, "0 < tol < 1"));
    }
    if d * n > MAX_COLUMNS {
        return Err(SespError::invalid(
            "n_bodies",
            n,
            format!(
                "at most {} degrees of freedom for the dense rigidity matrix ({} bodies \
                 here); use method=\"pebble\" for larger systems",
                MAX_COLUMNS,
                MAX_COLUMNS / d
            ),
        ));
    }
    for (e, b) in bars.iter().enumerate() {
        let finite = b
            .normal
            .iter()
            .chain(&b.arm)
            .chain(&b.branch)
            .all(|x| x.is_finite());
        let unit = (b.normal[0].hypot(b.normal[1]) - 1.0).abs() < 1e-6;
        if b.i as usize >= n || b.j as usize >= n || b.i == b.j || !finite || !unit {
            return Err(SespError::invalid(
                "bars",
                format!("row {e}: ({}, {})", b.i, b.j),
                format!("two different bodies in [0, {n}), a unit normal and finite arms"),
            ));
        }
    }
    let cols = d * n;
    let rows = bars.len().max(cols);
    let (basis, rank, gap) = if cols == 0 {
        (Mat::<f64>::zeros(0, 0), 0, [0.0, 1.0])
    } else {
        // Zero rows pad R to at least square, so the thin SVD yields all of V.
        let mut m = Mat::<f64>::zeros(rows, cols);
        for (r, b) in bars.iter().enumerate() {
            let (i, j) = (b.i as usize, b.j as usize);
            m[(r, d * j)] = b.normal[0];
            m[(r, d * j + 1)] = b.normal[1];
            m[(r, d * i)] = -b.normal[0];
            m[(r, d * i + 1)] = -b.normal[1];
            if !joints {
                // torque of the bar about each body's reference point
                let arm_j = [b.arm[0] - b.branch[0], b.arm[1] - b.branch[1]];
                m[(r, d * j + 2)] = arm_j[0] * b.normal[1] - arm_j[1] * b.normal[0];
                m[(r, d * i + 2)] = -(b.arm[0] * b.normal[1] - b.arm[1] * b.normal[0]);
            }
        }
        let svd = m
            .thin_svd()
            .map_err(|e| SespError::invalid("bars", format!("{e:?}"), "an SVD that converges"))?;
        let s = svd.S().column_vector();
        let top = (0..s.nrows()).map(|k| s[k]).fold(0.0, f64::max);
        let rank = if top > 0.0 {
            (0..s.nrows()).filter(|&k| s[k] > tol * top).count()
        } else {
            0
        };
        let mut gap = [0.0, 1.0];
        for k in 0..s.nrows() {
            let rel = if top > 0.0 { s[k] / top } else { 0.0 };
            if rel > tol {
                gap[1] = f64::min(gap[1], rel);
            } else {
                gap[0] = f64::max(gap[0], rel);
            }
        }
        // Null vectors, one row per degree of freedom (contiguous per body).
        let v = svd.V();
        let f = cols - rank;
        let mut basis = Mat::<f64>::zeros(cols, f);
        let order = sorted_desc(&(0..s.nrows()).map(|k| s[k]).collect::<Vec<_>>());
        for (c, &k) in order[rank..].iter().enumerate() {
            for r in 0..cols {
                basis[(r, c)] = v[(r, k)];
            }
        }
        (basis, rank, gap)
    };
    let f = basis.ncols();
    let motion = |dof: usize, mode: usize| basis[(dof, mode)];
    let mut raw = vec![u32::MAX; bars.len()];
    let mut uf = UnionFind::new(bars.len());
    let mut motion_gap = [0.0, f64::INFINITY];
    let mut judge = |sum: f64| {
        let motion = sum.sqrt();
        let rigid = motion < RIGID_MOTION;
        if rigid {
            motion_gap[0] = f64::max(motion_gap[0], motion);
        } else {
            motion_gap[1] = f64::min(motion_gap[1], motion);
        }
        rigid
    };
    if joints {
        // Bars sharing a joint are rigid together iff the rigid motion carried by one
        // (fixed by its two joints) also moves the other's far joint, in every mode.
        let mut at: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (e, b) in bars.iter().enumerate() {
            at[b.i as usize].push(e as u32);
            at[b.j as usize].push(e as u32);
        }
        // far end of bar e seen from joint x, and its position relative to x
        let far = |e: usize, x: u32| -> (usize, [f64; 2]) {
            let b = &bars[e];
            if b.i == x {
                (b.j as usize, b.branch)
            } else {
                (b.i as usize, [-b.branch[0], -b.branch[1]])
            }
        };
        for x in 0..n as u32 {
            let list = &at[x as usize];
            for (p, &e) in list.iter().enumerate() {
                let (a, da) = far(e as usize, x);
                let len2 = da[0] * da[0] + da[1] * da[1];
                for &g in &list[p + 1..] {
                    let (c, dc) = far(g as usize, x);
                    let mut sum = 0.0;
                    for m in 0..f {
                        let ux = [motion(2 * x as usize, m), motion(2 * x as usize + 1, m)];
                        let rel = [motion(2 * a, m) - ux[0], motion(2 * a + 1, m) - ux[1]];
                        let w = (da[0] * rel[1] - da[1] * rel[0]) / len2;
                        let rx = motion(2 * c, m) - ux[0] + w * dc[1];
                        let ry = motion(2 * c + 1, m) - ux[1] - w * dc[0];
                        sum += rx * rx + ry * ry;
                    }
                    if judge(sum) {
                        uf.union(e as usize, g as usize);
                    }
                }
            }
        }
        for (e, r) in raw.iter_mut().enumerate() {
            *r = uf.find(e) as u32;
        }
    } else {
        // A bar's two bodies are mutually rigid iff, in every mode, body j moves as
        // body i's rigid motion carried to j's reference point.
        let mut rigid = vec![false; bars.len()];
        for (e, b) in bars.iter().enumerate() {
            let (i, j) = (3 * b.i as usize, 3 * b.j as usize);
            let mut sum = 0.0;
            for m in 0..f {
                let w = motion(i + 2, m);
                let rx = motion(j, m) - motion(i, m) + w * b.branch[1];
                let ry = motion(j + 1, m) - motion(i + 1, m) - w * b.branch[0];
                let rw = motion(j + 2, m) - w;
                sum += rx * rx + ry * ry + rw * rw;
            }
            rigid[e] = judge(sum);
        }
        // Rigid bars that share a body belong to one cluster (body-bar clusters are
        // body-disjoint): join them through their bodies.
        let mut first = vec![usize::MAX; n];
        for (e, b) in bars.iter().enumerate() {
            if !rigid[e] {
                continue;
            }
            for v in [b.i as usize, b.j as usize] {
                if first[v] == usize::MAX {
                    first[v] = e;
                } else {
                    uf.union(first[v], e);
                }
            }
        }
        for (e, r) in raw.iter_mut().enumerate() {
            if rigid[e] {
                *r = uf.find(e) as u32;
            }
        }
    }
    let pairs: Vec<[u32; 2]> = bars.iter().map(|b| [b.i, b.j]).collect();
    let (bar_cluster, body_cluster, cluster_sizes) =
        super::pebble::number_clusters(n, &pairs, &raw, bars.len());
    Ok(MatrixRigidity {
        rank: rank as u64,
        floppy_modes: (cols - rank) as u64,
        bar_cluster,
        body_cluster,
        cluster_sizes,
        gap,
        motion_gap,
    })
}

/// Indices of `s` from largest to smallest (faer returns them sorted; this does not
/// rely on it).
fn sorted_desc(s: &[f64]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..s.len()).collect();
    idx.sort_by(|&a, &b| s[b].total_cmp(&s[a]));
    idx
}

struct UnionFind(Vec<usize>);

impl UnionFind {
    fn new(n: usize) -> Self {
        UnionFind((0..n).collect())
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.0[x] != x {
            self.0[x] = self.0[self.0[x]];
            x = self.0[x];
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            self.0[ra.max(rb)] = ra.min(rb);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bar(
        i: u32,
        j: u32,
        normal: [f64; 2],
        point: [f64; 2],
        ci: [f64; 2],
        cj: [f64; 2],
    ) -> FrameworkBar {
        let len = normal[0].hypot(normal[1]);
        FrameworkBar {
            i,
            j,
            normal: [normal[0] / len, normal[1] / len],
            arm: [point[0] - ci[0], point[1] - ci[1]],
            branch: [cj[0] - ci[0], cj[1] - ci[1]],
        }
    }

    #[test]
    fn two_bodies_three_generic_bars_are_rigid_three_concurrent_are_not() {
        let (a, b) = ([0.0, 0.0], [2.0, 0.0]);
        let generic = [
            bar(0, 1, [1.0, 0.0], [1.0, 0.0], a, b),
            bar(0, 1, [0.0, 1.0], [1.0, 0.5], a, b),
            bar(0, 1, [1.0, 1.0], [1.0, -0.5], a, b),
        ];
        let r = matrix_rigidity(2, false, &generic, 1e-9).unwrap();
        assert_eq!((r.rank, r.floppy_modes), (3, 3));
        assert_eq!(r.cluster_sizes, vec![2]);
        assert!(r.gap[1] > 1e-3);
        // all three normals through (1, 0): the pair turns about that point
        let concurrent = [
            bar(0, 1, [1.0, 0.0], [1.0, 0.0], a, b),
            bar(0, 1, [0.0, 1.0], [1.0, 0.0], a, b),
            bar(0, 1, [1.0, 1.0], [1.0, 0.0], a, b),
        ];
        let r = matrix_rigidity(2, false, &concurrent, 1e-9).unwrap();
        assert_eq!((r.rank, r.floppy_modes), (2, 4));
        assert!(r.cluster_sizes.is_empty() && r.bar_cluster.iter().all(|&c| c == -1));
    }

    #[test]
    fn bar_joint_triangle_square_and_collinear_joints() {
        let p = [[0.0, 0.0], [1.0, 0.0], [0.5, 0.8], [1.5, 0.8]];
        let jb = |i: usize, j: usize| {
            let d = [p[j][0] - p[i][0], p[j][1] - p[i][1]];
            bar(i as u32, j as u32, d, p[i], p[i], p[j])
        };
        let tri = [jb(0, 1), jb(1, 2), jb(2, 0)];
        let r = matrix_rigidity(3, true, &tri, 1e-9).unwrap();
        assert_eq!((r.rank, r.floppy_modes), (3, 3));
        assert_eq!(r.cluster_sizes, vec![3]);
        // a parallelogram is floppy: four clusters of one bar; braced, one cluster
        let sq = [jb(0, 1), jb(1, 3), jb(3, 2), jb(2, 0)];
        let r = matrix_rigidity(4, true, &sq, 1e-9).unwrap();
        assert_eq!((r.rank, r.cluster_sizes.len()), (4, 4));
        let braced = [jb(0, 1), jb(1, 3), jb(3, 2), jb(2, 0), jb(1, 2)];
        let r = matrix_rigidity(4, true, &braced, 1e-9).unwrap();
        assert_eq!((r.rank, r.cluster_sizes.clone()), (5, vec![4]));
        // three collinear joints on two bars: the middle one moves sideways
        let q = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        let cb = |i: usize, j: usize| {
            let d = [q[j][0] - q[i][0], q[j][1] - q[i][1]];
            bar(i as u32, j as u32, d, q[i], q[i], q[j])
        };
        let r = matrix_rigidity(3, true, &[cb(0, 1), cb(1, 2), cb(0, 2)], 1e-9).unwrap();
        assert_eq!(r.rank, 2); // the count (Laman) says 3
    }

    #[test]
    fn bad_input() {
        let b = bar(0, 1, [1.0, 0.0], [0.0, 0.0], [0.0, 0.0], [1.0, 0.0]);
        assert!(matrix_rigidity(1, false, &[b], 1e-9).is_err());
        assert!(matrix_rigidity(2, false, &[b], 0.0).is_err());
        assert!(matrix_rigidity(MAX_COLUMNS, false, &[b], 1e-9).is_err());
        let mut nan = b;
        nan.arm[0] = f64::NAN;
        assert!(matrix_rigidity(2, false, &[nan], 1e-9).is_err());
        assert_eq!(
            matrix_rigidity(0, false, &[], 1e-9).unwrap().floppy_modes,
            0
        );
    }
}
