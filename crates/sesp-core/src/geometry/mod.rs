//! Geometry: shapes, poses, periodic boxes, overlap, distance and contacts.
//!
//! Poses are `(x, y, angle)`: (x, y) is where the body-frame origin sits in the lab
//! frame (for a SeSP, the curve's centre, its "centre of curvature"), `angle` the
//! rotation of the body frame in radians.

pub mod capsules;
pub mod cells;
pub mod contact;
pub mod curve;
pub mod overlap;
pub mod patch;
pub mod pose;
pub mod shape;
pub mod superellipse;
pub mod union;

pub use capsules::CapsuleTree;
pub use contact::{
    contact_reach, contacts, contacts_among, near_segments, within, Contact, NearPair,
};
pub use overlap::{apart, distance, distance_many, overlaps, overlaps_many, overlaps_relative};
pub use patch::{patches, patches_among, Patch, FOUNDATION};
pub use pose::{relative, rotated_into, separation, PeriodicBox, Pose};
pub use shape::{Shape, ShapeKind, DEFAULT_TOLERANCE};

/// |(x, y)| for the hot loops. Not `f64::hypot`: glibc's guards against overflow cost
/// ~5 % of a relaxation step (perf), and the lengths, forces and speeds it is given are
/// far below 1e150, where squaring would overflow.
#[inline]
pub(crate) fn norm(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}
