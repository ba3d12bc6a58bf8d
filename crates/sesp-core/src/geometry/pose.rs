//! Poses and periodic boxes.

use super::shape::Shape;
use crate::error::{Result, SespError};

/// Where a body sits: its body-frame origin at (x, y) in the lab frame, rotated by
/// `angle` radians. For a SeSP the origin is the curve's centre ("centre of curvature").
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Pose {
    /// Lab-frame x of the body origin.
    pub x: f64,
    /// Lab-frame y of the body origin.
    pub y: f64,
    /// Rotation of the body frame, radians.
    pub angle: f64,
}

impl Pose {
    /// A pose from its three numbers.
    pub const fn new(x: f64, y: f64, angle: f64) -> Self {
        Pose { x, y, angle }
    }

    /// Errors unless every component is finite; `name` is the parameter reported.
    pub fn check(&self, name: &'static str) -> Result<()> {
        if self.x.is_finite() && self.y.is_finite() && self.angle.is_finite() {
            Ok(())
        } else {
            Err(SespError::invalid(
                name,
                format!("({}, {}, {})", self.x, self.y, self.angle),
                "finite (x, y, angle)",
            ))
        }
    }
}

/// A periodic rectangular box [0, lx) × [0, ly) used with the minimum-image convention.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PeriodicBox {
    /// Side along x.
    pub lx: f64,
    /// Side along y.
    pub ly: f64,
}

/// `x` minus the nearest multiple of `l`. Beyond |x| ≈ 2^52 l the product l·round(x/l)
/// rounds by more than l and the image would be garbage (found by fuzzing at 1e190):
/// there the exact `rem_euclid` takes over, so the image stays within the box.
#[inline]
fn wrap_side(x: f64, l: f64) -> f64 {
    let w = x - l * (x / l).round();
    if w.abs() <= l {
        w
    } else {
        let r = x.rem_euclid(l);
        if r > 0.5 * l {
            r - l
        } else {
            r
        }
    }
}

impl PeriodicBox {
    /// A box with finite positive sides.
    pub fn new(lx: f64, ly: f64) -> Result<Self> {
        for (name, v) in [("box[0]", lx), ("box[1]", ly)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(SespError::invalid(
                    name,
                    v,
                    "box sides must be finite and > 0",
                ));
            }
        }
        Ok(PeriodicBox { lx, ly })
    }

    /// The minimum image of a displacement.
    #[inline]
    pub fn wrap(&self, d: [f64; 2]) -> [f64; 2] {
        [wrap_side(d[0], self.lx), wrap_side(d[1], self.ly)]
    }

    /// Errors unless only one periodic image of `b` can reach `a`: each side must be at
    /// least twice the sum of the bounding radii.
    pub fn check_pair(&self, a: &Shape, b: &Shape) -> Result<()> {
        let needed = 2.0 * (a.bounding_radius() + b.bounding_radius());
        if self.lx < needed || self.ly < needed {
            Err(SespError::BoxTooSmall {
                lx: self.lx,
                ly: self.ly,
                needed,
            })
        } else {
            Ok(())
        }
    }
}

/// Pose of body b in the frame of body a: (dx, dy, dangle) with the displacement
/// minimum-imaged in `pbox` when given.
#[inline]
pub fn relative(pa: &Pose, pb: &Pose, pbox: Option<&PeriodicBox>) -> Pose {
    rotated_into(pa, pa.angle.sin_cos(), separation(pa, pb, pbox), pb)
}

/// b's origin minus a's in the lab frame, minimum-imaged in `pbox` when given: its
/// length is the centres' distance, known before any rotation is computed.
#[inline]
pub fn separation(pa: &Pose, pb: &Pose, pbox: Option<&PeriodicBox>) -> [f64; 2] {
    let d = [pb.x - pa.x, pb.y - pa.y];
    match pbox {
        Some(bx) => bx.wrap(d),
        None => d,
    }
}

/// [`relative`] from the [`separation`] `d` and a's `(sin, cos)`, computed once when one
/// body meets many.
#[inline]
pub fn rotated_into(pa: &Pose, (s, c): (f64, f64), d: [f64; 2], pb: &Pose) -> Pose {
    Pose {
        x: c * d[0] + s * d[1],
        y: -s * d[0] + c * d[1],
        angle: pb.angle - pa.angle,
    }
}
