//! Exact area, moments and outline of a thick polyline: the union of the disks at its
//! vertices and the rectangles swept along its segments.
//!
//! The tube formula (area = thickness × length) fails where the tube overlaps itself:
//! at the cusps of n < 1, at corners tighter than the half-width, across a nearly closed
//! gap. Here the union's boundary is found exactly instead: every primitive boundary
//! (the two long sides of each rectangle, the circle of each vertex disk) is cut where
//! other primitives cover it; the uncovered pieces, oriented with the union on their
//! left, are integrated with Green's theorem. Holes (the inside of a ring) come out with
//! the right sign on their own.

use parry2d_f64::bounding_volume::Aabb;
use parry2d_f64::math::Point;
use parry2d_f64::partitioning::{Bvh, BvhBuildStrategy};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

type P = [f64; 2];

/// One piece of the union's boundary, oriented so the union lies on its left.
#[derive(Debug, Clone, Copy)]
pub enum Piece {
    /// A straight piece.
    Line {
        /// Start point.
        a: P,
        /// End point.
        b: P,
    },
    /// A circular arc, counter-clockwise.
    Arc {
        /// Centre.
        c: P,
        /// Radius.
        r: f64,
        /// Start angle (radians).
        t0: f64,
        /// End angle (radians, > t0).
        t1: f64,
    },
}

/// Area, first moments and polar second moment (about the origin) of a region.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Moments {
    /// ∫ dA.
    pub area: f64,
    /// ∫ x dA.
    pub mx: f64,
    /// ∫ y dA.
    pub my: f64,
    /// ∫ (x² + y²) dA.
    pub j: f64,
}

#[derive(Clone, Copy)]
enum Prim {
    Disk { c: P, r: f64 },
    Rect { a: P, e: P, len: f64, r: f64 },
}

impl Prim {
    fn aabb(&self) -> Aabb {
        match *self {
            Prim::Disk { c, r } => Aabb::new(
                Point::new(c[0] - r, c[1] - r),
                Point::new(c[0] + r, c[1] + r),
            ),
            Prim::Rect { a, e, len, r } => {
                let b = [a[0] + e[0] * len, a[1] + e[1] * len];
                Aabb::new(
                    Point::new(a[0].min(b[0]) - r, a[1].min(b[1]) - r),
                    Point::new(a[0].max(b[0]) + r, a[1].max(b[1]) + r),
                )
            }
        }
    }

    /// Is `p` strictly inside?
    fn contains(&self, p: P) -> bool {
        match *self {
            Prim::Disk { c, r } => {
                let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
                dx * dx + dy * dy < r * r
            }
            Prim::Rect { a, e, len, r } => {
                let (dx, dy) = (p[0] - a[0], p[1] - a[1]);
                let u = dx * e[0] + dy * e[1];
                let w = -dx * e[1] + dy * e[0];
                u > 0.0 && u < len && w.abs() < r
            }
        }
    }
}

/// The boundary of the union of a thick polyline, as oriented pieces.
pub fn union_boundary(vertices: &[P], closed: bool, radius: f64) -> Vec<Piece> {
    let mut prims: Vec<Prim> = Vec::new();
    // Vertex disks, without exact duplicates (two identical circles would both claim the
    // same boundary).
    let mut seen: Vec<P> = vertices.to_vec();
    seen.sort_by(|p, q| p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1])));
    seen.dedup();
    for &c in &seen {
        prims.push(Prim::Disk { c, r: radius });
    }
    let n_seg = if closed && vertices.len() > 2 {
        vertices.len()
    } else {
        vertices.len().saturating_sub(1)
    };
    for i in 0..n_seg {
        let a = vertices[i];
        let b = vertices[(i + 1) % vertices.len()];
        let len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        if len > 0.0 {
            prims.push(Prim::Rect {
                a,
                e: [(b[0] - a[0]) / len, (b[1] - a[1]) / len],
                len,
                r: radius,
            });
        }
    }
    let aabbs: Vec<Aabb> = prims.iter().map(Prim::aabb).collect();
    let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);

    let mut pieces = Vec::new();
    let mut cover: Vec<(f64, f64)> = Vec::new();
    for (k, prim) in prims.iter().enumerate() {
        let others = || {
            bvh.intersect_aabb(&aabbs[k])
                .map(|i| i as usize)
                .filter(move |&i| i != k)
        };
        match *prim {
            Prim::Disk { c, r } => {
                cover.clear();
                let mut full = false;
                for i in others() {
                    if circle_cover(c, r, &prims[i], &mut cover) {
                        full = true;
                        break;
                    }
                }
                if full {
                    continue;
                }
                for (t0, t1) in complement(&mut cover, 0.0, TAU) {
                    pieces.push(Piece::Arc { c, r, t0, t1 });
                }
            }
            Prim::Rect { a, e, len, r } => {
                let n = [-e[1], e[0]];
                // Right side walks along e, left side walks back: the union is on the left.
                let sides = [
                    (
                        [a[0] - r * n[0], a[1] - r * n[1]],
                        [a[0] - r * n[0] + len * e[0], a[1] - r * n[1] + len * e[1]],
                    ),
                    (
                        [a[0] + r * n[0] + len * e[0], a[1] + r * n[1] + len * e[1]],
                        [a[0] + r * n[0], a[1] + r * n[1]],
                    ),
                ];
                let ends = [a, [a[0] + len * e[0], a[1] + len * e[1]]];
                for (p0, p1) in sides {
                    cover.clear();
                    for i in others() {
                        // The side is tangent to the disks at its own segment's ends.
                        if let Prim::Disk { c, .. } = prims[i] {
                            if c == ends[0] || c == ends[1] {
                                continue;
                            }
                        }
                        line_cover(p0, p1, &prims[i], &mut cover);
                    }
                    for (s0, s1) in complement(&mut cover, 0.0, 1.0) {
                        let at =
                            |s: f64| [p0[0] + s * (p1[0] - p0[0]), p0[1] + s * (p1[1] - p0[1])];
                        pieces.push(Piece::Line {
                            a: at(s0),
                            b: at(s1),
                        });
                    }
                }
            }
        }
    }
    pieces
}

/// Parameter interval of the line p0→p1 (s in [0, 1]) strictly inside `prim`.
fn line_cover(p0: P, p1: P, prim: &Prim, out: &mut Vec<(f64, f64)>) {
    let d = [p1[0] - p0[0], p1[1] - p0[1]];
    match *prim {
        Prim::Disk { c, r } => {
            let w = [p0[0] - c[0], p0[1] - c[1]];
            let qa = d[0] * d[0] + d[1] * d[1];
            let qb = 2.0 * (w[0] * d[0] + w[1] * d[1]);
            let qc = w[0] * w[0] + w[1] * w[1] - r * r;
            let disc = qb * qb - 4.0 * qa * qc;
            if qa > 0.0 && disc > 0.0 {
                let sq = disc.sqrt();
                // stable roots
                let q = -0.5 * (qb + qb.signum() * sq);
                let (mut s0, mut s1) = (q / qa, if q != 0.0 { qc / q } else { -q / qa });
                if s0 > s1 {
                    std::mem::swap(&mut s0, &mut s1);
                }
                out.push((s0, s1));
            }
        }
        Prim::Rect { a, e, len, r } => {
            let w = [p0[0] - a[0], p0[1] - a[1]];
            let (u0, du) = (w[0] * e[0] + w[1] * e[1], d[0] * e[0] + d[1] * e[1]);
            let (v0, dv) = (-w[0] * e[1] + w[1] * e[0], -d[0] * e[1] + d[1] * e[0]);
            let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
            // constraints: g0 + s*dg > 0
            for (g0, dg) in [(u0, du), (len - u0, -du), (r - v0, -dv), (r + v0, dv)] {
                if dg == 0.0 {
                    if g0 <= 0.0 {
                        return;
                    }
                } else {
                    let s = -g0 / dg;
                    if dg > 0.0 {
                        lo = lo.max(s);
                    } else {
                        hi = hi.min(s);
                    }
                }
            }
            if lo < hi {
                out.push((lo, hi));
            }
        }
    }
}

/// Angular intervals of the circle (c, r) strictly inside `prim`; returns true if the
/// whole circle is covered.
fn circle_cover(c: P, r: f64, prim: &Prim, out: &mut Vec<(f64, f64)>) -> bool {
    match *prim {
        Prim::Disk { c: c2, r: r2 } => {
            let (dx, dy) = (c2[0] - c[0], c2[1] - c[1]);
            let d = (dx * dx + dy * dy).sqrt();
            if d == 0.0 {
                return r2 > r;
            }
            let cosb = (r * r + d * d - r2 * r2) / (2.0 * r * d);
            if cosb >= 1.0 {
                return false;
            }
            if cosb <= -1.0 {
                return true;
            }
            let alpha = dy.atan2(dx);
            let beta = cosb.acos();
            push_arc(alpha - beta, alpha + beta, out);
            false
        }
        Prim::Rect { a, e, len, r: rr } => {
            // A rectangle of the same radius ending at this circle's centre covers, in
            // closed form, the directions within 90° of its segment (cut at its far end).
            let b = [a[0] + len * e[0], a[1] + len * e[1]];
            if rr == r && (c == a || c == b) {
                let dir = if c == a {
                    e[1].atan2(e[0])
                } else {
                    (-e[1]).atan2(-e[0])
                };
                let q = len / r;
                if q >= 1.0 {
                    push_arc(dir - FRAC_PI_2, dir + FRAC_PI_2, out);
                } else {
                    let g = q.acos();
                    push_arc(dir + g, dir + FRAC_PI_2, out);
                    push_arc(dir - FRAC_PI_2, dir - g, out);
                }
                return false;
            }
            let n = [-e[1], e[0]];
            let corner = |u: f64, v: f64| [a[0] + u * e[0] + v * n[0], a[1] + u * e[1] + v * n[1]];
            let q = [
                corner(0.0, -rr),
                corner(len, -rr),
                corner(len, rr),
                corner(0.0, rr),
            ];
            let mut angles: Vec<f64> = Vec::with_capacity(8);
            for k in 0..4 {
                segment_circle_angles(q[k], q[(k + 1) % 4], c, r, &mut angles);
            }
            let at = |t: f64| [c[0] + r * t.cos(), c[1] + r * t.sin()];
            if angles.is_empty() {
                return prim.contains(at(0.0));
            }
            angles.sort_by(|x, y| x.total_cmp(y));
            let m = angles.len();
            for k in 0..m {
                let t0 = angles[k];
                let t1 = if k + 1 < m {
                    angles[k + 1]
                } else {
                    angles[0] + TAU
                };
                if t1 - t0 <= 0.0 {
                    continue;
                }
                if prim.contains(at(0.5 * (t0 + t1))) {
                    push_arc(t0, t1, out);
                }
            }
            false
        }
    }
}

/// Angles (in [0, 2π)) where the segment q0→q1 meets the circle (c, r).
fn segment_circle_angles(q0: P, q1: P, c: P, r: f64, out: &mut Vec<f64>) {
    let d = [q1[0] - q0[0], q1[1] - q0[1]];
    let w = [q0[0] - c[0], q0[1] - c[1]];
    let qa = d[0] * d[0] + d[1] * d[1];
    if qa == 0.0 {
        return;
    }
    let qb = 2.0 * (w[0] * d[0] + w[1] * d[1]);
    let qc = w[0] * w[0] + w[1] * w[1] - r * r;
    let disc = qb * qb - 4.0 * qa * qc;
    if disc < 0.0 {
        return;
    }
    let sq = disc.sqrt();
    // Corners of the rectangle lie on the circle of their own vertex: accept roots a
    // rounding error outside [0, 1] so those breakpoints are never lost.
    const SLACK: f64 = 1e-9;
    for s in [(-qb - sq) / (2.0 * qa), (-qb + sq) / (2.0 * qa)] {
        if (-SLACK..=1.0 + SLACK).contains(&s) {
            let s = s.clamp(0.0, 1.0);
            let p = [w[0] + s * d[0], w[1] + s * d[1]];
            out.push(p[1].atan2(p[0]).rem_euclid(TAU));
        }
    }
}

/// Adds the arc (t0, t1) (t1 > t0, length < 2π) to `out` as intervals inside [0, 2π).
fn push_arc(t0: f64, t1: f64, out: &mut Vec<(f64, f64)>) {
    let s = t0.rem_euclid(TAU);
    let e = s + (t1 - t0);
    if e <= TAU {
        out.push((s, e));
    } else {
        out.push((s, TAU));
        out.push((0.0, e - TAU));
    }
}

/// The parts of [lo, hi] not covered by the (open) intervals in `cover`.
fn complement(cover: &mut [(f64, f64)], lo: f64, hi: f64) -> Vec<(f64, f64)> {
    cover.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out = Vec::new();
    let mut cur = lo;
    for &(a, b) in cover.iter() {
        if b <= cur {
            continue;
        }
        if a > cur {
            out.push((cur, a.min(hi)));
        }
        cur = cur.max(b);
        if cur >= hi {
            break;
        }
    }
    if cur < hi {
        out.push((cur, hi));
    }
    out.retain(|&(a, b)| b > a);
    out
}

// 8-point Gauss–Legendre nodes and weights on [-1, 1].
const GL_X: [f64; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL_W: [f64; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// Green's-theorem moments of the region bounded by `pieces`.
pub fn moments(pieces: &[Piece]) -> Moments {
    let mut m = Moments::default();
    for piece in pieces {
        match *piece {
            Piece::Line { a, b } => {
                let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
                m.area += 0.5 * (a[0] * b[1] - b[0] * a[1]);
                m.mx += 0.5 * dy * (a[0] * a[0] + a[0] * dx + dx * dx / 3.0);
                m.my -= 0.5 * dx * (a[1] * a[1] + a[1] * dy + dy * dy / 3.0);
                let cube =
                    |p: f64, d: f64| p * p * p + 1.5 * p * p * d + p * d * d + 0.25 * d * d * d;
                m.j += (dy * cube(a[0], dx) - dx * cube(a[1], dy)) / 3.0;
            }
            Piece::Arc { c, r, t0, t1 } => {
                // area in closed form, the rest by Gauss–Legendre on short sub-arcs.
                m.area += 0.5
                    * (r * r * (t1 - t0)
                        + r * (c[0] * (t1.sin() - t0.sin()) - c[1] * (t1.cos() - t0.cos())));
                let subs = ((t1 - t0) / (PI / 8.0)).ceil().max(1.0) as usize;
                let h = (t1 - t0) / subs as f64;
                for s in 0..subs {
                    let mid = t0 + (s as f64 + 0.5) * h;
                    for k in 0..8 {
                        let (xi, wi) = if k < 4 {
                            (GL_X[k], GL_W[k])
                        } else {
                            (-GL_X[k - 4], GL_W[k - 4])
                        };
                        let t = mid + 0.5 * h * xi;
                        let w = 0.5 * h * wi;
                        let (st, ct) = t.sin_cos();
                        let (x, y) = (c[0] + r * ct, c[1] + r * st);
                        let (dx, dy) = (-r * st, r * ct);
                        m.mx += w * 0.5 * x * x * dy;
                        m.my -= w * 0.5 * y * y * dx;
                        m.j += w * (x * x * x * dy - y * y * y * dx) / 3.0;
                    }
                }
            }
        }
    }
    m
}

/// Chains boundary pieces into closed rings (outer boundaries counter-clockwise, holes
/// clockwise); arcs are drawn with at most `max_step` radians per chord.
pub fn rings(pieces: &[Piece], max_step: f64) -> Vec<Vec<P>> {
    let polyline = |piece: &Piece| -> Vec<P> {
        match *piece {
            Piece::Line { a, b } => vec![a, b],
            Piece::Arc { c, r, t0, t1 } => {
                let k = ((t1 - t0) / max_step).ceil().max(1.0) as usize;
                (0..=k)
                    .map(|i| {
                        let t = t0 + (t1 - t0) * i as f64 / k as f64;
                        [c[0] + r * t.cos(), c[1] + r * t.sin()]
                    })
                    .collect()
            }
        }
    };
    let parts: Vec<Vec<P>> = pieces.iter().map(polyline).collect();
    let n = parts.len();
    let mut used = vec![false; n];
    // match each part's end to the nearest unused start (parts are few: O(n log n) via sort)
    let mut starts: Vec<(f64, usize)> = parts
        .iter()
        .enumerate()
        .map(|(i, p)| (p[0][0], i))
        .collect();
    starts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let scale = parts
        .iter()
        .flatten()
        .fold(1.0f64, |s, p| s.max(p[0].abs()).max(p[1].abs()));
    let eps = 1e-7 * scale;
    let find_next = |end: P, used: &Vec<bool>| -> Option<usize> {
        let lo = starts.partition_point(|s| s.0 < end[0] - eps);
        let mut best: Option<(f64, usize)> = None;
        for &(x, i) in &starts[lo..] {
            if x > end[0] + eps {
                break;
            }
            if used[i] {
                continue;
            }
            let s = parts[i][0];
            let d = (s[0] - end[0]).abs().max((s[1] - end[1]).abs());
            if d <= eps && best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, i));
            }
        }
        best.map(|b| b.1)
    };
    let mut out = Vec::new();
    for first in 0..n {
        if used[first] {
            continue;
        }
        used[first] = true;
        let mut ring: Vec<P> = parts[first].clone();
        loop {
            let end = *ring.last().expect("non-empty");
            match find_next(end, &used) {
                Some(i) => {
                    used[i] = true;
                    ring.extend_from_slice(&parts[i][1..]);
                }
                None => break,
            }
        }
        if ring.len() >= 3 {
            out.push(ring);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(v: &[P], closed: bool, r: f64) -> Moments {
        moments(&union_boundary(v, closed, r))
    }

    #[test]
    fn disk_and_rod() {
        let m = area(&[[0.3, -0.2]], false, 0.5);
        assert!((m.area - PI * 0.25).abs() < 1e-14);
        assert!((m.mx / m.area - 0.3).abs() < 1e-13 && (m.my / m.area + 0.2).abs() < 1e-13);
        // rod of length 2, radius 0.1: stadium
        let m = area(&[[-1.0, 0.0], [1.0, 0.0]], false, 0.1);
        assert!((m.area - (0.4 + PI * 0.01)).abs() < 1e-13, "{}", m.area);
    }

    #[test]
    fn square_ring_with_hole() {
        // closed unit square centre line, radius 0.1: outer rounded square minus inner square
        let v = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let m = area(&v, true, 0.1);
        let outer = 1.2 * 1.2 - 4.0 * 0.01 + PI * 0.01;
        let inner = 0.8 * 0.8;
        assert!(
            (m.area - (outer - inner)).abs() < 1e-12,
            "{} vs {}",
            m.area,
            outer - inner
        );
        assert!((m.mx / m.area - 0.5).abs() < 1e-12);
    }

    #[test]
    fn folded_line_overlaps_itself() {
        // a hairpin whose legs are closer than the thickness: area < tube formula
        let v = [[0.0, 0.0], [1.0, 0.0], [0.0, 0.05]];
        let m = area(&v, false, 0.1);
        let tube = 2.0 * 0.1 * (1.0 + (1.0f64 + 0.0025).sqrt()) + PI * 0.01;
        assert!(m.area < tube && m.area > 0.2, "{}", m.area);
        assert_eq!(rings(&union_boundary(&v, false, 0.1), 0.1).len(), 1);
    }
}
