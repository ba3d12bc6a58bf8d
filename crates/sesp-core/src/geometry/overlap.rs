//! Overlap and distance between two placed shapes (the narrow phase).
//!
//! Body b is moved into a's frame; a bounding-circle test rejects far pairs at once;
//! otherwise the two centre lines' capsule hierarchies ([`super::capsules`]) are
//! traversed together down to segment pairs. Two thick shapes overlap iff their centre
//! lines come closer than the sum of the half-widths.

use super::capsules::{find_near, min_distance, Rel};
use super::pose::{relative, rotated_into, separation, PeriodicBox, Pose};
use super::shape::Shape;
use crate::error::Result;
use parry2d_f64::math::{Isometry, Point, Translation};
use parry2d_f64::na::UnitComplex;
use parry2d_f64::query::details::closest_points_segment_segment_with_locations_nD;
use rayon::prelude::*;

/// A relative placement of b in a's frame, ready for queries.
pub(crate) struct PairFrame {
    pub iso: Isometry<f64>,
    pub rel: Rel,
    pub margin: f64,
}

/// Errors unless both poses are finite and the box (if any) holds the pair.
pub(crate) fn check_pair(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
) -> Result<()> {
    pa.check("pose_a")?;
    pb.check("pose_b")?;
    match pbox {
        Some(bx) => bx.check_pair(a, b),
        None => Ok(()),
    }
}

/// Validates the inputs and returns b's frame in a's frame, or `None` when the
/// bounding circles are apart by at least `extra`.
pub(crate) fn pair_frame(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
    extra: f64,
) -> Result<Option<PairFrame>> {
    check_pair(a, pa, b, pb, pbox)?;
    Ok(frame(a, pa, b, pb, pbox, extra))
}

/// [`pair_frame`] for inputs already checked.
fn frame(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
    extra: f64,
) -> Option<PairFrame> {
    let rel = relative(pa, pb, pbox);
    let reach = a.bounding_radius() + b.bounding_radius() + extra;
    if rel.x * rel.x + rel.y * rel.y >= reach * reach {
        return None;
    }
    // one sin_cos for both maps (the bits Isometry::new would compute)
    let map = Rel::new(&rel);
    let (c, s) = map.cos_sin();
    Some(PairFrame {
        iso: Isometry::from_parts(
            Translation::new(rel.x, rel.y),
            UnitComplex::from_cos_sin_unchecked(c, s),
        ),
        rel: map,
        margin: a.radius() + b.radius(),
    })
}

/// Closest points of segment `i` of a and segment `j` of b (b's points mapped into a's
/// frame), with their parameters along each segment.
#[inline]
pub(crate) fn segment_pair(
    a: &Shape,
    b: &Shape,
    iso: &Isometry<f64>,
    i: u32,
    j: u32,
) -> ([f64; 2], [f64; 2], [f64; 4]) {
    let [a0, a1] = a.segments()[i as usize];
    let [b0, b1] = b.segments()[j as usize];
    let pa0 = Point::new(a0[0], a0[1]);
    let pa1 = Point::new(a1[0], a1[1]);
    let pb0 = iso * Point::new(b0[0], b0[1]);
    let pb1 = iso * Point::new(b1[0], b1[1]);
    let (la, lb) = closest_points_segment_segment_with_locations_nD((&pa0, &pa1), (&pb0, &pb1));
    let [ua0, ua1] = la.barycentric_coordinates();
    let [ub0, ub1] = lb.barycentric_coordinates();
    let qa = pa0 * ua0 + pa1.coords * ua1;
    let qb = pb0 * ub0 + pb1.coords * ub1;
    (
        [qa.x, qa.y],
        [qb.x, qb.y],
        [pa0.x, pa0.y, pa1.x - pa0.x, pa1.y - pa0.y],
    )
}

/// True iff the two thick shapes intersect (centre-line distance < sum of half-widths).
/// With a box, b is taken at its minimum image; a box too small for the pair is an error.
pub fn overlaps(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
) -> Result<bool> {
    check_pair(a, pa, b, pb, pbox)?;
    Ok(overlaps_checked(a, pa, b, pb, pbox))
}

/// [`overlaps`] for inputs already checked.
fn overlaps_checked(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
) -> bool {
    overlaps_placed(a, &Placed::new(*pa), b, pb, pbox)
}

/// A body's pose with the sine and cosine of its angle, computed once for all the
/// bodies it meets.
#[derive(Debug, Clone, Copy)]
struct Placed {
    pose: Pose,
    sin_cos: (f64, f64),
}

impl Placed {
    fn new(pose: Pose) -> Self {
        Placed {
            pose,
            sin_cos: pose.angle.sin_cos(),
        }
    }
}

/// [`overlaps_checked`] for a placed a: far pairs leave before any rotation.
#[inline]
fn overlaps_placed(
    a: &Shape,
    pa: &Placed,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
) -> bool {
    let d = separation(&pa.pose, pb, pbox);
    if apart(a, b, d) {
        return false;
    }
    overlaps_relative(a, b, &rotated_into(&pa.pose, pa.sin_cos, d, pb))
}

/// Whether the bounding circles of a and b, centres `d` apart (lab frame), are clearly
/// apart: a margin of 1e-12 keeps every verdict what [`overlaps_relative`]'s own test on
/// the rotated vector gives, so skipping the rotation changes no result.
#[inline]
pub fn apart(a: &Shape, b: &Shape, d: [f64; 2]) -> bool {
    let reach = a.bounding_radius() + b.bounding_radius();
    d[0] * d[0] + d[1] * d[1] >= reach * reach * (1.0 + 1e-12)
}

/// Overlap of b placed at `rel` in a's frame (b's origin and angle relative to a's):
/// the pair Monte Carlo's inner test, with no pose arithmetic left to do.
#[inline]
pub fn overlaps_relative(a: &Shape, b: &Shape, rel: &Pose) -> bool {
    let reach = a.bounding_radius() + b.bounding_radius();
    if rel.x * rel.x + rel.y * rel.y >= reach * reach {
        return false;
    }
    let margin = a.radius() + b.radius();
    find_near(
        a.capsules(),
        b.capsules(),
        &Rel::new(rel),
        margin,
        true,
        |_, _, _| true,
    )
}

/// Signed surface distance: centre-line distance minus the sum of half-widths
/// (negative when the shapes overlap; −(sum of half-widths) when centre lines cross).
pub fn distance(
    a: &Shape,
    pa: &Pose,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
) -> Result<f64> {
    check_pair(a, pa, b, pb, pbox)?;
    Ok(distance_checked(a, pa, b, pb, pbox))
}

/// [`distance`] for inputs already checked.
fn distance_checked(a: &Shape, pa: &Pose, b: &Shape, pb: &Pose, pbox: Option<&PeriodicBox>) -> f64 {
    distance_placed(a, &Placed::new(*pa), b, pb, pbox)
}

/// [`distance_checked`] for a placed a.
fn distance_placed(
    a: &Shape,
    pa: &Placed,
    b: &Shape,
    pb: &Pose,
    pbox: Option<&PeriodicBox>,
) -> f64 {
    let d = separation(&pa.pose, pb, pbox);
    let rel = Rel::new(&rotated_into(&pa.pose, pa.sin_cos, d, pb));
    min_distance(a.capsules(), b.capsules(), &rel) - a.radius() - b.radius()
}

/// Applies `query` to rows `poses_a[k]`, `poses_b[k]` in parallel (one row of `poses_a`
/// is used for every row of `poses_b`), after checking every input up front (matching
/// lengths, finite poses, a box that holds the pair), so a bad row is reported before
/// any work and the per-pair path does no checks. The checks are one serial pass over
/// the floats (rayon's `position_first` cost ~15 ns a row) and name the first bad row.
fn par_pairs<T: Send>(
    a: &Shape,
    poses_a: &[Pose],
    b: &Shape,
    poses_b: &[Pose],
    pbox: Option<&PeriodicBox>,
    query: impl Fn(&Shape, &Placed, &Shape, &Pose, Option<&PeriodicBox>) -> T + Sync,
) -> Result<Vec<T>> {
    if poses_a.len() != poses_b.len() && poses_a.len() != 1 {
        return Err(crate::SespError::invalid(
            "poses_b",
            format!("{} rows", poses_b.len()),
            format!(
                "as many rows as poses_a ({}), or poses_a one row",
                poses_a.len()
            ),
        ));
    }
    for (name, poses) in [("poses_a", poses_a), ("poses_b", poses_b)] {
        // One pass over plain floats (a few ns per thousand rows); `check` names the row.
        if !poses.iter().all(|p| (p.x + p.y + p.angle).is_finite()) {
            for p in poses {
                p.check(name)?;
            }
        }
    }
    if let Some(bx) = pbox {
        bx.check_pair(a, b)?;
    }
    if let [one] = poses_a {
        let pa = Placed::new(*one);
        return Ok(poses_b
            .par_iter()
            .with_min_len(256)
            .map(|pb| query(a, &pa, b, pb, pbox))
            .collect());
    }
    Ok(poses_a
        .par_iter()
        .zip(poses_b.par_iter())
        .with_min_len(256)
        .map(|(pa, pb)| query(a, &Placed::new(*pa), b, pb, pbox))
        .collect())
}

/// Overlap verdicts for many pose pairs, `poses_a[k]` with `poses_b[k]` (or one pose
/// of a against every row of `poses_b`), in parallel.
pub fn overlaps_many(
    a: &Shape,
    poses_a: &[Pose],
    b: &Shape,
    poses_b: &[Pose],
    pbox: Option<&PeriodicBox>,
) -> Result<Vec<bool>> {
    par_pairs(a, poses_a, b, poses_b, pbox, overlaps_placed)
}

/// Signed surface distances for many pose pairs, in parallel (see [`distance`] and
/// [`overlaps_many`]).
pub fn distance_many(
    a: &Shape,
    poses_a: &[Pose],
    b: &Shape,
    poses_b: &[Pose],
    pbox: Option<&PeriodicBox>,
) -> Result<Vec<f64>> {
    par_pairs(a, poses_a, b, poses_b, pbox, distance_placed)
}
