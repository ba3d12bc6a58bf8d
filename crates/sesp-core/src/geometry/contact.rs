//! Contacts between two placed shapes: every place where they touch.
//!
//! A concave pair can touch at several places (a semicircle resting in another at both
//! tips). All segment pairs closer than the sum of half-widths are found; pairs that are
//! neighbours along both centre lines form a group, which reports its deepest pair, and
//! also each further depth peak that stands out from the dips between (a nested pair's
//! overlapping crescent is one group with a touch at each tip). When the two centre
//! lines cross, the closest-point normal is undefined; the contact then takes the
//! minimum translation that un-crosses the two segments.
//!
//! The polyline only finds contacts. For SeSPs each contact is then placed on the exact
//! curve ([`super::curve`]): the polyline search runs with the margin widened by the
//! chord errors, and each seed pair starts a Newton iteration for the local minimum of
//! the curves' distance (a further peak counts only where that search ends on a
//! stationary point). Depth and normal are then smooth functions of
//! the poses (no V-grooves at the polyline's kinks), whatever the sampling tolerance.

use super::capsules::{find_near, find_near_among};
use super::curve::{closest_search, closest_stationary, Closest, Side};
use super::overlap::{check_pair, pair_frame, segment_pair};
use super::pose::{PeriodicBox, Pose};
use super::shape::Shape;
use crate::error::Result;

/// One contact between bodies a and b, in the lab frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Midpoint of the overlap region, next to a's origin (not wrapped into the box).
    pub point: [f64; 2],
    /// Unit normal pointing from a towards b: pushing b along it separates the pair.
    pub normal: [f64; 2],
    /// Overlap depth (> 0): how far b must move along `normal` to just touch.
    pub depth: f64,
    /// Segment of a's centre line at this contact.
    pub segment_a: usize,
    /// Segment of b's centre line at this contact.
    pub segment_b: usize,
}

/// (depth, point, normal) of one segment pair, in a's frame.
type Hit = (f64, [f64; 2], [f64; 2]);

/// Segments either side of a contact's seed pair that its exact search spans first.
const NEAR: i64 = 3;
/// ... and on a second try, when the first search stopped on its window's cut.
const WIDE: i64 = 48;

/// The exact centre line within `reach` segments of segment `i` of `s` as a
/// closest-point side, placed by `iso` (None for multi-segment user polylines, whose
/// kinks are real corners).
fn side<'a>(
    s: &'a Shape,
    i: usize,
    iso: Option<&parry2d_f64::math::Isometry<f64>>,
    reach: i64,
) -> Option<Side<'a>> {
    let place = |p: [f64; 2]| match iso {
        Some(m) => {
            let q = m * parry2d_f64::math::Point::new(p[0], p[1]);
            [q.x, q.y]
        }
        None => p,
    };
    if let Some(chart) = s.chart() {
        let (rot, shift) = match iso {
            Some(m) => (
                [m.rotation.cos_angle(), m.rotation.sin_angle()],
                [m.translation.x, m.translation.y],
            ),
            None => ([1.0, 0.0], [0.0, 0.0]),
        };
        return Some(Side::Curve {
            chart,
            rot,
            shift,
            window: chart.window(i, reach),
        });
    }
    match s.segments() {
        [[p0, p1]] => Some(Side::Segment(place(*p0), place(*p1))),
        _ => None,
    }
}

/// Fraction along segment `i` of `s` (in a's frame via `iso`) of the point `q`.
fn fraction(
    s: &Shape,
    i: usize,
    iso: Option<&parry2d_f64::math::Isometry<f64>>,
    q: [f64; 2],
) -> f64 {
    let [p0, p1] = s.segments()[i];
    let (p0, p1) = match iso {
        Some(m) => {
            let (x, y) = (
                m * parry2d_f64::math::Point::new(p0[0], p0[1]),
                m * parry2d_f64::math::Point::new(p1[0], p1[1]),
            );
            ([x.x, x.y], [y.x, y.y])
        }
        None => (p0, p1),
    };
    let d = [p1[0] - p0[0], p1[1] - p0[1]];
    let l2 = d[0] * d[0] + d[1] * d[1];
    if l2 == 0.0 {
        return 0.0;
    }
    (((q[0] - p0[0]) * d[0] + (q[1] - p0[1]) * d[1]) / l2).clamp(0.0, 1.0)
}

/// Closest points of the exact centre lines within `reach` segments of the polyline pair
/// (i, j) whose closest points are qa, qb (a's frame); [`Closest::Failed`] where the
/// shapes are exact polylines. `strict`: [`closest_stationary`] (a candidate seed).
fn on_curves(
    a: &Shape,
    b: &Shape,
    iso: &parry2d_f64::math::Isometry<f64>,
    (i, j): (usize, usize),
    (qa, qb): ([f64; 2], [f64; 2]),
    reach: i64,
    strict: bool,
) -> Closest {
    let (Some(sa), Some(sb)) = (side(a, i, None, reach), side(b, j, Some(iso), reach)) else {
        return Closest::Failed;
    };
    let start =
        |s: &Shape, side: &Side, k: usize, iso: Option<&parry2d_f64::math::Isometry<f64>>, q| {
            let u = fraction(s, k, iso, q);
            match (side, s.chart()) {
                (Side::Curve { .. }, Some(c)) => c.segment_param(k, u),
                _ => u,
            }
        };
    let s0 = start(a, &sa, i, None, qa);
    let t0 = start(b, &sb, j, Some(iso), qb);
    if strict {
        closest_stationary(&sa, &sb, s0, t0)
    } else {
        closest_search(&sa, &sb, s0, t0)
    }
}

/// Whether the two thick shapes come within `gap` of each other (overlapping pairs
/// included), allowing for the chord errors as [`contacts`] does: a pair for which this
/// is false has no contacts until the bodies' points have moved by `gap` in all
/// ([`near_segments`] found none; the dynamics keeps its pair list by those).
pub fn within(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
    gap: f64,
) -> Result<bool> {
    Ok(near_segments(a, pa, b, pb, pbox, gap)?.is_some())
}

/// A segment pair of two placed shapes and its centre-line distance at that placement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearPair {
    /// Segment of a.
    pub i: u32,
    /// Segment of b.
    pub j: u32,
    /// Distance between the two centre-line segments (between the centres for disks).
    pub distance: f64,
}

/// The segment pairs of the two shapes that can touch before their points have moved
/// by `gap` in all, in the order [`contacts`] visits them, or None when the shapes are
/// not within `gap` ([`within`]). [`contacts_among`] with this list finds the same
/// contacts as [`contacts`] while the bound holds, and a pair whose distance less the
/// bodies' moves is beyond [`contact_reach`] can be left out of it: the dynamics keeps
/// one list per listed pair and so skips the hierarchy walk at every step.
pub fn near_segments(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
    gap: f64,
) -> Result<Option<Vec<NearPair>>> {
    let slack = a.chord_error() + b.chord_error();
    let Some(f) = pair_frame(a, pa, b, pb, pbox, slack + gap)? else {
        return Ok(None);
    };
    let disk = |s: &Shape| s.vertices() == [[0.0, 0.0]];
    if disk(a) && disk(b) {
        let (x, y) = (f.iso.translation.x, f.iso.translation.y);
        let distance = x.hypot(y);
        return Ok((distance < f.margin + gap).then(|| {
            vec![NearPair {
                i: 0,
                j: 0,
                distance,
            }]
        }));
    }
    let mut out = Vec::new();
    find_near(
        a.capsules(),
        b.capsules(),
        &f.rel,
        f.margin + slack + gap,
        false,
        |i, j, d2| {
            out.push(NearPair {
                i,
                j,
                distance: d2.sqrt(),
            });
            false
        },
    );
    Ok((!out.is_empty()).then_some(out))
}

/// The centre-line distance below which a segment pair of a and b takes part in their
/// contacts: the sum of half-widths widened by the chord errors.
pub fn contact_reach(a: &Shape, b: &Shape) -> f64 {
    a.radius() + b.radius() + a.chord_error() + b.chord_error()
}

/// Every contact between the two thick shapes (empty when they do not overlap).
pub fn contacts(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
) -> Result<Vec<Contact>> {
    contacts_by(a, pa, b, pb, pbox, None)
}

/// [`contacts`] searching only the segment pairs `near` ([`near_segments`] of an
/// earlier placement, still valid while the bodies' points have moved less than its
/// gap in all): the same contacts, bit for bit, without the hierarchy walk.
pub fn contacts_among(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
    near: &[(u32, u32)],
) -> Result<Vec<Contact>> {
    contacts_by(a, pa, b, pb, pbox, Some(near))
}

/// [`contacts`] over the segment pairs the hierarchy finds (`near` None) or a list.
fn contacts_by(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
    near: Option<&[(u32, u32)]>,
) -> Result<Vec<Contact>> {
    let disk = |s: &Shape| s.vertices() == [[0.0, 0.0]];
    if disk(a) && disk(b) {
        // Two disks touch once, along the line of centres (coincident centres fall
        // through to the general path, which picks a normal). No frame is needed.
        check_pair(a, pa, b, pb, pbox)?;
        let mut d = [pb.x - pa.x, pb.y - pa.y];
        if let Some(bx) = pbox {
            d = bx.wrap(d);
        }
        let r = d[0].hypot(d[1]);
        let m = a.radius() + b.radius();
        if r > 0.0 {
            if r >= m {
                return Ok(Vec::new());
            }
            let (normal, depth) = ([d[0] / r, d[1] / r], m - r);
            let at = a.radius() - 0.5 * depth;
            return Ok(vec![Contact {
                point: [pa.x + normal[0] * at, pa.y + normal[1] * at],
                normal,
                depth,
                segment_a: 0,
                segment_b: 0,
            }]);
        }
    }
    // The true curves may be closer than the polylines by the chord errors.
    let slack = a.chord_error() + b.chord_error();
    let Some(f) = pair_frame(a, pa, b, pb, pbox, slack)? else {
        return Ok(Vec::new());
    };
    // A relaxation asks for every listed pair at every step: the working lists are
    // kept per thread instead of allocated per call (no call nests another).
    SCRATCH.with(|cell| Ok(place(a, pa, b, &f, near, &mut cell.borrow_mut())))
}

/// Working lists of [`contacts_by`], kept per thread across calls.
#[derive(Default)]
struct Scratch {
    /// Closest partner of each segment (distance², index; `u32::MAX` for none) and the
    /// segments that have one: only those are read and reset, so a call costs its hits,
    /// not the shapes' segment counts.
    best_j: Vec<(f64, u32)>,
    best_i: Vec<(f64, u32)>,
    touched_a: Vec<u32>,
    touched_b: Vec<u32>,
    closest: Vec<(u32, u32)>,
    hits: Vec<((u32, u32), Hit)>,
    ends: Vec<([f64; 2], [f64; 2])>,
    parent: Vec<usize>,
    first: Vec<usize>,
    best: Vec<usize>,
    extra: Vec<usize>,
    order: Vec<usize>,
    peaks: Vec<Peak>,
    seeds: Vec<(usize, bool)>,
    /// Exact closest points placed so far, and whether each came from a wide search.
    placed: Vec<([f64; 2], [f64; 2], bool)>,
}

/// The root of `x`'s group in the union-find forest `p` (halving the path on the way).
fn root(p: &mut [usize], mut x: usize) -> usize {
    while p[x] != x {
        p[x] = p[p[x]];
        x = p[x];
    }
    x
}

/// A group's walk along its depths in [`walk`]: the deepest hit since the last dip
/// (`hi`; `usize::MAX` before the group's first hit), the shallowest since the last
/// peak, which of the two it looks for, and whether it has fallen by a swing yet.
#[derive(Clone, Copy)]
struct Peak {
    hi: usize,
    hi_depth: f64,
    lo_depth: f64,
    rising: bool,
    fell: bool,
}

/// Appends to `out` the hits of `order` that are depth peaks of their group (root in
/// `parent`) rising and falling by more than `swing` on each side that has hits
/// (a zigzag filter, one pass; a group's ends count as its edges). A group whose depths
/// never fall by `swing` has one peak, its deepest hit, the main seed: none is added.
fn walk(
    order: &[usize],
    hits: &[((u32, u32), Hit)],
    parent: &mut [usize],
    peaks: &mut Vec<Peak>,
    swing: f64,
    out: &mut Vec<usize>,
) {
    peaks.clear();
    peaks.resize(
        hits.len(),
        Peak {
            hi: usize::MAX,
            hi_depth: 0.0,
            lo_depth: 0.0,
            rising: true,
            fell: false,
        },
    );
    for &n in order {
        let d = hits[n].1 .0;
        let pk = &mut peaks[root(parent, n)];
        if pk.hi == usize::MAX {
            (pk.hi, pk.hi_depth, pk.lo_depth) = (n, d, d);
        } else if pk.rising {
            if d > pk.hi_depth {
                (pk.hi, pk.hi_depth) = (n, d);
            } else if d < pk.hi_depth - swing {
                out.push(pk.hi);
                (pk.rising, pk.fell, pk.lo_depth) = (false, true, d);
            }
        } else if d < pk.lo_depth {
            pk.lo_depth = d;
        } else if d > pk.lo_depth + swing {
            (pk.rising, pk.hi, pk.hi_depth) = (true, n, d);
        }
    }
    out.extend(
        peaks
            .iter()
            .filter(|p| p.hi != usize::MAX && p.rising && p.fell)
            .map(|p| p.hi),
    );
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::new(Scratch::default());
}

/// The contacts of a and b in the frame `f` ([`contacts_by`] past the frame).
fn place(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    f: &super::overlap::PairFrame,
    near: Option<&[(u32, u32)]>,
    w: &mut Scratch,
) -> Vec<Contact> {
    let slack = a.chord_error() + b.chord_error();
    let m = f.margin;
    let reach = m + slack;
    // Only the closest partner of each segment (in both directions) can be a contact's
    // deepest pair: a long nested pair has ~10⁴ segment pairs within the margin but
    // only ~10³ such closest pairs, and neighbouring ones merge into one contact below.
    let (na_seg, nb_seg) = (a.segments().len(), b.segments().len());
    const NONE: (f64, u32) = (f64::INFINITY, u32::MAX);
    for &i in &w.touched_a {
        w.best_j[i as usize] = NONE;
    }
    for &j in &w.touched_b {
        w.best_i[j as usize] = NONE;
    }
    w.touched_a.clear();
    w.touched_b.clear();
    if w.best_j.len() < na_seg {
        w.best_j.resize(na_seg, NONE);
    }
    if w.best_i.len() < nb_seg {
        w.best_i.resize(nb_seg, NONE);
    }
    let (best_j, best_i) = (&mut w.best_j, &mut w.best_i);
    let (touched_a, touched_b) = (&mut w.touched_a, &mut w.touched_b);
    let mut keep = |i: u32, j: u32, d2: f64| {
        let bj = &mut best_j[i as usize];
        if bj.1 == u32::MAX {
            touched_a.push(i);
        }
        if d2 < bj.0 {
            *bj = (d2, j);
        }
        let bi = &mut best_i[j as usize];
        if bi.1 == u32::MAX {
            touched_b.push(j);
        }
        if d2 < bi.0 {
            *bi = (d2, i);
        }
        false
    };
    let touching = match near {
        // Most pairs inside the bounding circles do not touch; the early-exit overlap
        // search is far cheaper than collecting closest partners.
        None => {
            let any = find_near(
                a.capsules(),
                b.capsules(),
                &f.rel,
                reach,
                true,
                |_, _, _| true,
            );
            if any {
                find_near(a.capsules(), b.capsules(), &f.rel, reach, false, &mut keep);
            }
            any
        }
        // A short list: one pass that collects, and finds nothing when nothing touches.
        Some(list) => {
            find_near_among(a.capsules(), b.capsules(), &f.rel, reach, list, &mut keep);
            !touched_a.is_empty()
        }
    };
    if !touching {
        return Vec::new();
    }
    // Below this centre-line distance the closest-point direction is rounding noise.
    let crossing = 1e-12 * (1.0 + a.bounding_radius() + b.bounding_radius());
    w.closest.clear();
    let (best_j, best_i) = (&w.best_j, &w.best_i);
    w.closest
        .extend(w.touched_a.iter().map(|&i| (i, best_j[i as usize].1)));
    w.closest
        .extend(w.touched_b.iter().map(|&j| (best_i[j as usize].1, j)));
    w.closest.sort_unstable();
    w.closest.dedup();
    // ((i, j), (depth, point, normal) in a's frame), in the (sorted) order of `closest`,
    // with the closest polyline points of each (a's frame), the exact search's seeds
    w.hits.clear();
    w.ends.clear();
    for &(i, j) in &w.closest {
        let (qa, qb, seg_a) = segment_pair(a, b, &f.iso, i, j);
        let (dx, dy) = (qb[0] - qa[0], qb[1] - qa[1]);
        let d = super::norm(dx, dy);
        if d >= reach {
            continue;
        }
        let (normal, depth) = if d > crossing {
            ([dx / d, dy / d], m - d)
        } else {
            let (n, extra) = uncross(b, &f.iso, seg_a, j);
            (n, m + extra)
        };
        let ra = a.radius();
        let p = [
            qa[0] + normal[0] * (ra - 0.5 * depth),
            qa[1] + normal[1] * (ra - 0.5 * depth),
        ];
        w.hits.push(((i, j), (depth, p, normal)));
        w.ends.push((qa, qb));
    }
    // Group hits that are neighbours along both centre lines (union-find), over keys
    // sorted by (i, j) and indexed by i (no hash maps).
    let hits = &w.hits;
    let parent = &mut w.parent;
    parent.clear();
    parent.extend(0..hits.len());
    let (na, nb) = (na_seg as i64, nb_seg as i64);
    let step = |s: u32, ds: i64, n: i64, closed: bool| -> Option<u32> {
        let t = s as i64 + ds;
        if closed {
            Some(t.rem_euclid(n) as u32)
        } else if (0..n).contains(&t) {
            Some(t as u32)
        } else {
            None
        }
    };
    // segments s and s2 of a line of n segments lie within two of each other
    let within_two = |s: u32, s2: u32, n: i64, closed: bool| -> bool {
        let d = (s2 as i64 - s as i64).abs();
        d <= 2 || (closed && n - d <= 2)
    };
    let near_j = |j: u32, j2: u32| within_two(j, j2, nb, b.is_closed());
    let join = |parent: &mut [usize], n: usize, n2: usize| {
        let (r1, r2) = (root(parent, n), root(parent, n2));
        if r1 != r2 {
            parent[r1.max(r2)] = r1.min(r2);
        }
    };
    // A root is its group's smallest index whatever the order of the joins, so both
    // ways below give the same groups.
    if hits.len() <= 16 {
        // the common case, a few hits: every pair, no index over a's segments
        for (n, &((i, j), _)) in hits.iter().enumerate() {
            for (n2, &((i2, j2), _)) in hits.iter().enumerate().skip(n + 1) {
                if within_two(i, i2, na, a.is_closed()) && near_j(j, j2) {
                    join(parent, n, n2);
                }
            }
        }
    } else {
        // Keys are sorted by i: `first[i]..first[i + 1]` are the hits of a's segment i
        // (a few each), so the neighbours of a hit are found by scanning five short runs
        // instead of 25 binary searches over all hits.
        let first = &mut w.first;
        first.clear();
        first.resize(na_seg + 1, 0);
        for &((i, _), _) in hits {
            first[i as usize + 1] += 1;
        }
        for k in 0..na_seg {
            first[k + 1] += first[k];
        }
        for (n, &((i, j), _)) in hits.iter().enumerate() {
            // closest partners of neighbouring segments can skip one index
            for di in -2..=2 {
                let Some(i2) = step(i, di, na, a.is_closed()) else {
                    continue;
                };
                let run = first[i2 as usize]..first[i2 as usize + 1];
                for (n2, &((_, j2), _)) in hits[run.clone()].iter().enumerate() {
                    let n2 = run.start + n2;
                    if n2 != n && near_j(j, j2) {
                        join(parent, n, n2);
                    }
                }
            }
        }
    }
    // deepest hit of each group, groups in order of their deepest hit
    let best = &mut w.best;
    best.clear();
    best.resize(hits.len(), usize::MAX);
    for n in 0..hits.len() {
        let r = root(parent, n);
        if best[r] == usize::MAX || hits[n].1 .0 > hits[best[r]].1 .0 {
            best[r] = n;
        }
    }
    best.retain(|&n| n != usize::MAX);
    best.sort_unstable();
    // A group can hold more than one touch: the whole crescent of a nested pair
    // overlaps, one group, but the depth rises to both tips and each tip is a minimum of
    // the exact distance, a contact of its own. Further seeds are the depth peaks that
    // stand out from the dips around them, along either centre line (the hits that are
    // a segment's closest partner, in the order of that segment). The polyline's depths
    // are off by up to the chord errors, so an apparent dip of more than twice them is
    // a real one; the floor keeps rounding on flat stretches from making peaks.
    let extra = &mut w.extra;
    extra.clear();
    let swing = 2.0 * slack + 1e-3 * m;
    // No group can fall by a swing when all depths lie within one: the walks would
    // add nothing (the common case at rest, where depths are far below the swing).
    let (lo, hi) = hits
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), h| {
            (lo.min(h.1 .0), hi.max(h.1 .0))
        });
    if hits.len() >= 3 && hi - lo > swing {
        let peaks = &mut w.peaks;
        let order = &mut w.order;
        order.clear();
        order
            .extend((0..hits.len()).filter(|&n| w.best_j[hits[n].0 .0 as usize].1 == hits[n].0 .1));
        walk(order, hits, parent, peaks, swing, extra);
        order.clear();
        order
            .extend((0..hits.len()).filter(|&n| w.best_i[hits[n].0 .1 as usize].1 == hits[n].0 .0));
        order.sort_by_key(|&n| (hits[n].0 .1, hits[n].0 .0));
        walk(order, hits, parent, peaks, swing, extra);
        extra.sort_unstable();
        extra.dedup();
        extra.retain(|n| best.binary_search(n).is_err());
    }
    let seeds = &mut w.seeds;
    seeds.clear();
    seeds.extend(best.iter().map(|&n| (n, true)));
    seeds.extend(extra.iter().map(|&n| (n, false)));
    seeds.sort_unstable();
    let (s, c) = pa.angle.sin_cos();
    let rot = |v: [f64; 2]| [c * v[0] - s * v[1], s * v[0] + c * v[1]];
    let exact = a.chart().is_some() || b.chart().is_some();
    let placed = &mut w.placed;
    placed.clear();
    let mut out = Vec::with_capacity(best.len());
    for &(n, main) in seeds.iter() {
        let (i, j) = hits[n].0;
        let (mut depth, mut p, mut normal) = hits[n].1;
        let crossed = depth >= m;
        if !main && exact && crossed {
            continue; // crossing centre lines: the group's deepest pair speaks for it
        }
        if exact && !crossed {
            let ij = (i as usize, j as usize);
            let mut wide = false;
            let mut got = on_curves(a, b, &f.iso, ij, w.ends[n], NEAR, !main);
            if got == Closest::AtCut {
                // No minimum within NEAR segments: along a near-conforming stretch of
                // unevenly sampled curves (n = 4 flanks, say) the closest partners jump
                // past the neighbour window, the stretch's group splits, and a part's
                // seed lies on the slope down to another part's minimum. A wider
                // window finds that minimum (then it is the same contact, to within
                // the flat valley's imprecision of its position) or a minimum of its
                // own; the polyline's pair stands in only where neither exists. (Not
                // where the search failed outright: at a kink, n = 1 corners and
                // n < 1 cusps, no window helps, and a wide one only costs.)
                got = on_curves(a, b, &f.iso, ij, w.ends[n], WIDE, !main);
                wide = true;
            }
            if !main && !matches!(got, Closest::Found(..)) {
                // a further peak counts only where the exact distance has a minimum
                continue;
            }
            if let Closest::Found(qa, qb) = got {
                // two groups can settle on one local minimum
                let same = |u: [f64; 2], v: [f64; 2], tol: f64| {
                    super::norm(u[0] - v[0], u[1] - v[1]) < tol
                };
                let seen = placed.iter().any(|&(x, y, w2)| {
                    let tol = if wide || w2 { 1e-6 } else { 1e-9 };
                    same(x, qa, tol) && same(y, qb, tol)
                });
                if seen {
                    continue;
                }
                placed.push((qa, qb, wide));
                let (dx, dy) = (qb[0] - qa[0], qb[1] - qa[1]);
                let d = super::norm(dx, dy);
                if d > crossing {
                    normal = [dx / d, dy / d];
                    depth = m - d;
                    let ra = a.radius();
                    p = [
                        qa[0] + normal[0] * (ra - 0.5 * depth),
                        qa[1] + normal[1] * (ra - 0.5 * depth),
                    ];
                }
            }
        }
        if depth <= 0.0 {
            continue; // only within the chord errors' slack, not touching
        }
        let pl = rot(p);
        out.push(Contact {
            point: [pa.x + pl[0], pa.y + pl[1]],
            normal: rot(normal),
            depth,
            segment_a: i as usize,
            segment_b: j as usize,
        });
    }
    out
}

/// For crossing centre-line segments: the shortest translation of b's segment that
/// un-crosses it from a's (along a normal of either segment), as (unit direction from a
/// to b, length).
fn uncross(
    b: &Shape,
    iso: &parry2d_f64::math::Isometry<f64>,
    seg_a: [f64; 4],
    j: u32,
) -> ([f64; 2], f64) {
    let [b0, b1] = b.segments()[j as usize];
    let p0 = iso * parry2d_f64::math::Point::new(b0[0], b0[1]);
    let p1 = iso * parry2d_f64::math::Point::new(b1[0], b1[1]);
    let (ax, ay, adx, ady) = (seg_a[0], seg_a[1], seg_a[2], seg_a[3]);
    let (bx, by, bdx, bdy) = (p0.x, p0.y, p1.x - p0.x, p1.y - p0.y);
    let mut best = ([0.0, 1.0], f64::INFINITY);
    // Along a's normal: move b until both its ends are on one side of a's line.
    let la = adx.hypot(ady);
    if la > 0.0 {
        let n = [-ady / la, adx / la];
        let s0 = (bx - ax) * n[0] + (by - ay) * n[1];
        let s1 = (p1.x - ax) * n[0] + (p1.y - ay) * n[1];
        // push b along +n by -min(s) or along -n by max(s)
        let up = -s0.min(s1);
        let down = s0.max(s1);
        if up.max(0.0) < best.1 {
            best = (n, up.max(0.0));
        }
        if down.max(0.0) < best.1 {
            best = ([-n[0], -n[1]], down.max(0.0));
        }
    }
    // Along b's normal: move b until a's ends are on one side of b's line.
    let lb = bdx.hypot(bdy);
    if lb > 0.0 {
        let n = [-bdy / lb, bdx / lb];
        let s0 = (ax - bx) * n[0] + (ay - by) * n[1];
        let s1 = (ax + adx - bx) * n[0] + (ay + ady - by) * n[1];
        // a's ends at signed s relative to b's line; moving b by +n·t shifts them by -t.
        let up = s0.max(s1); // move b along -n? a's points need to be all below: s - t <= 0
        let down = -s0.min(s1);
        if up.max(0.0) < best.1 {
            best = ([-n[0], -n[1]], up.max(0.0));
        }
        if down.max(0.0) < best.1 {
            best = (n, down.max(0.0));
        }
    }
    if !best.1.is_finite() {
        // both degenerate (coincident points): push along +x of a's frame.
        return ([1.0, 0.0], 0.0);
    }
    best
}
