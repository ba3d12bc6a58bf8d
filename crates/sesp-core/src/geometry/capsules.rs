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
    nodes.push(Node {
        p,
        q,
        r,
        mid,
        reach: half + r + 1e-12 * (1.0 + scale),
        first: lo as u32,
        len: (hi - lo) as u32,
        right: 0,
    });
    if hi - lo > 1 {
        let m = lo + (hi - lo) / 2;
        build(segs, lo, m, nodes);
        let right = build(segs, m, hi, nodes);
        nodes[k].right = right;
    }
    k as u32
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

/// The squared distance of the chords of nodes `na` and `nb` (b's mapped by `rel`) when
/// their capsules may come within `margin` of each other (first the cheap test of the
/// disks around them, then the chords against `margin` + both radii), else None.
#[inline]
fn near_chords(na: &Node, nb: &Node, rel: &Rel, margin: f64) -> Option<f64> {
    let bm = rel.apply(nb.mid);
    let reach = margin + na.reach + nb.reach;
    let (dx, dy) = (bm[0] - na.mid[0], bm[1] - na.mid[1]);
    if dx * dx + dy * dy >= reach * reach {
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
        // Open both when they are of a size (halves the levels walked), else the larger.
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
    false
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
            let mut brute = f64::INFINITY;
            for sa in &a {
                for sb in &b {
                    let d = segment_segment_d2(sa[0], sa[1], rel.apply(sb[0]), rel.apply(sb[1]));
                    brute = brute.min(d);
                }
            }
            let brute = brute.sqrt();
            assert!((min_distance(&ta, &tb, &rel) - brute).abs() < 1e-12);
            for margin in [0.05, 0.3] {
                let hit = find_near(&ta, &tb, &rel, margin, true, |_, _, _| true);
                assert_eq!(hit, brute < margin, "k={k} margin={margin} brute={brute}");
            }
        }
    }
}
