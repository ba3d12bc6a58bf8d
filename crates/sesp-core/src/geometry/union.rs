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

use crate::error::{Result, SespError};
use crate::sampling::streams::{Monitor, Unwatched};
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
    Disk {
        c: P,
        r: f64,
    },
    /// `ang`: the direction of `e` (atan2), kept for the circle covers.
    Rect {
        a: P,
        e: P,
        len: f64,
        r: f64,
        ang: f64,
    },
}

impl Prim {
    fn aabb(&self) -> Aabb {
        match *self {
            Prim::Disk { c, r } => Aabb::new(
                Point::new(c[0] - r, c[1] - r),
                Point::new(c[0] + r, c[1] + r),
            ),
            Prim::Rect { a, e, len, r, .. } => {
                let b = [a[0] + e[0] * len, a[1] + e[1] * len];
                Aabb::new(
                    Point::new(a[0].min(b[0]) - r, a[1].min(b[1]) - r),
                    Point::new(a[0].max(b[0]) + r, a[1].max(b[1]) + r),
                )
            }
        }
    }
}

/// Segments whose ends lie within this × the shape's scale (its largest coordinate plus
/// the half-width) of another segment's line are collinear with it. A centre line that
/// folds back on itself, exactly (`[0, 0] → [1, 0] → [0, 0]`) or to rounding (the
/// flanks of a SeSP of n → 0 lie on the axes to 1e-300), lays a rectangle over
/// another; their long sides coincide, neither strictly covers the other, and the area
/// counted that strip twice (issue #31: 0.1579 for 0.1079). So the part of a segment
/// that runs along an earlier collinear one is cut away before the union (its
/// rectangle lies inside the earlier one's, widened by this band; the vertex disks all
/// stay): the union moves by at most the band times the length, 1e-9 relative, and
/// what remains has no two coincident sides.
pub const COINCIDENT: f64 = 1e-9;

/// Primitives between two calls of the monitor in [`union_boundary_watched`] (each
/// costs its overlapping neighbours: ~0.1–10 ms per call for the shapes that need it).
const MONITOR_EVERY: usize = 256;

/// The primitives of a thick polyline: its vertex disks (exact duplicates removed) and
/// the rectangles of its segments, each cut where it runs along an earlier one
/// ([`COINCIDENT`]).
fn primitives(vertices: &[P], closed: bool, radius: f64) -> Vec<Prim> {
    let mut prims: Vec<Prim> = Vec::new();
    // Vertex disks, without exact duplicates (two identical circles would both claim the
    // same boundary).
    // (−0 is 0: sorted apart by total_cmp, the two copies of a point at the origin of a
    // fold-back would each keep their circle)
    let zero = |x: f64| if x == 0.0 { 0.0 } else { x };
    let mut seen: Vec<P> = vertices.iter().map(|p| [zero(p[0]), zero(p[1])]).collect();
    seen.sort_by(|p, q| p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1])));
    seen.dedup();
    for &c in &seen {
        prims.push(Prim::Disk { c, r: radius });
    }
    for (a, b) in uncovered_segments(vertices, closed, radius) {
        // hypot: a segment 1e-300 long has a direction too
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let e = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
        prims.push(Prim::Rect {
            a,
            e,
            len,
            r: radius,
            ang: e[1].atan2(e[0]),
        });
    }
    prims
}

/// The centre line's segments, each less the parts that run along an earlier segment
/// (collinear within the [`COINCIDENT`] band and overlapping it). A remaining piece
/// ends at a vertex: its own or the earlier segment's end, so every piece's ends carry
/// a vertex disk.
fn uncovered_segments(vertices: &[P], closed: bool, radius: f64) -> Vec<(P, P)> {
    let k = vertices.len();
    let n_seg = if closed && k > 2 {
        k
    } else {
        k.saturating_sub(1)
    };
    let raw: Vec<(P, P)> = (0..n_seg)
        .map(|i| (vertices[i], vertices[(i + 1) % k]))
        .filter(|(a, b)| (b[0] - a[0]).hypot(b[1] - a[1]) > 0.0)
        .collect();
    let scale = vertices
        .iter()
        .fold(0.0f64, |s, p| s.max(p[0].abs()).max(p[1].abs()))
        + radius;
    let band = COINCIDENT * scale;
    let boxes: Vec<Aabb> = raw
        .iter()
        .map(|(a, b)| {
            Aabb::new(
                Point::new(a[0].min(b[0]) - band, a[1].min(b[1]) - band),
                Point::new(a[0].max(b[0]) + band, a[1].max(b[1]) + band),
            )
        })
        .collect();
    let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &boxes);
    // kept pieces per raw segment, as (t0, p0, t1, p1) along the segment
    let mut kept: Vec<Vec<(P, P)>> = Vec::with_capacity(raw.len());
    let mut earlier: Vec<usize> = Vec::new();
    for (j, &(a, b)) in raw.iter().enumerate() {
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let e = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
        // distance from the segment's line, and position along it (0 at a, 1 at b)
        let off = |p: P| ((p[0] - a[0]) * e[1] - (p[1] - a[1]) * e[0]).abs();
        let at = |p: P| ((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / len;
        let mut rest: Vec<(f64, P, f64, P)> = vec![(0.0, a, 1.0, b)];
        earlier.clear();
        earlier.extend(
            bvh.intersect_aabb(&boxes[j])
                .map(|i| i as usize)
                .filter(|&i| i < j),
        );
        earlier.sort_unstable();
        for &i in &earlier {
            for &(p, q) in &kept[i] {
                if off(p) > band || off(q) > band {
                    continue;
                }
                let (mut t0, mut p0, mut t1, mut p1) = (at(p), p, at(q), q);
                if t0 > t1 {
                    std::mem::swap(&mut t0, &mut t1);
                    std::mem::swap(&mut p0, &mut p1);
                }
                if (t1.min(1.0) - t0.max(0.0)) * len <= band {
                    continue; // they only touch end to end
                }
                let mut next = Vec::with_capacity(rest.len() + 1);
                for &(s0, q0, s1, q1) in &rest {
                    if s1 <= t0 || s0 >= t1 {
                        next.push((s0, q0, s1, q1));
                        continue;
                    }
                    if s0 < t0 {
                        next.push((s0, q0, t0, p0));
                    }
                    if s1 > t1 {
                        next.push((t1, p1, s1, q1));
                    }
                }
                rest = next;
            }
        }
        kept.push(
            rest.into_iter()
                .filter(|&(s0, q0, s1, q1)| {
                    (s1 - s0) * len > band && (q1[0] - q0[0]).hypot(q1[1] - q0[1]) > 0.0
                })
                .map(|(_, q0, _, q1)| (q0, q1))
                .collect(),
        );
    }
    kept.into_iter().flatten().collect()
}

/// How many pairs of primitives the exact union of this thick polyline tests
/// (estimated from a sample of 256 primitives' overlapping neighbours, exact for fewer):
/// its cost, which grows as the square of the vertices within a thickness of each
/// other (a polyline of 10⁴ vertices in a unit square tests ~10⁸ pairs).
pub fn union_cost(vertices: &[P], closed: bool, radius: f64) -> f64 {
    let prims = primitives(vertices, closed, radius);
    if prims.is_empty() {
        return 0.0;
    }
    let aabbs: Vec<Aabb> = prims.iter().map(Prim::aabb).collect();
    let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);
    let picks = prims.len().min(256);
    let step = prims.len() as f64 / picks as f64;
    let hits: usize = (0..picks)
        .map(|i| {
            bvh.intersect_aabb(&aabbs[(i as f64 * step) as usize])
                .count()
        })
        .sum();
    hits as f64 * prims.len() as f64 / picks as f64
}

/// The boundary of the union of a thick polyline, as oriented pieces.
pub fn union_boundary(vertices: &[P], closed: bool, radius: f64) -> Vec<Piece> {
    match union_boundary_watched(vertices, closed, radius, &mut Unwatched) {
        Ok(pieces) => pieces,
        Err(_) => unreachable!("an unwatched union is never stopped"),
    }
}

/// [`union_boundary`] that asks `monitor` every few hundred primitives whether to go on
/// (`(done, total, 0)`); stopped, it returns [`SespError::Interrupted`]. The union of a
/// dense or self-crossing polyline costs the square of its vertex count
/// ([`union_cost`]), so a build can take minutes and must hear Ctrl-C.
pub fn union_boundary_watched(
    vertices: &[P],
    closed: bool,
    radius: f64,
    monitor: &mut dyn Monitor,
) -> Result<Vec<Piece>> {
    let prims = primitives(vertices, closed, radius);
    let aabbs: Vec<Aabb> = prims.iter().map(Prim::aabb).collect();
    let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);

    let mut pieces = Vec::new();
    let mut cover: Vec<(f64, f64)> = Vec::new();
    for (k, prim) in prims.iter().enumerate() {
        if k % MONITOR_EVERY == MONITOR_EVERY - 1
            && !monitor.update(k as u64, prims.len() as u64, 0.0)
        {
            return Err(SespError::Interrupted);
        }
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
            Prim::Rect { a, e, len, r, .. } => {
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
    Ok(pieces)
}

/// Parameter interval of the line p0→p1 (s in [0, 1]) strictly inside `prim`.
fn line_cover(p0: P, p1: P, prim: &Prim, out: &mut Vec<(f64, f64)>) {
    let d = [p1[0] - p0[0], p1[1] - p0[1]];
    match *prim {
        Prim::Disk { c, r } => {
            // From the line's distance to the centre (a cross product) and the foot of
            // the perpendicular, not the quadratic in s: its constant |p0 − c|² − r²
            // cancels where the line nearly touches the circle (a fold-back's end disk
            // beside the side it returns along), losing the chord's width to rounding.
            let w = [p0[0] - c[0], p0[1] - c[1]];
            let qa = d[0] * d[0] + d[1] * d[1];
            if qa > 0.0 {
                let len = qa.sqrt();
                let off = ((w[0] * d[1] - w[1] * d[0]) / len).abs();
                if off < r {
                    let half = ((r - off) * (r + off)).sqrt() / len;
                    let foot = -(w[0] * d[0] + w[1] * d[1]) / qa;
                    out.push((foot - half, foot + half));
                }
            }
        }
        Prim::Rect { a, e, len, r, .. } => {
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
            // hypot: disks 1e-300 apart (a SeSP's fold-back at n -> 0) are two, each
            // covering half the other's circle, not one counted twice
            let d2 = dx * dx + dy * dy;
            let d = if d2 > 1e-200 { d2.sqrt() } else { dx.hypot(dy) };
            if d == 0.0 {
                return r2 > r;
            }
            // equal radii (every shape's disks): d / 2r, which holds at d = 5e-324 too,
            // where 2 r d underflows and the general form is 0 / 0 (found by hypothesis)
            let cosb = if r == r2 {
                0.5 * d / r
            } else {
                ((r - r2) * (r + r2) + d * d) / (2.0 * r * d)
            };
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
        Prim::Rect {
            a,
            e,
            len,
            r: rr,
            ang,
        } => {
            // A rectangle of the same radius ending at this circle's centre covers, in
            // closed form, the directions within 90° of its segment (cut at its far end).
            let b = [a[0] + len * e[0], a[1] + len * e[1]];
            if rr == r && (c == a || c == b) {
                let dir = if c == a { ang } else { ang + PI };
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
            // The circle's point at angle θ is inside iff each of the four constraints
            // g + r cos(θ − φ) > 0 holds (u > 0, u < len, |v| < rr in the rectangle's
            // frame): each holds on one arc around φ, and the cover is their
            // intersection. In closed form, so a circle tangent to a side (a fold-back's
            // end disk on the rectangle beside it) loses one point, not a half.
            let w = [c[0] - a[0], c[1] - a[1]];
            let (uc, vc) = (w[0] * e[0] + w[1] * e[1], -w[0] * e[1] + w[1] * e[0]);
            let g = [uc, len - uc, rr - vc, rr + vc];
            // most candidates of the box tree miss the circle: no trigonometry for them
            if g.iter().any(|&g| g <= -r) {
                return false;
            }
            if g.iter().all(|&g| g >= r) {
                return true;
            }
            let along = ang;
            let across = along + FRAC_PI_2;
            let mut cur = Arcs::full();
            for (g, phi) in [
                (g[0], along),
                (g[1], along + PI),
                (g[2], across + PI),
                (g[3], across),
            ] {
                if g >= r {
                    continue; // the whole circle (but for a tangent point) satisfies it
                }
                let beta = (-g / r).acos();
                cur = cur.intersect(&Arcs::arc(phi - beta, phi + beta));
                if cur.is_empty() {
                    return false;
                }
            }
            if cur.is_full() {
                return true;
            }
            out.extend_from_slice(cur.as_slice());
            false
        }
    }
}

/// At most a few disjoint intervals of [0, 2π), sorted, without allocating.
#[derive(Clone, Copy)]
struct Arcs {
    v: [(f64, f64); 8],
    n: usize,
}

impl Arcs {
    fn full() -> Self {
        let mut a = Arcs {
            v: [(0.0, 0.0); 8],
            n: 1,
        };
        a.v[0] = (0.0, TAU);
        a
    }
    /// The arc (t0, t1), t1 > t0, shorter than a turn.
    fn arc(t0: f64, t1: f64) -> Self {
        let mut a = Arcs {
            v: [(0.0, 0.0); 8],
            n: 0,
        };
        let s = t0.rem_euclid(TAU);
        let e = s + (t1 - t0);
        if e <= TAU {
            a.v[0] = (s, e);
            a.n = 1;
        } else {
            a.v[0] = (0.0, e - TAU);
            a.v[1] = (s, TAU);
            a.n = 2;
        }
        a
    }
    fn as_slice(&self) -> &[(f64, f64)] {
        &self.v[..self.n]
    }
    fn is_empty(&self) -> bool {
        self.n == 0
    }
    fn is_full(&self) -> bool {
        self.n == 1 && self.v[0] == (0.0, TAU)
    }
    fn intersect(&self, other: &Arcs) -> Arcs {
        let mut out = Arcs {
            v: [(0.0, 0.0); 8],
            n: 0,
        };
        let (x, y) = (self.as_slice(), other.as_slice());
        let (mut i, mut j) = (0, 0);
        while i < x.len() && j < y.len() {
            let lo = x[i].0.max(y[j].0);
            let hi = x[i].1.min(y[j].1);
            if hi > lo && out.n < out.v.len() {
                out.v[out.n] = (lo, hi);
                out.n += 1;
            }
            if x[i].1 < y[j].1 {
                i += 1;
            } else {
                j += 1;
            }
        }
        out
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
    cover.sort_unstable_by(|x, y| x.0.total_cmp(&y.0));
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

/// How many points [`rings`] draws for `pieces` at `max_step` (infinite where a step
/// would draw more than an f64 counts): what an outline costs before it is drawn.
pub fn ring_points(pieces: &[Piece], max_step: f64) -> f64 {
    pieces
        .iter()
        .map(|p| match *p {
            Piece::Line { .. } => 2.0,
            Piece::Arc { t0, t1, .. } => ((t1 - t0) / max_step).ceil().max(1.0) + 1.0,
        })
        .sum()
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

    /// An independent union: area, first moments and polar moment of the thick
    /// polyline by scanlines (each row's x-intervals of the vertex disks and segment
    /// rectangles, merged), 8-point Gauss–Legendre in y on about `rows` sub-intervals
    /// cut at every height where a disk or a rectangle corner starts or ends (where
    /// the row's width jumps).
    pub(super) fn scanline(v: &[P], closed: bool, r: f64, rows: usize) -> Moments {
        let n_seg = if closed && v.len() > 2 {
            v.len()
        } else {
            v.len().saturating_sub(1)
        };
        let quads: Vec<[P; 4]> = (0..n_seg)
            .filter_map(|i| {
                let (a, b) = (v[i], v[(i + 1) % v.len()]);
                let len = (b[0] - a[0]).hypot(b[1] - a[1]);
                (len > 0.0).then(|| {
                    let n = [-(b[1] - a[1]) / len * r, (b[0] - a[0]) / len * r];
                    [
                        [a[0] - n[0], a[1] - n[1]],
                        [b[0] - n[0], b[1] - n[1]],
                        [b[0] + n[0], b[1] + n[1]],
                        [a[0] + n[0], a[1] + n[1]],
                    ]
                })
            })
            .collect();
        let mut cuts: Vec<f64> = v.iter().flat_map(|c| [c[1] - r, c[1] + r]).collect();
        cuts.extend(quads.iter().flatten().map(|q| q[1]));
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let (lo, hi) = (cuts[0], cuts[cuts.len() - 1]);
        let mut m = Moments::default();
        let mut iv: Vec<(f64, f64)> = Vec::new();
        let mut row = |y: f64, h: f64, m: &mut Moments| {
            iv.clear();
            for c in v {
                let dy = y - c[1];
                if dy.abs() < r {
                    let w = (r * r - dy * dy).sqrt();
                    iv.push((c[0] - w, c[0] + w));
                }
            }
            for q in &quads {
                let (mut a, mut b) = (f64::INFINITY, f64::NEG_INFINITY);
                for k in 0..4 {
                    let (p, s) = (q[k], q[(k + 1) % 4]);
                    if (p[1] - y) * (s[1] - y) <= 0.0 && p[1] != s[1] {
                        let x = p[0] + (y - p[1]) / (s[1] - p[1]) * (s[0] - p[0]);
                        a = a.min(x);
                        b = b.max(x);
                    }
                }
                if a < b {
                    iv.push((a, b));
                }
            }
            iv.sort_by(|x, y| x.0.total_cmp(&y.0));
            let add = |(a, b): (f64, f64), m: &mut Moments| {
                m.area += (b - a) * h;
                m.mx += 0.5 * (b * b - a * a) * h;
                m.my += y * (b - a) * h;
                m.j += ((b * b * b - a * a * a) / 3.0 + y * y * (b - a)) * h;
            };
            let mut cur: Option<(f64, f64)> = None;
            for &(a, b) in &iv {
                cur = match cur {
                    Some((c0, c1)) if a <= c1 => Some((c0, c1.max(b))),
                    Some(done) => {
                        add(done, m);
                        Some((a, b))
                    }
                    None => Some((a, b)),
                };
            }
            if let Some(done) = cur {
                add(done, m);
            }
        };
        for w in cuts.windows(2) {
            let (y0, y1) = (w[0], w[1]);
            let parts = ((rows as f64 * (y1 - y0) / (hi - lo)).ceil() as usize).max(1);
            let h = (y1 - y0) / parts as f64;
            for p in 0..parts {
                let mid = y0 + (p as f64 + 0.5) * h;
                for k in 0..8 {
                    let (x, wt) = if k < 4 {
                        (GL_X[k], GL_W[k])
                    } else {
                        (-GL_X[k - 4], GL_W[k - 4])
                    };
                    row(mid + 0.5 * h * x, 0.5 * h * wt, &mut m);
                }
            }
        }
        m
    }

    /// Area, centroid and polar moment about the centroid agree to `tol` (relative to
    /// the area, its extent and its moment).
    fn agree(got: Moments, want: Moments, tol: f64, what: &str) {
        let c = |m: Moments| [m.mx / m.area, m.my / m.area];
        let inertia = |m: Moments| m.j - (m.mx * m.mx + m.my * m.my) / m.area;
        let (cg, cw) = (c(got), c(want));
        assert!(
            (got.area - want.area).abs() <= tol * want.area,
            "{what}: area {} vs {}",
            got.area,
            want.area
        );
        assert!(
            (cg[0] - cw[0]).abs().max((cg[1] - cw[1]).abs()) <= tol.sqrt() * 1e-2,
            "{what}: centroid {cg:?} vs {cw:?}"
        );
        assert!(
            (inertia(got) - inertia(want)).abs() <= tol * inertia(want),
            "{what}: inertia {} vs {}",
            inertia(got),
            inertia(want)
        );
    }

    #[test]
    fn a_centre_line_folded_back_counts_its_strip_once() {
        // [0,0] → [1,0] → [0,0] is the stadium of [0,0] → [1,0]: issue #31 had 0.1579
        let stadium = area(&[[0.0, 0.0], [1.0, 0.0]], false, 0.05);
        assert!((stadium.area - (0.1 + PI * 0.0025)).abs() < 1e-14);
        for v in [
            vec![[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]],
            vec![[0.0, 0.0], [1.0, 0.0], [0.5, 0.0]], // had 0.1329
            vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1e-12]],
            vec![[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [1.0, 0.0], [0.25, 0.0]],
            vec![[1.0, 0.0], [0.0, 0.0], [0.75, 0.0], [0.0, -0.0]],
            // found by hypothesis: −0 and 0 sorted apart, two disks at one point
            vec![
                [0.0, 0.0],
                [1.0, 0.0],
                [-0.0, 0.0],
                [0.0, 0.0],
                [-0.0, -0.0],
            ],
        ] {
            let m = area(&v, false, 0.05);
            // the same union as the stadium, whose sides the fold-back no longer doubles
            agree(m, stadium, 1e-9, &format!("{v:?}"));
            assert_eq!(
                rings(&union_boundary(&v, false, 0.05), 0.1).len(),
                1,
                "{v:?}"
            );
        }
        // found by hypothesis: disks 5e-324 apart, whose general cover was 0 / 0 (area 0)
        let d = area(&[[0.0, 0.0], [0.0, 5e-324], [0.0, 0.0]], false, 0.125);
        assert!((d.area - PI * 0.125 * 0.125).abs() < 1e-15, "{}", d.area);
        // closed: a square ring traced twice is the square ring
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let twice: Vec<P> = sq.iter().chain(sq.iter()).copied().collect();
        agree(
            area(&twice, true, 0.1),
            area(&sq, true, 0.1),
            1e-12,
            "square twice",
        );
    }

    #[test]
    fn spikes_and_fold_backs_match_scanlines() {
        let cases: [(&[P], bool, f64); 7] = [
            // a spike: out and back at a small angle, the legs overlapping
            (&[[0.0, 0.0], [1.0, 0.0], [0.0, 0.02]], false, 0.05),
            // a spike back along the same line, past the start
            (&[[0.0, 0.0], [1.0, 0.0], [-0.3, 0.0]], false, 0.05),
            // a hairpin whose legs meet face to face (gap = thickness)
            (
                &[[0.0, 0.0], [1.0, 0.0], [1.0, 0.1], [0.0, 0.1]],
                false,
                0.05,
            ),
            // a zigzag folded on itself with a tail
            (
                &[[0.0, 0.0], [1.0, 0.0], [0.2, 0.0], [0.8, 0.0], [0.5, 0.5]],
                false,
                0.07,
            ),
            // a closed triangle with a fold-back vertex
            (
                &[[0.0, 0.0], [1.0, 0.0], [0.5, 0.0], [0.5, 0.8]],
                true,
                0.04,
            ),
            // a cross traced from its centre, as a SeSP of n -> 0 is
            (
                &[
                    [0.0, 0.0],
                    [0.0, 1.0],
                    [0.0, 0.0],
                    [-1.0, 0.0],
                    [-0.0, 0.0],
                    [0.0, -1.0],
                    [0.0, -0.0],
                ],
                false,
                0.05,
            ),
            // the cross with legs 1e-300 apart
            (
                &[
                    [1e-300, 0.0],
                    [1e-300, 1.0],
                    [-1e-300, 1e-300],
                    [-1.0, 1e-300],
                    [-1.0, -1e-300],
                    [-1e-300, -1e-300],
                    [-1e-300, -1.0],
                ],
                false,
                0.05,
            ),
        ];
        for (v, closed, r) in cases {
            let got = area(v, closed, r);
            let want = scanline(v, closed, r, 40_000);
            // Gauss in rows between the cuts: exact but at the kinks where two rows'
            // intervals merge and at the disks' tops (√ singularities): 1e-9 here
            agree(got, want, 3e-9, &format!("{v:?}"));
        }
    }

    #[test]
    fn a_stopped_union_says_so() {
        let v: Vec<P> = (0..2000).map(|i| [i as f64 * 1e-3, 0.0]).collect();
        let mut calls = 0;
        let mut stop = |_: u64, _: u64, _: f64| {
            calls += 1;
            false
        };
        assert_eq!(
            union_boundary_watched(&v, false, 0.05, &mut stop).map(|p| p.len()),
            Err(SespError::Interrupted)
        );
        assert_eq!(calls, 1);
        // the cost estimate counts the overlapping pairs: ~100 neighbours per primitive
        let cost = union_cost(&v, false, 0.05);
        assert!((5e5..5e6).contains(&cost), "{cost}");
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
