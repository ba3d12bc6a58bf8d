//! A particle shape: a centre line (polyline in the body frame) thickened by a
//! half-width, i.e. the Minkowski sum of the line with a disk.

use super::capsules::CapsuleTree;
use super::curve::Chart;
use super::superellipse::{sesp_centre_line, Superellipse};
use super::union::{moments, ring_points, rings, union_boundary, union_boundary_watched, Moments};
use crate::error::{positive, Result, SespError};
use crate::sampling::streams::{Monitor, Unwatched};
use std::f64::consts::TAU;

/// Default chord tolerance of the adaptive sampling, in units of the curve's half-width.
///
/// Chosen from the accuracy-vs-time table in `docs/accuracy.md`: the worst area error
/// over the validation grid (n = 0.5 … 20, all apertures, t = 0.05 … 0.3) is 5.6e-5
/// relative at 1e-5 but 4.9e-4 at 1e-4 (which is 2.7× cheaper per near-contact test), set by the cusps of n = 0.5, where the two arms
/// of the tube overlap and the area is first-order in the chord error.
pub const DEFAULT_TOLERANCE: f64 = 1e-5;

/// What a shape was built from, kept for provenance and for `repr`.
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeKind {
    /// A superellipse sector particle.
    Sesp {
        /// Exponent on x.
        n: f64,
        /// Exponent on y.
        m: f64,
        /// Opening aperture (polar angle, radians).
        psi: f64,
        /// Aspect ratio A.
        aspect: f64,
        /// Chord tolerance used for sampling.
        tolerance: f64,
    },
    /// A disk (a point centre line).
    Disk,
    /// A straight rod (spherocylinder).
    Rod {
        /// Spine length (tip to tip is `length + thickness`).
        length: f64,
    },
    /// A user polyline.
    Polyline,
}

/// A thick centre line with its collision structure and exact mass properties.
#[derive(Debug, Clone)]
pub struct Shape {
    kind: ShapeKind,
    vertices: Vec<[f64; 2]>,
    closed: bool,
    radius: f64,
    /// Segment endpoints in the body frame; a disk has one degenerate segment.
    segments: Vec<[[f64; 2]; 2]>,
    capsules: CapsuleTree,
    mass: Moments,
    arc_length: f64,
    bounding_radius: f64,
    /// The exact curve behind a sampled SeSP (contacts are placed on it).
    chart: Option<Chart>,
}

impl Shape {
    /// A SeSP: the part of |x/A|^n + |y|^m = 1 at polar angles ψ/2 ≤ φ ≤ 2π − ψ/2,
    /// thickened to `thickness`, sampled to chord `tolerance`.
    pub fn sesp(
        n: f64,
        psi: f64,
        thickness: f64,
        m: Option<f64>,
        aspect: f64,
        tolerance: Option<f64>,
    ) -> Result<Self> {
        Self::sesp_watched(n, psi, thickness, m, aspect, tolerance, &mut Unwatched)
    }

    /// [`Shape::sesp`] whose exact union asks `monitor` whether to go on (a build at
    /// the finest tolerance and the largest thickness takes seconds); stopped, it
    /// returns [`SespError::Interrupted`].
    pub fn sesp_watched(
        n: f64,
        psi: f64,
        thickness: f64,
        m: Option<f64>,
        aspect: f64,
        tolerance: Option<f64>,
        monitor: &mut dyn Monitor,
    ) -> Result<Self> {
        let n = positive("n", n)?;
        let m = positive("m", m.unwrap_or(n))?;
        let aspect = positive("aspect", aspect)?;
        if !(1e-3..=1e3).contains(&aspect) {
            // beyond, the curve is a rod or a slit; its area overflowed at 1e165 (fuzzing)
            return Err(SespError::invalid(
                "aspect",
                aspect,
                "1e-3 <= aspect <= 1e3 (a longer curve is a rod: use Shape.rod)",
            ));
        }
        if !(psi.is_finite() && (0.0..TAU).contains(&psi)) {
            return Err(SespError::invalid("psi", psi, "0 <= psi < 2*pi (radians)"));
        }
        let thickness = positive("thickness", thickness)?;
        if !(1e-9..=2.0).contains(&thickness) {
            // depths of 1e-9 against coordinates of order 1 keep 7 digits; below, the
            // area and every overlap depth drown in rounding (fuzzing found t = 1e-308).
            // Beyond 2 the tube is wider than the curve (a ring's hole is gone): a blob,
            // whose exact union costs ~ t·V² (fuzzing found t = 1e174 overflowing).
            return Err(SespError::invalid(
                "thickness",
                thickness,
                "1e-9 <= thickness <= 2 (in units of the curve's half-width)",
            ));
        }
        let tolerance = positive("tolerance", tolerance.unwrap_or(DEFAULT_TOLERANCE))?;
        if tolerance < 1e-7 {
            // 1e-7 already puts 8192 vertices on a ring (0.7 s to build at t = 0.1, 25 s
            // at t = 2: the exact union costs ~ t·V²); the errors it controls stop
            // falling near 1e-6 (docs/accuracy_shape.md)
            return Err(SespError::invalid(
                "tolerance",
                tolerance,
                "1e-7 <= tolerance (finer sampling costs minutes and gains nothing)",
            ));
        }
        let curve = Superellipse { n, m, aspect };
        let (vertices, closed) = sesp_centre_line(&curve, psi, tolerance);
        let chart = Chart::new(curve, &vertices, closed, tolerance);
        let mut shape = Self::build(
            ShapeKind::Sesp {
                n,
                m,
                psi,
                aspect,
                tolerance,
            },
            vertices,
            closed,
            0.5 * thickness,
            monitor,
        )?;
        // The curve's true maximum radius can exceed the vertices' by the chord error.
        shape.bounding_radius += tolerance;
        shape.chart = Some(chart);
        Ok(shape)
    }

    /// The same shape sampled to another chord tolerance (a SeSP; other kinds are exact
    /// polylines and come back unchanged). Dynamics search contacts on a coarse copy:
    /// contacts themselves are placed on the exact curve.
    pub fn with_tolerance(&self, tolerance: f64) -> Result<Self> {
        match self.kind {
            ShapeKind::Sesp {
                n, m, psi, aspect, ..
            } => Self::sesp(n, psi, self.thickness(), Some(m), aspect, Some(tolerance)),
            _ => Ok(self.clone()),
        }
    }

    /// A disk of the given radius centred on the origin.
    pub fn disk(radius: f64) -> Result<Self> {
        let radius = positive("radius", radius)?;
        Self::build(
            ShapeKind::Disk,
            vec![[0.0, 0.0]],
            false,
            radius,
            &mut Unwatched,
        )
    }

    /// A rod (spherocylinder) along x, centred on the origin, with spine `length`.
    pub fn rod(length: f64, thickness: f64) -> Result<Self> {
        let length = positive("length", length)?;
        let thickness = positive("thickness", thickness)?;
        let h = 0.5 * length;
        Self::build(
            ShapeKind::Rod { length },
            vec![[-h, 0.0], [h, 0.0]],
            false,
            0.5 * thickness,
            &mut Unwatched,
        )
    }

    /// A user polyline thickened to `thickness`; `closed` joins the last vertex to the first.
    pub fn polyline(vertices: &[[f64; 2]], thickness: f64, closed: bool) -> Result<Self> {
        Self::polyline_watched(vertices, thickness, closed, &mut Unwatched)
    }

    /// [`Shape::polyline`] whose exact union asks `monitor` whether to go on: its cost
    /// grows as the square of the vertices within a thickness of each other
    /// ([`Shape::polyline_cost`]); stopped, it returns [`SespError::Interrupted`].
    pub fn polyline_watched(
        vertices: &[[f64; 2]],
        thickness: f64,
        closed: bool,
        monitor: &mut dyn Monitor,
    ) -> Result<Self> {
        let thickness = positive("thickness", thickness)?;
        if vertices.is_empty() {
            return Err(SespError::invalid("vertices", "[]", "at least one vertex"));
        }
        if let Some(bad) = vertices
            .iter()
            .find(|p| !(p[0].is_finite() && p[1].is_finite()))
        {
            return Err(SespError::invalid(
                "vertices",
                format!("{bad:?}"),
                "finite coordinates",
            ));
        }
        let mut v: Vec<[f64; 2]> = Vec::with_capacity(vertices.len());
        for &p in vertices {
            if v.last() != Some(&p) {
                v.push(p);
            }
        }
        if closed && v.len() > 1 && v.first() == v.last() {
            v.pop();
        }
        let closed = closed && v.len() > 2;
        Self::build(ShapeKind::Polyline, v, closed, 0.5 * thickness, monitor)
    }

    /// The pairs of primitives (vertex disks, segment rectangles) that the exact union
    /// of this polyline tests, estimated from a sample (`union::union_cost`): ~10⁷ a
    /// second on one core. Dense or self-crossing polylines cost the square of their
    /// vertex count (10⁴ vertices in a unit square, thickness 0.1: ~2·10⁸ pairs).
    pub fn polyline_cost(vertices: &[[f64; 2]], thickness: f64, closed: bool) -> f64 {
        super::union::union_cost(vertices, closed && vertices.len() > 2, 0.5 * thickness)
    }

    fn build(
        kind: ShapeKind,
        vertices: Vec<[f64; 2]>,
        closed: bool,
        radius: f64,
        monitor: &mut dyn Monitor,
    ) -> Result<Self> {
        let k = vertices.len();
        let mut segments: Vec<[[f64; 2]; 2]> = if k == 1 {
            vec![[vertices[0], vertices[0]]]
        } else {
            let ns = if closed { k } else { k - 1 };
            (0..ns)
                .map(|i| [vertices[i], vertices[(i + 1) % k]])
                .collect()
        };
        segments.shrink_to_fit();
        let capsules = CapsuleTree::new(&segments);
        let mass = moments(&union_boundary_watched(&vertices, closed, radius, monitor)?);
        let arc_length = segments
            .iter()
            .map(|[a, b]| ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt())
            .sum();
        let bounding_radius = vertices
            .iter()
            .map(|p| p[0].hypot(p[1]))
            .fold(0.0, f64::max)
            + radius;
        Ok(Shape {
            kind,
            vertices,
            closed,
            radius,
            segments,
            capsules,
            mass,
            arc_length,
            bounding_radius,
            chart: None,
        })
    }

    /// What the shape was built from.
    pub fn kind(&self) -> &ShapeKind {
        &self.kind
    }
    /// Centre-line vertices in the body frame.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }
    /// Whether the centre line is a closed loop.
    pub fn is_closed(&self) -> bool {
        self.closed
    }
    /// Whether every normal of the body passes through its origin, so that normal
    /// forces cannot turn it: a disk, or a closed circular ring (n = m = 2, A = 1,
    /// ψ = 0). Without friction its rotation is decoupled from its contacts, and the
    /// rattler rule and rigidity count it as a disk (two degrees of freedom to hold).
    pub fn is_round(&self) -> bool {
        match self.kind {
            ShapeKind::Sesp { n, m, aspect, .. } => {
                self.closed && n == 2.0 && m == 2.0 && aspect == 1.0
            }
            _ => self.vertices.len() == 1,
        }
    }
    /// Full thickness (twice the half-width).
    pub fn thickness(&self) -> f64 {
        2.0 * self.radius
    }
    /// Half-width: the radius of the disk swept along the centre line.
    pub fn radius(&self) -> f64 {
        self.radius
    }
    /// Centre-line segments in the body frame.
    pub fn segments(&self) -> &[[[f64; 2]; 2]] {
        &self.segments
    }
    /// Bounding-capsule hierarchy over runs of consecutive segments (the narrow phase's
    /// search structure).
    pub fn capsules(&self) -> &CapsuleTree {
        &self.capsules
    }
    /// Exact area of the thick shape (union of the swept disk, self-overlap counted once).
    pub fn area(&self) -> f64 {
        self.mass.area
    }
    /// Centroid of the thick shape in the body frame.
    pub fn centroid(&self) -> [f64; 2] {
        [self.mass.mx / self.mass.area, self.mass.my / self.mass.area]
    }
    /// Polar moment of inertia about the centroid at unit areal density.
    pub fn inertia(&self) -> f64 {
        let c = self.centroid();
        self.mass.j - self.mass.area * (c[0] * c[0] + c[1] * c[1])
    }
    /// Length of the centre line (the polyline).
    pub fn arc_length(&self) -> f64 {
        self.arc_length
    }
    /// The exact curve of a SeSP (None for disks, rods and user polylines, which are
    /// exactly their polylines).
    pub fn chart(&self) -> Option<&Chart> {
        self.chart.as_ref()
    }
    /// How far the true centre line may be from the polyline (0 when exact).
    pub fn chord_error(&self) -> f64 {
        self.chart.as_ref().map_or(0.0, |c| c.chord_error)
    }
    /// Largest distance from the body-frame origin to any point of the thick shape.
    pub fn bounding_radius(&self) -> f64 {
        self.bounding_radius
    }
    /// Boundary rings of the thick shape (outer counter-clockwise, holes clockwise), with
    /// arcs drawn at most `max_step` radians per chord. Their points are counted first:
    /// a step so fine that they would not fit in memory (a full circle at 1e-9 is 6·10⁹
    /// points) is an error on `max_step` with the estimate.
    pub fn outline(&self, max_step: f64) -> Result<Vec<Vec<[f64; 2]>>> {
        if !(max_step.is_finite() && max_step > 0.0) {
            return Err(SespError::invalid(
                "max_step",
                max_step,
                "max_step must be finite and > 0 (radians)",
            ));
        }
        let pieces = union_boundary(&self.vertices, self.closed, self.radius);
        // the pieces' points, the rings made of them and the caller's arrays
        crate::memory::check(
            "max_step",
            crate::error::num(max_step),
            ring_points(&pieces, max_step),
            3.0 * std::mem::size_of::<[f64; 2]>() as f64,
            "the outline's points (coarser steps draw fewer)",
        )?;
        Ok(rings(&pieces, max_step))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn only_disks_and_circular_rings_are_round() {
        let sesp = |n, psi, aspect| Shape::sesp(n, psi, 0.1, None, aspect, None).unwrap();
        assert!(Shape::disk(0.5).unwrap().is_round());
        assert!(sesp(2.0, 0.0, 1.0).is_round());
        // an opening, another exponent or an ellipse puts normals off the centre
        assert!(!sesp(2.0, 1e-3, 1.0).is_round());
        assert!(!sesp(2.5, 0.0, 1.0).is_round());
        assert!(!sesp(2.0, 0.0, 1.5).is_round());
        assert!(!Shape::rod(1.0, 0.1).unwrap().is_round());
    }

    #[test]
    fn ring_area_is_two_pi_t() {
        for t in [0.05, 0.1, 0.3] {
            let s = Shape::sesp(2.0, 0.0, t, None, 1.0, Some(1e-6)).unwrap();
            assert!(
                ((s.area() - TAU * t) / (TAU * t)).abs() < 1e-6,
                "t={t} area={}",
                s.area()
            );
            assert!(s.centroid()[0].abs() < 1e-12 && s.centroid()[1].abs() < 1e-12);
        }
    }

    #[test]
    fn arc_area_and_centroid() {
        let (t, psi) = (0.1, PI / 2.0);
        let s = Shape::sesp(2.0, psi, t, None, 1.0, Some(1e-6)).unwrap();
        let exact = t * (TAU - psi) + PI * (t / 2.0).powi(2);
        assert!(
            ((s.area() - exact) / exact).abs() < 1e-6,
            "{} vs {exact}",
            s.area()
        );
        assert!(s.centroid()[1].abs() < 1e-12);
        assert!(s.centroid()[0] < 0.0);
    }

    #[test]
    fn a_sesp_of_tiny_n_is_the_cross_of_its_axes() {
        // n -> 0: the curve hugs the axes, its flanks folding back on themselves to
        // rounding (or exactly: below n ≈ 9.7e-4 the vertices underflow to 0). The
        // aperture ψ = 1 opens +x: three arms of length 1 with half-disks at their tips
        // (issue #31: 0.45178 for n <= 9.6e-4)
        let t: f64 = 0.1;
        let cross = 2.0 * t + (1.0 - t / 2.0) * t + 1.5 * PI * (t / 2.0).powi(2);
        for n in [1e-4, 9e-4, 9.6e-4, 9.8e-4, 1e-3, 1e-2] {
            let s = Shape::sesp(n, 1.0, t, None, 1.0, None).unwrap();
            assert!(
                (s.area() - cross).abs() < 1e-9,
                "n = {n}: {} vs {cross}",
                s.area()
            );
            assert!(s.centroid()[1].abs() < 1e-9, "n = {n}: {:?}", s.centroid());
            let rings = s.outline(0.1).unwrap();
            assert_eq!(rings.len(), 1, "n = {n}");
        }
    }

    #[test]
    fn an_outline_too_fine_to_draw_is_refused() {
        let s = Shape::sesp(2.0, PI, 0.1, None, 1.0, None).unwrap();
        assert_eq!(s.outline(0.1).unwrap().len(), 1);
        match s.outline(1e-300) {
            Err(SespError::InvalidParameter { name, .. }) => assert_eq!(name, "max_step"),
            other => panic!("{:?}", other.map(|r| r.len())),
        }
        assert!(s.outline(f64::NAN).is_err() && s.outline(0.0).is_err());
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(Shape::sesp(0.0, 0.0, 0.1, None, 1.0, None).is_err());
        assert!(Shape::sesp(f64::NAN, 0.0, 0.1, None, 1.0, None).is_err());
        assert!(Shape::sesp(2.0, TAU, 0.1, None, 1.0, None).is_err());
        assert!(Shape::sesp(2.0, -0.1, 0.1, None, 1.0, None).is_err());
        assert!(Shape::sesp(2.0, 0.0, 0.0, None, 1.0, None).is_err());
        assert!(Shape::sesp(2.0, 0.0, 0.1, None, 1.0, Some(0.0)).is_err());
        assert!(Shape::disk(-1.0).is_err());
        assert!(Shape::polyline(&[], 0.1, false).is_err());
    }
}
