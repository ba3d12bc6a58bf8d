//! A hierarchy of bounding capsules over runs of consecutive centre-line segments.
//!
//! Why capsules and not boxes: at the default tolerance a SeSP has ~700 segments of
//! length ~0.01 while the overlap margin (the sum of half-widths) is ~0.1, so boxes
//! inflated by the margin overlap for hundreds of segment pairs near a contact. A run of
//! consecutive segments is nearly straight, so the capsule around its chord is thin at
//! every scale (its radius is the run's sagitta, ~ℓ²κ/8 for a run of length ℓ and
//! curvature κ) and a near-contact query only descends where the lines really come close.
//!
//! Node k covers segments `first .. first + len`; its left child is node k + 1, its right
//! child node `right`. A node's capsule is the chord from the run's first vertex to its
//! last, with the largest distance of any vertex of the run from that chord as radius; the
//! capsule is convex and holds every vertex, so it holds the whole run.
//!
//! A node of two or more segments also carries a *fat arc* when one fits the run more
//! tightly than its capsule: the circle through the run's ends and middle vertex, and a
//! band `e` such that every run point lies within `e` of the circle, and every point of
//! the arc (the circle's part the run sweeps, seen from its centre) lies within `e` of
//! the run. A capsule's radius shrinks like ℓ²κ/8; the band of a circle only with the
//! change of curvature along the run, so a circular centre line (n = 2) is decided at
//! the root and other curves one or two levels higher than by capsules alone.

use super::pose::Pose;
use std::mem::MaybeUninit;

/// Segments are indexed by `u32`, so a tree is at most 33 levels deep; a traversal step
/// pops one pair and pushes at most four, one level down in at least one tree, so the
/// stack never holds more than 1 + 3 × (33 + 33) pairs.
const STACK: usize = 200;

/// One node: a capsule (chord `p`–`q`, radius `r`) and the run of segments it bounds.
#[derive(Debug, Clone, Copy)]
struct Node {
    p: [f64; 2],
    q: [f64; 2],
    r: f64,
    /// Midpoint of the chord and the radius of the disk around it holding the capsule,
    /// for a cheap first rejection.
    mid: [f64; 2],
    reach: f64,
    /// The fat arc (see the module docs); [`Arc::NONE`] when the node has none.
    arc: Arc,
    first: u32,
    len: u32,
    right: u32,
}

impl Node {
    #[inline]
    fn is_leaf(&self) -> bool {
        self.len == 1
    }
}

/// The capsule hierarchy of one shape's centre line (built once per shape).
#[derive(Debug, Clone)]
pub struct CapsuleTree {
    nodes: Vec<Node>,
    /// Node of each segment's leaf.
    leaf: Vec<u32>,
}

/// A rigid map taking b's body frame into a's (rotation, then translation).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rel {
    c: f64,
    s: f64,
    t: [f64; 2],
}

impl Rel {
    /// The map of a relative pose (b's origin and angle in a's frame).
    pub(crate) fn new(rel: &Pose) -> Self {
        let (s, c) = rel.angle.sin_cos();
        Rel {
            c,
            s,
            t: [rel.x, rel.y],
        }
    }

    /// cos and sin of the rotation.
    #[inline]
    pub(crate) fn cos_sin(&self) -> (f64, f64) {
        (self.c, self.s)
    }

    /// The rotation alone (for directions).
    #[inline]
    pub(crate) fn rotate(&self, p: [f64; 2]) -> [f64; 2] {
        [self.c * p[0] - self.s * p[1], self.s * p[0] + self.c * p[1]]
    }

    #[inline]
    pub(crate) fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        [
            self.c * p[0] - self.s * p[1] + self.t[0],
            self.s * p[0] + self.c * p[1] + self.t[1],
        ]
    }
}

impl CapsuleTree {
    /// Builds the hierarchy over `segments`, which must be consecutive pieces of one
    /// polyline (segment k + 1 starts where segment k ends), at least one of them.
    pub(crate) fn new(segments: &[[[f64; 2]; 2]]) -> Self {
        assert!(
            !segments.is_empty(),
            "a centre line has at least one segment"
        );
        let mut nodes = Vec::with_capacity(2 * segments.len());
        build(segments, 0, segments.len(), &mut nodes);
        let mut leaf = vec![0u32; segments.len()];
        for (k, n) in nodes.iter().enumerate() {
            if n.is_leaf() {
                leaf[n.first as usize] = k as u32;
            }
        }
        CapsuleTree { nodes, leaf }
    }

    /// Number of nodes (2 × segments − 1).
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Always false: a tree has at least its root.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }
}

fn build(segs: &[[[f64; 2]; 2]], lo: usize, hi: usize, nodes: &mut Vec<Node>) -> u32 {
    let k = nodes.len();
    let (p, q) = (segs[lo][0], segs[hi - 1][1]);
    let mut r2: f64 = 0.0;
    let mut scale: f64 = 0.0;
    for s in &segs[lo..hi] {
        for v in s {
            r2 = r2.max(point_segment_d2(*v, p, q));
            scale = scale.max(v[0].abs()).max(v[1].abs());
        }
    }
    // Inflate by a few rounding units so the bound survives the query's own rounding.
    let r = if hi - lo == 1 {
        0.0
    } else {
        r2.sqrt() + 1e-12 * (1.0 + scale)
    };
    let mid = [0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1])];
    let half = 0.5 * (q[0] - p[0]).hypot(q[1] - p[1]);
    let arc = if hi - lo > 1 {
        fit_arc(&segs[lo..hi]).filter(|a| a.band < r)
    } else {
        None
    };
    let arc = arc.unwrap_or(Arc::NONE);
    nodes.push(Node {
        p,
        q,
        r,
        mid,
        reach: half + r + 1e-12 * (1.0 + scale),
        arc,
        first: lo as u32,
        len: (hi - lo) as u32,
        right: 0,
    });
    if hi - lo > 1 {
        let m = lo + (hi - lo) / 2;
        build(segs, lo, m, nodes);
        let right = build(segs, m, hi, nodes);
        nodes[k].right = right;
        // An arc no tighter than the children's capsules saves no level of the walk and
        // costs twice a capsule test (docs/benchmarks.md): drop it.
        let children = nodes[k + 1].r.max(nodes[right as usize].r);
        if nodes[k].arc.band >= children {
            nodes[k].arc = Arc::NONE;
        }
    }
    k as u32
}

/// A fat arc of a run (see the module docs): centre, radius, band, the unit direction
/// of the arc's middle from the centre and the cosine of half its sweep (below −1 for a
/// full circle).
#[derive(Debug, Clone, Copy)]
struct Arc {
    c: [f64; 2],
    rad: f64,
    band: f64,
    w: [f64; 2],
    cos_half: f64,
}

impl Arc {
    /// No arc: an infinite band, which no gate passes.
    const NONE: Arc = Arc {
        c: [0.0; 2],
        rad: 0.0,
        band: f64::INFINITY,
        w: [1.0, 0.0],
        cos_half: 2.0,
    };

    /// The arc with b's frame mapped into a's by `rel` (centre moved, direction turned).
    #[inline]
    fn placed(&self, rel: &Rel) -> Arc {
        Arc {
            c: rel.apply(self.c),
            w: rel.rotate(self.w),
            ..*self
        }
    }
}

/// Largest circle radius an arc may have: flatter runs are left to their capsules,
/// which are then thin anyway, and the arc tests' rounding grows with the radius.
const MAX_ARC_RADIUS: f64 = 1e3;

/// A pair of nodes is tested by its arcs instead of its capsules when the bands sum to
/// less than this fraction of the capsule radii: an arc test costs about twice a
/// capsule test, so a merely tighter arc does not pay (measured in docs/benchmarks.md).
const ARC_GATE: f64 = 0.25;

/// How far inside the margin (or beyond it) an arc test must find a pair before it
/// decides without the segments: far above the rounding of the arc tests, and far below
/// any tolerance, so the arcs change no verdict and no visited segment pair.
const ARC_GAP: f64 = 1e-7;

/// The circle through the run's ends and middle vertex (a third and two thirds of the
/// way round for a closed run), with the band that bounds the run against it both ways,
/// or None for a run too straight for a circle or one that does not sweep its circle
/// monotonically enough to bound the arc by the run.
fn fit_arc(run: &[[[f64; 2]; 2]]) -> Option<Arc> {
    let v: Vec<[f64; 2]> = std::iter::once(run[0][0])
        .chain(run.iter().map(|s| s[1]))
        .collect();
    let k = v.len() - 1;
    let closed = v[0] == v[k];
    let (a, b, c) = if closed {
        (v[0], v[k / 3], v[2 * k / 3])
    } else {
        (v[0], v[k / 2], v[k])
    };
    let centre = circumcentre(a, b, c)?;
    let rad = (b[0] - centre[0]).hypot(b[1] - centre[1]);
    if !(rad.is_finite() && rad < MAX_ARC_RADIUS) {
        return None;
    }
    let rel = |x: [f64; 2]| [x[0] - centre[0], x[1] - centre[1]];
    // Band: vertices outside the circle, and segment interiors dipping inside it.
    let mut band: f64 = 0.0;
    let mut sweep: f64 = 0.0;
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for s in run {
        let (u, t) = (rel(s[0]), rel(s[1]));
        if u == [0.0, 0.0] || t == [0.0, 0.0] {
            return None;
        }
        band = band.max((u[0].hypot(u[1]) - rad).abs());
        band = band.max((t[0].hypot(t[1]) - rad).abs());
        band = band.max(rad - point_segment_d2(centre, s[0], s[1]).sqrt());
        // A segment seen from the centre sweeps less than π unless it passes through it.
        sweep += (u[0] * t[1] - u[1] * t[0]).atan2(u[0] * t[0] + u[1] * t[1]);
        (lo, hi) = (lo.min(sweep), hi.max(sweep));
    }
    // A run that turns back past its ends (a cusp) has points beyond the arc's sweep,
    // whose nearest arc point is not radial: no arc.
    let ends = (sweep.min(0.0) - 1e-12, sweep.max(0.0) + 1e-12);
    if lo < ends.0 || hi > ends.1 {
        return None;
    }
    let scale = centre[0].abs() + centre[1].abs() + rad + 1.0;
    let band = band + 1e-12 * scale;
    // The run's polar angle about the centre goes continuously from its first vertex's to
    // that plus `sweep` without leaving that range, so it crosses every ray in between and
    // every run point lies radially off an arc point: the arc is that range.
    if sweep.abs() < 1e-6 {
        return None;
    }
    let (start, full) = (rel(v[0]), sweep.abs() >= std::f64::consts::TAU - 1e-9);
    let a0 = start[1].atan2(start[0]) + 0.5 * sweep;
    Some(Arc {
        c: centre,
        rad,
        band,
        w: [a0.cos(), a0.sin()],
        cos_half: if full { -2.0 } else { (0.5 * sweep).cos() },
    })
}

/// Centre of the circle through three points, None when they are (nearly) collinear.
fn circumcentre(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> Option<[f64; 2]> {
    let (bx, by) = (b[0] - a[0], b[1] - a[1]);
    let (cx, cy) = (c[0] - a[0], c[1] - a[1]);
    let d = 2.0 * (bx * cy - by * cx);
    let (b2, c2) = (bx * bx + by * by, cx * cx + cy * cy);
    if d.abs() <= 1e-12 * (b2 + c2) {
        return None;
    }
    Some([
        a[0] + (cy * b2 - by * c2) / d,
        a[1] + (bx * c2 - cx * b2) / d,
    ])
}

/// One node's fat arc placed in a's frame, with its run's end points.
struct PlacedArc {
    arc: Arc,
    p: [f64; 2],
    q: [f64; 2],
}

impl PlacedArc {
    /// Whether the direction `v` (any length `l` > 0) lies in the sweep, up to `slack`
    /// in the cosine: no divisions, this runs at every arc test.
    #[inline]
    fn holds(&self, v: [f64; 2], l: f64, slack: f64) -> bool {
        v[0] * self.arc.w[0] + v[1] * self.arc.w[1] >= (self.arc.cos_half + slack) * l
    }

    /// Distance from `x` to the arc: radial when `x`'s direction from the centre lies in
    /// the sweep, else to the nearer end (distance to a circle point only grows with the
    /// angle away from the radial one).
    #[inline]
    fn distance_to(&self, x: [f64; 2]) -> f64 {
        let v = [x[0] - self.arc.c[0], x[1] - self.arc.c[1]];
        let l = (v[0] * v[0] + v[1] * v[1]).sqrt();
        if l > 0.0 && self.holds(v, l, 0.0) {
            return (l - self.arc.rad).abs();
        }
        let d2 = |e: [f64; 2]| (x[0] - e[0]) * (x[0] - e[0]) + (x[1] - e[1]) * (x[1] - e[1]);
        d2(self.p).min(d2(self.q)).sqrt()
    }
}

/// Lower and upper bounds on the distance between two arcs, within rounding of the
/// exact distance; `d` and `dv` are the distance and vector from a's centre to b's.
/// A closest pair is a crossing, two points on the line of centres, or has an end point
/// in it; every such candidate is tried.
fn arc_bounds(a: &PlacedArc, b: &PlacedArc, dv: [f64; 2], d: f64) -> (f64, f64) {
    let ends = a
        .distance_to(b.p)
        .min(a.distance_to(b.q))
        .min(b.distance_to(a.p))
        .min(b.distance_to(a.q));
    let (ra, rb) = (a.arc.rad, b.arc.rad);
    if d <= 1e-9 * (ra + rb) {
        // (Nearly) concentric: any two points are at least |ra − rb| apart.
        return (ends.min((ra - rb).abs()), ends);
    }
    let nv = [-dv[0], -dv[1]];
    let mut best = ends;
    for (sa, da) in [(1.0, dv), (-1.0, nv)] {
        if !a.holds(da, d, 0.0) {
            continue;
        }
        for (sb, db) in [(1.0, dv), (-1.0, nv)] {
            if b.holds(db, d, 0.0) {
                best = best.min((d + sb * rb - sa * ra).abs());
            }
        }
    }
    let (mut lo, mut hi) = (best, best);
    if d < ra + rb && d > (ra - rb).abs() {
        // Crossing circles: the crossing points lose accuracy near tangency, so they
        // count for the lower bound when near both sweeps, for the upper when well in.
        let x = 0.5 * (d * d + ra * ra - rb * rb) / d;
        let h = (ra * ra - x * x).max(0.0).sqrt();
        let (ux, uy) = (dv[0] / d, dv[1] / d);
        for h in [h, -h] {
            let ya = [x * ux - h * uy, x * uy + h * ux];
            let yb = [ya[0] - dv[0], ya[1] - dv[1]];
            if a.holds(ya, ra, -1e-6) && b.holds(yb, rb, -1e-6) {
                lo = 0.0;
                if a.holds(ya, ra, 1e-6) && b.holds(yb, rb, 1e-6) {
                    hi = 0.0;
                }
            }
        }
    }
    (lo, hi)
}

/// The fat arcs of nodes `na` and `nb` (b's mapped by `rel`), with their ends: the run's
/// end vertices, which lie on the circle (it is drawn through them) at the sweep's ends.
#[inline]
fn placed_arcs(na: &Node, nb: &Node, rel: &Rel) -> (PlacedArc, PlacedArc) {
    let a = PlacedArc {
        arc: na.arc,
        p: na.p,
        q: na.q,
    };
    let b = PlacedArc {
        arc: nb.arc.placed(rel),
        p: rel.apply(nb.p),
        q: rel.apply(nb.q),
    };
    (a, b)
}

/// What two nodes' fat arcs tell (b's mapped by `rel`): `Some(false)` when the runs are
/// certainly farther apart than `margin`, `Some(true)` (asked only when `accept`) when
/// they certainly come closer, None when the arcs cannot tell.
#[inline]
fn arc_verdict(na: &Node, nb: &Node, rel: &Rel, margin: f64, accept: bool) -> Option<bool> {
    let bands = na.arc.band + nb.arc.band;
    let (aa, ab) = (na.arc, nb.arc.placed(rel));
    let (dx, dy) = (ab.c[0] - aa.c[0], ab.c[1] - aa.c[1]);
    let d = (dx * dx + dy * dy).sqrt();
    // The circles' distance as curves bounds the arcs' from below, and is cheap.
    let cd = (d - aa.rad - ab.rad)
        .max((aa.rad - ab.rad).abs() - d)
        .max(0.0);
    if cd - bands >= margin + ARC_GAP {
        return Some(false);
    }
    let (a, b) = placed_arcs(na, nb, rel);
    let (lo, hi) = arc_bounds(&a, &b, [dx, dy], d);
    if lo - bands >= margin + ARC_GAP {
        Some(false)
    } else if accept && hi + bands < margin - ARC_GAP {
        Some(true)
    } else {
        None
    }
}

/// Squared distance from point `v` to segment `p`–`q`.
#[inline]
pub(crate) fn point_segment_d2(v: [f64; 2], p: [f64; 2], q: [f64; 2]) -> f64 {
    let (ex, ey) = (q[0] - p[0], q[1] - p[1]);
    let (wx, wy) = (v[0] - p[0], v[1] - p[1]);
    let l2 = ex * ex + ey * ey;
    let t = if l2 > 0.0 {
        ((wx * ex + wy * ey) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (dx, dy) = (wx - t * ex, wy - t * ey);
    dx * dx + dy * dy
}

/// Squared distance between segments `a0`–`a1` and `b0`–`b1` (zero when they cross).
#[inline]
fn segment_segment_d2(a0: [f64; 2], a1: [f64; 2], b0: [f64; 2], b1: [f64; 2]) -> f64 {
    let cross = |o: [f64; 2], u: [f64; 2], v: [f64; 2]| {
        (u[0] - o[0]) * (v[1] - o[1]) - (u[1] - o[1]) * (v[0] - o[0])
    };
    let (d1, d2) = (cross(a0, a1, b0), cross(a0, a1, b1));
    let (d3, d4) = (cross(b0, b1, a0), cross(b0, b1, a1));
    // Proper crossing: each segment's ends strictly on both sides of the other's line.
    // Touching and collinear cases fall through to the endpoint distances, which are
    // then zero (or a rounding unit), so the answer is continuous.
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return 0.0;
    }
    point_segment_d2(a0, b0, b1)
        .min(point_segment_d2(a1, b0, b1))
        .min(point_segment_d2(b0, a0, a1))
        .min(point_segment_d2(b1, a0, a1))
}

/// A small fixed stack for the dual traversal: no allocation and no initialisation
/// per query (a query is a few hundred nanoseconds; zeroing 200 slots would show).
struct Stack<T: Copy> {
    items: [MaybeUninit<T>; STACK],
    len: usize,
}

impl<T: Copy> Stack<T> {
    fn new(first: T) -> Self {
        let mut s = Stack {
            items: [const { MaybeUninit::uninit() }; STACK],
            len: 0,
        };
        s.push(first);
        s
    }
    #[inline]
    fn push(&mut self, t: T) {
        // Indexing checks the bound (see STACK for why it is never reached).
        self.items[self.len] = MaybeUninit::new(t);
        self.len += 1;
    }
    #[inline]
    fn pop(&mut self) -> Option<T> {
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        // SAFETY: slots below `len` were written by `push` and never moved out (T: Copy).
        Some(unsafe { self.items[self.len].assume_init() })
    }
}

/// Which node of a pair to open: the leaf stays, otherwise the larger capsule opens.
#[inline]
fn open_a(na: &Node, nb: &Node) -> bool {
    !na.is_leaf() && (nb.is_leaf() || na.reach >= nb.reach)
}

/// Whether to open both nodes of a pair at once: neither a leaf, reaches within 2×.
#[inline]
fn both_open(na: &Node, nb: &Node) -> bool {
    !na.is_leaf() && !nb.is_leaf() && na.reach < 2.0 * nb.reach && nb.reach < 2.0 * na.reach
}

#[inline]
fn children(ta: &CapsuleTree, k: u32) -> [u32; 2] {
    [k + 1, ta.nodes[k as usize].right]
}

/// Whether the disks around nodes `na` and `nb` (b's mapped by `rel`) are `margin` apart.
#[inline]
fn discs_apart(na: &Node, nb: &Node, rel: &Rel, margin: f64) -> bool {
    let bm = rel.apply(nb.mid);
    let reach = margin + na.reach + nb.reach;
    let (dx, dy) = (bm[0] - na.mid[0], bm[1] - na.mid[1]);
    dx * dx + dy * dy >= reach * reach
}

/// The squared distance of the chords of nodes `na` and `nb` (b's mapped by `rel`) when
/// their capsules may come within `margin` of each other (first the cheap test of the
/// disks around them, then the chords against `margin` + both radii), else None.
#[inline]
fn near_chords(na: &Node, nb: &Node, rel: &Rel, margin: f64) -> Option<f64> {
    if discs_apart(na, nb, rel, margin) {
        return None;
    }
    let d2 = segment_segment_d2(na.p, na.q, rel.apply(nb.p), rel.apply(nb.q));
    let lim = margin + na.r + nb.r;
    (d2 < lim * lim).then_some(d2)
}

/// Calls `visit(i, j, d2)` for every segment i of a and j of b (b mapped by `rel`)
/// whose squared centre-line distance `d2` is below `margin²`, until `visit` returns
/// true; returns whether it did.
pub(crate) fn find_near(
    ta: &CapsuleTree,
    tb: &CapsuleTree,
    rel: &Rel,
    margin: f64,
    early: bool,
    mut visit: impl FnMut(u32, u32, f64) -> bool,
) -> bool {
    let mut stack = Stack::new((0u32, 0u32));
    while let Some((ia, ib)) = stack.pop() {
        let na = &ta.nodes[ia as usize];
        let nb = &tb.nodes[ib as usize];
        if na.arc.band + nb.arc.band < ARC_GATE * (na.r + nb.r) {
            // Both have arcs much tighter than their capsules: the arcs decide, or open.
            if discs_apart(na, nb, rel, margin) {
                continue;
            }
            match arc_verdict(na, nb, rel, margin, early) {
                Some(false) => continue,
                Some(true) => return true,
                None => {}
            }
            open(ta, tb, ia, ib, &mut stack);
            continue;
        }
        let Some(d2) = near_chords(na, nb, rel, margin) else {
            continue;
        };
        if early && margin > na.r + nb.r {
            // Every chord point lies within r of its run (see the module docs), so
            // the runs are closer than chord distance + ra + rb: certainly near.
            let sure = margin - na.r - nb.r;
            if d2 < sure * sure {
                return true;
            }
        }
        if na.is_leaf() && nb.is_leaf() {
            if visit(na.first, nb.first, d2) {
                return true;
            }
            continue;
        }
        open(ta, tb, ia, ib, &mut stack);
    }
    false
}

/// Pushes the children of the pair (ia, ib): of both when they are of a size (halves the
/// levels walked), else of the larger.
#[inline]
fn open(ta: &CapsuleTree, tb: &CapsuleTree, ia: u32, ib: u32, stack: &mut Stack<(u32, u32)>) {
    let (na, nb) = (&ta.nodes[ia as usize], &tb.nodes[ib as usize]);
    if both_open(na, nb) {
        let [l, r] = children(ta, ia);
        let [l2, r2] = children(tb, ib);
        stack.push((r, r2));
        stack.push((r, l2));
        stack.push((l, r2));
        stack.push((l, l2));
    } else if open_a(na, nb) {
        let [l, r] = children(ta, ia);
        stack.push((r, ib));
        stack.push((l, ib));
    } else {
        let [l, r] = children(tb, ib);
        stack.push((ia, r));
        stack.push((ia, l));
    }
}

/// [`find_near`] restricted to the segment pairs `pairs` (a superset of the pairs it
/// would visit, in its visiting order, e.g. what it found with a wider margin): the
/// same leaf tests, so the same visits in the same order, without walking the trees.
/// The dynamics keeps such lists per body pair while the bodies barely move.
pub(crate) fn find_near_among(
    ta: &CapsuleTree,
    tb: &CapsuleTree,
    rel: &Rel,
    margin: f64,
    pairs: &[(u32, u32)],
    mut visit: impl FnMut(u32, u32, f64) -> bool,
) -> bool {
    for &(i, j) in pairs {
        let na = &ta.nodes[ta.leaf[i as usize] as usize];
        let nb = &tb.nodes[tb.leaf[j as usize] as usize];
        if let Some(d2) = near_chords(na, nb, rel, margin) {
            if visit(i, j, d2) {
                return true;
            }
        }
    }
    false
}

/// Smallest centre-line distance between a and b (b mapped by `rel`): branch and bound,
/// nearer children first.
pub(crate) fn min_distance(ta: &CapsuleTree, tb: &CapsuleTree, rel: &Rel) -> f64 {
    let bound = |ia: u32, ib: u32| -> f64 {
        let na = &ta.nodes[ia as usize];
        let nb = &tb.nodes[ib as usize];
        segment_segment_d2(na.p, na.q, rel.apply(nb.p), rel.apply(nb.q)).sqrt() - na.r - nb.r
    };
    let mut best = f64::INFINITY;
    let mut stack = Stack::new((0u32, 0u32, bound(0, 0)));
    while let Some((ia, ib, lb)) = stack.pop() {
        if lb >= best {
            continue;
        }
        let na = &ta.nodes[ia as usize];
        let nb = &tb.nodes[ib as usize];
        if na.is_leaf() && nb.is_leaf() {
            // A leaf's capsule is its segment, so the bound is the distance.
            best = lb;
            if best <= 0.0 {
                return 0.0;
            }
            continue;
        }
        let pairs = if open_a(na, nb) {
            let [l, r] = children(ta, ia);
            [(l, ib), (r, ib)]
        } else {
            let [l, r] = children(tb, ib);
            [(ia, l), (ia, r)]
        };
        let (p0, p1) = (pairs[0], pairs[1]);
        let (b0, b1) = (bound(p0.0, p0.1), bound(p1.0, p1.1));
        // Push the farther first so the nearer is explored first and tightens `best`.
        let (near, far) = if b0 <= b1 {
            ((p0.0, p0.1, b0), (p1.0, p1.1, b1))
        } else {
            ((p1.0, p1.1, b1), (p0.0, p0.1, b0))
        };
        if far.2 < best {
            stack.push(far);
        }
        if near.2 < best {
            stack.push(near);
        }
    }
    best.max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arc(k: usize, open: f64) -> Vec<[[f64; 2]; 2]> {
        let v: Vec<[f64; 2]> = (0..=k)
            .map(|i| {
                let t = open / 2.0 + (std::f64::consts::TAU - open) * i as f64 / k as f64;
                [t.cos(), t.sin()]
            })
            .collect();
        v.windows(2).map(|w| [w[0], w[1]]).collect()
    }

    #[test]
    fn every_capsule_holds_its_segments() {
        let segs = arc(301, 1.0);
        let t = CapsuleTree::new(&segs);
        assert_eq!(t.len(), 2 * segs.len() - 1);
        for n in &t.nodes {
            for s in &segs[n.first as usize..(n.first + n.len) as usize] {
                for v in s {
                    assert!(point_segment_d2(*v, n.p, n.q).sqrt() <= n.r + 1e-15);
                }
            }
        }
    }

    /// A Lamé curve |x|^n + |y|^n = 1 sampled at `k` parametric steps over the polar
    /// opening `open` about +x (ψ = 0 closes it).
    fn lame(n: f64, k: usize, open: f64) -> Vec<[[f64; 2]; 2]> {
        let f = |c: f64| c.signum() * c.abs().powf(2.0 / n);
        let v: Vec<[f64; 2]> = (0..=k)
            .map(|i| {
                let t = open / 2.0 + (std::f64::consts::TAU - open) * i as f64 / k as f64;
                [f(t.cos()), f(t.sin())]
            })
            .collect();
        v.windows(2).map(|w| [w[0], w[1]]).collect()
    }

    /// Smallest centre-line distance between the segments `a` and `b` (b mapped by
    /// `rel`), by trying every pair: the reference the tree walks are checked against.
    fn brute_distance(a: &[[[f64; 2]; 2]], b: &[[[f64; 2]; 2]], rel: &Rel) -> f64 {
        a.iter()
            .flat_map(|sa| {
                b.iter().map(move |sb| {
                    segment_segment_d2(sa[0], sa[1], rel.apply(sb[0]), rel.apply(sb[1]))
                })
            })
            .fold(f64::INFINITY, f64::min)
            .sqrt()
    }

    #[test]
    fn every_arc_band_holds_its_run_both_ways() {
        for segs in [
            arc(301, 1.0),
            arc(200, 0.0),
            lame(0.5, 400, 0.0),
            lame(0.5, 300, 1.0),
            lame(8.0, 300, 1.0),
        ] {
            let t = CapsuleTree::new(&segs);
            let mut arcs = 0;
            for n in t.nodes.iter().filter(|n| n.arc.band.is_finite()) {
                let Arc {
                    c,
                    rad,
                    band,
                    w,
                    cos_half,
                } = n.arc;
                arcs += 1;
                let run = &segs[n.first as usize..(n.first + n.len) as usize];
                let a0 = w[1].atan2(w[0]);
                let half = if cos_half < -1.0 {
                    std::f64::consts::PI
                } else {
                    cos_half.acos()
                };
                // distance from x to the arc, by dense sampling of the arc
                let off = |x: [f64; 2]| {
                    (0..=2000)
                        .map(|j| {
                            let a = a0 - half + 2.0 * half * j as f64 / 2000.0;
                            (x[0] - c[0] - rad * a.cos()).hypot(x[1] - c[1] - rad * a.sin())
                        })
                        .fold(f64::INFINITY, f64::min)
                };
                for s in run {
                    for j in 0..=10 {
                        let f = j as f64 / 10.0;
                        let x = [
                            s[0][0] + f * (s[1][0] - s[0][0]),
                            s[0][1] + f * (s[1][1] - s[0][1]),
                        ];
                        let sampling = rad * half / 2000.0;
                        assert!(off(x) <= band + sampling, "run point off its arc");
                    }
                }
                // arc points in the sweep are within the band of the run
                for j in 0..=50 {
                    let a = a0 - half + 2.0 * half * j as f64 / 50.0;
                    let y = [c[0] + rad * a.cos(), c[1] + rad * a.sin()];
                    let d = run
                        .iter()
                        .map(|s| point_segment_d2(y, s[0], s[1]))
                        .fold(f64::INFINITY, f64::min)
                        .sqrt();
                    assert!(
                        d <= band + 1e-12,
                        "arc point {d} from its run, band {}",
                        band
                    );
                }
            }
            assert!(arcs > 0);
        }
    }

    #[test]
    fn tree_visits_match_brute_force_on_lame_curves() {
        let shapes = [
            lame(0.5, 300, 0.0),
            lame(0.5, 200, 1.0),
            lame(2.0, 200, 3.0),
            lame(8.0, 250, 0.0),
            arc(150, 0.0),
        ];
        for (ka, a) in shapes.iter().enumerate() {
            for b in &shapes[ka..] {
                let (ta, tb) = (CapsuleTree::new(a), CapsuleTree::new(b));
                for k in 0..150 {
                    let x = -2.4 + 4.8 * ((k * 37) % 150) as f64 / 150.0;
                    let y = -2.4 + 4.8 * ((k * 91) % 150) as f64 / 150.0;
                    let rel = Rel::new(&Pose::new(x, y, 0.7 * k as f64));
                    for margin in [0.02, 0.1, 0.25] {
                        let mut brute = Vec::new();
                        for (i, sa) in a.iter().enumerate() {
                            for (j, sb) in b.iter().enumerate() {
                                let d2 = segment_segment_d2(
                                    sa[0],
                                    sa[1],
                                    rel.apply(sb[0]),
                                    rel.apply(sb[1]),
                                );
                                if d2 < margin * margin {
                                    brute.push((i as u32, j as u32));
                                }
                            }
                        }
                        let mut seen = Vec::new();
                        find_near(&ta, &tb, &rel, margin, false, |i, j, _| {
                            seen.push((i, j));
                            false
                        });
                        seen.sort_unstable();
                        assert_eq!(seen, brute, "k={k} margin={margin}");
                        let hit = find_near(&ta, &tb, &rel, margin, true, |_, _, _| true);
                        assert_eq!(hit, !brute.is_empty(), "k={k} margin={margin}");
                    }
                }
            }
        }
    }

    /// The arcs' distance bounds, widened by both bands, must bracket the true distance
    /// of the two runs. The bounds take the run's end vertices for the arc's ends, which
    /// holds only while the circle passes through them: a trial that refit the centre
    /// (a narrower annulus) broke that, and this test failed at once (a lower bound of
    /// 0.92 − 0.10 for runs 0.82 apart), and of 50 000 near-contact n = 4 poses one
    /// overlapping by 0.001 was called apart.
    #[test]
    fn arc_bounds_bracket_the_distance_of_the_runs() {
        let shapes = [
            lame(0.5, 300, 1.0),
            lame(4.0, 300, 1.5),
            lame(8.0, 250, 3.0),
            arc(150, 1.0),
        ];
        let mut seed: u64 = 12345;
        let mut uniform = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut checked = 0;
        for a in &shapes {
            for b in &shapes {
                let (ta, tb) = (CapsuleTree::new(a), CapsuleTree::new(b));
                let arcs = |t: &CapsuleTree| -> Vec<usize> {
                    (0..t.nodes.len())
                        .filter(|&k| t.nodes[k].arc.band.is_finite())
                        .collect()
                };
                let (ka, kb) = (arcs(&ta), arcs(&tb));
                for _ in 0..400 {
                    let na = &ta.nodes[ka[(uniform() * ka.len() as f64) as usize]];
                    let nb = &tb.nodes[kb[(uniform() * kb.len() as f64) as usize]];
                    // place b's run near a's: its chord's middle at a's, plus up to 0.3
                    let angle = std::f64::consts::TAU * uniform();
                    let turned = Rel::new(&Pose::new(0.0, 0.0, angle)).apply(nb.mid);
                    let rel = Rel::new(&Pose::new(
                        na.mid[0] - turned[0] + 0.6 * uniform() - 0.3,
                        na.mid[1] - turned[1] + 0.6 * uniform() - 0.3,
                        angle,
                    ));
                    fn run<'t>(t: &'t [[[f64; 2]; 2]], n: &Node) -> &'t [[[f64; 2]; 2]] {
                        &t[n.first as usize..(n.first + n.len) as usize]
                    }
                    let truth = brute_distance(run(a, na), run(b, nb), &rel);
                    let (pa, pb) = placed_arcs(na, nb, &rel);
                    let dv = [pb.arc.c[0] - pa.arc.c[0], pb.arc.c[1] - pa.arc.c[1]];
                    let (lo, hi) = arc_bounds(&pa, &pb, dv, dv[0].hypot(dv[1]));
                    let bands = na.arc.band + nb.arc.band;
                    assert!(lo - bands <= truth + 1e-9, "lower {lo} - {bands} > {truth}");
                    assert!(hi + bands >= truth - 1e-9, "upper {hi} + {bands} < {truth}");
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 16 * 400);
    }

    /// Rings and half rings about one centre (identical poses, nested rings): the arcs'
    /// concentric branch, where the line of centres is undefined.
    #[test]
    fn concentric_arcs_match_brute_force() {
        let scaled = |segs: Vec<[[f64; 2]; 2]>, k: f64| -> Vec<[[f64; 2]; 2]> {
            segs.iter()
                .map(|s| [[k * s[0][0], k * s[0][1]], [k * s[1][0], k * s[1][1]]])
                .collect()
        };
        let shapes = [
            arc(200, 0.0),
            arc(150, std::f64::consts::PI),
            scaled(arc(200, 0.0), 1.1),
        ];
        for a in &shapes {
            for b in &shapes {
                let (ta, tb) = (CapsuleTree::new(a), CapsuleTree::new(b));
                for angle in [0.0, 1e-12, 0.5, std::f64::consts::PI] {
                    let rel = Rel::new(&Pose::new(0.0, 0.0, angle));
                    let brute = brute_distance(a, b, &rel);
                    for margin in [0.05, 0.099, 0.101, 0.2] {
                        let hit = find_near(&ta, &tb, &rel, margin, true, |_, _, _| true);
                        assert_eq!(
                            hit,
                            brute < margin,
                            "angle={angle} margin={margin} d={brute}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn segment_distance_cases() {
        // crossing
        assert_eq!(
            segment_segment_d2([0., 0.], [2., 2.], [0., 2.], [2., 0.]),
            0.0
        );
        // parallel, 1 apart
        assert_eq!(
            segment_segment_d2([0., 0.], [1., 0.], [0., 1.], [1., 1.]),
            1.0
        );
        // T: endpoint touching the middle
        assert_eq!(
            segment_segment_d2([0., 0.], [2., 0.], [1., 0.], [1., 1.]),
            0.0
        );
        // collinear apart by 1
        assert_eq!(
            segment_segment_d2([0., 0.], [1., 0.], [2., 0.], [3., 0.]),
            1.0
        );
        // degenerate segments (points) 3-4-5
        assert_eq!(
            segment_segment_d2([0., 0.], [0., 0.], [3., 4.], [3., 4.]),
            25.0
        );
    }

    #[test]
    fn tree_queries_match_brute_force() {
        let a = arc(97, 2.0);
        let b = arc(61, 0.5);
        let (ta, tb) = (CapsuleTree::new(&a), CapsuleTree::new(&b));
        for k in 0..200 {
            let x = -2.5 + 5.0 * ((k * 37) % 200) as f64 / 200.0;
            let y = -2.5 + 5.0 * ((k * 91) % 200) as f64 / 200.0;
            let rel = Rel::new(&Pose::new(x, y, 0.1 * k as f64));
            let brute = brute_distance(&a, &b, &rel);
            assert!((min_distance(&ta, &tb, &rel) - brute).abs() < 1e-12);
            for margin in [0.05, 0.3] {
                let hit = find_near(&ta, &tb, &rel, margin, true, |_, _, _| true);
                assert_eq!(hit, brute < margin, "k={k} margin={margin} brute={brute}");
            }
        }
    }
}
