//! Random sequential addition (RSA): the paper's dispersions.
//!
//! Particles are proposed one at a time at a uniform position in the periodic box and a
//! uniform angle; a proposal that overlaps nothing placed before is kept for good. The
//! run stops when a target packing fraction is reached, when `max_failures` proposals in
//! a row were rejected (saturation, as far as the budget can tell), when the attempt
//! budget is spent, when every requested count is placed, or when the monitor says stop;
//! whatever was placed is always returned.
//!
//! The process is sequential by definition (each acceptance changes what later proposals
//! see), so it runs on one thread from stream 0 of the seed: deterministic for a seed.
//! A cell grid keyed on the largest reach keeps each attempt O(1) in N.

use super::streams::{stream, Monitor};
use crate::error::{Result, SespError};
use crate::geometry::cells::CellGrid;
use crate::geometry::pose::{rotated_into, separation};
use crate::geometry::{apart, overlaps_relative, PeriodicBox, Pose, Shape};
use rand::Rng;
use std::borrow::Borrow;
use std::f64::consts::TAU;

/// Attempts between two calls of the monitor (≈ 10–50 ms).
const REPORT_EVERY: u64 = 1 << 15;

/// Bytes a placed particle takes until the caller holds its result: its pose and
/// species here (with the vectors' growth), its cell-grid entry, and the caller's arrays.
pub const PLACED_BYTES: usize = 128;

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct RsaSpec {
    /// Stop at the first placement that brings the packing fraction to this, in (0, 1).
    pub target_fraction: Option<f64>,
    /// Stop after this many consecutive rejections (≥ 1).
    pub max_failures: u64,
    /// Stop after this many attempts in all.
    pub max_attempts: Option<u64>,
    /// Seed of the run's random stream.
    pub seed: u64,
    /// How many of each species to place (then species are drawn in proportion to what
    /// is left); `None` draws species uniformly and places as many as fit.
    pub counts: Option<Vec<u64>>,
}

/// Why a run stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// The target packing fraction was reached.
    Target,
    /// `max_failures` consecutive proposals were rejected.
    Saturated,
    /// The attempt budget was spent.
    Attempts,
    /// Every requested count was placed.
    Counts,
    /// The monitor asked to stop.
    Interrupted,
}

impl StopReason {
    /// The reason as a word, for files and Python.
    pub fn as_str(&self) -> &'static str {
        match self {
            StopReason::Target => "target",
            StopReason::Saturated => "saturated",
            StopReason::Attempts => "attempts",
            StopReason::Counts => "counts",
            StopReason::Interrupted => "interrupted",
        }
    }
}

/// A finished (or stopped) dispersion.
#[derive(Debug, Clone, PartialEq)]
pub struct Rsa {
    /// Poses of the placed particles, in placement order, positions in [0, L).
    pub poses: Vec<Pose>,
    /// Species index of each placed particle.
    pub species: Vec<u32>,
    /// Proposals made.
    pub attempts: u64,
    /// Why the run stopped.
    pub reason: StopReason,
    /// Sum of the placed particles' areas over the box area.
    pub fraction: f64,
}

fn check(shapes: &[&Shape], pbox: &PeriodicBox, spec: &RsaSpec) -> Result<()> {
    if shapes.is_empty() {
        return Err(SespError::invalid("shapes", "[]", "at least one shape"));
    }
    if let Some(t) = spec.target_fraction {
        if !(t > 0.0 && t < 1.0) {
            return Err(SespError::invalid(
                "target_fraction",
                t,
                "0 < target_fraction < 1",
            ));
        }
    }
    if spec.max_failures == 0 {
        return Err(SespError::invalid("max_failures", 0, "an integer >= 1"));
    }
    if spec.max_attempts == Some(0) {
        return Err(SespError::invalid(
            "max_attempts",
            0,
            "an integer >= 1 or None",
        ));
    }
    let big = shapes
        .iter()
        .max_by(|a, b| a.bounding_radius().total_cmp(&b.bounding_radius()))
        .expect("non-empty");
    pbox.check_pair(big, big)?;
    // What a run can place is bounded by the box (particles do not overlap), the
    // counts, the target and the attempt budget; their poses are checked against the
    // memory left before the first is placed (a box of 1e5 holds 3·10¹⁰ semicircles).
    let smallest = shapes
        .iter()
        .map(|s| s.area())
        .fold(f64::INFINITY, f64::min);
    let box_area = pbox.lx * pbox.ly;
    let mut bound = (box_area / smallest).floor();
    if let Some(t) = spec.target_fraction {
        bound = bound.min((t * box_area / smallest).ceil() + 1.0);
    }
    if let Some(a) = spec.max_attempts {
        bound = bound.min(a as f64);
    }
    if let Some(c) = &spec.counts {
        bound = bound.min(c.iter().map(|&k| k as f64).sum());
    }
    crate::memory::check(
        "box",
        format!("({}, {})", pbox.lx, pbox.ly),
        bound,
        PLACED_BYTES as f64,
        "the particles it can hold (box area / smallest particle area, or fewer by \
         counts, target_fraction or max_attempts), each a pose in the engine and in the \
         result; a smaller box, a target_fraction or max_attempts places fewer",
    )?;
    if let Some(c) = &spec.counts {
        if c.len() != shapes.len() {
            return Err(SespError::invalid(
                "counts",
                format!("{} entries", c.len()),
                format!("one count per shape ({})", shapes.len()),
            ));
        }
        let area: f64 = c
            .iter()
            .zip(shapes)
            .map(|(&k, s)| k as f64 * s.area())
            .sum();
        if area >= box_area {
            return Err(SespError::invalid(
                "counts",
                format!("{c:?}"),
                format!(
                    "counts whose total particle area ({area:.4}) is below the box area \
                     ({box_area:.4})"
                ),
            ));
        }
        if c.iter().all(|&k| k == 0) {
            return Err(SespError::invalid(
                "counts",
                format!("{c:?}"),
                "at least one count > 0",
            ));
        }
    }
    Ok(())
}

/// Runs random sequential addition of `shapes` in `pbox`. `monitor` hears
/// `(placed, total to place or 0, packing fraction)` every few ten thousand attempts;
/// when it says stop, the run returns what it placed with [`StopReason::Interrupted`].
pub fn rsa<S: Borrow<Shape>>(
    shapes: &[S],
    pbox: &PeriodicBox,
    spec: &RsaSpec,
    monitor: &mut dyn Monitor,
) -> Result<Rsa> {
    let shapes: Vec<&Shape> = shapes.iter().map(|s| s.borrow()).collect();
    check(&shapes, pbox, spec)?;
    let reach = 2.0
        * shapes
            .iter()
            .map(|s| s.bounding_radius())
            .fold(0.0, f64::max);
    let mut grid = CellGrid::new(pbox, reach);
    let box_area = pbox.lx * pbox.ly;
    let mut remaining = spec.counts.clone();
    let total: u64 = remaining.as_ref().map_or(0, |c| c.iter().sum());
    let mut left = total;
    let mut rng = stream(spec.seed, 0);
    let mut out = Rsa {
        poses: Vec::new(),
        species: Vec::new(),
        attempts: 0,
        reason: StopReason::Saturated,
        fraction: 0.0,
    };
    let mut area = 0.0;
    let mut failures = 0u64;
    loop {
        if spec.max_attempts == Some(out.attempts) {
            out.reason = StopReason::Attempts;
            break;
        }
        if out.attempts % REPORT_EVERY == 0
            && out.attempts > 0
            && !monitor.update(out.poses.len() as u64, total, area / box_area)
        {
            out.reason = StopReason::Interrupted;
            break;
        }
        out.attempts += 1;
        let s = match &remaining {
            None if shapes.len() == 1 => 0,
            None => rng.random_range(0..shapes.len()),
            Some(c) => {
                let mut u = rng.random_range(0..left);
                let mut k = 0;
                while u >= c[k] {
                    u -= c[k];
                    k += 1;
                }
                k
            }
        };
        let p = Pose::new(
            rng.random::<f64>() * pbox.lx,
            rng.random::<f64>() * pbox.ly,
            rng.random::<f64>() * TAU,
        );
        let shape = shapes[s];
        // The trial's rotation once per attempt; neighbours whose bounding circles are
        // apart leave before any rotation (the same verdicts as `relative` would give).
        let sc = p.angle.sin_cos();
        let hit = grid.any_near(p.x, p.y, |j| {
            let other = shapes[out.species[j as usize] as usize];
            let q = &out.poses[j as usize];
            let d = separation(&p, q, Some(pbox));
            !apart(shape, other, d) && overlaps_relative(shape, other, &rotated_into(&p, sc, d, q))
        });
        if hit {
            failures += 1;
            if failures >= spec.max_failures {
                out.reason = StopReason::Saturated;
                break;
            }
            continue;
        }
        failures = 0;
        grid.insert(out.poses.len() as u32, p.x, p.y);
        out.poses.push(p);
        out.species.push(s as u32);
        area += shape.area();
        if let Some(c) = remaining.as_mut() {
            c[s] -= 1;
            left -= 1;
            if left == 0 {
                out.reason = StopReason::Counts;
                break;
            }
        }
        if spec.target_fraction.is_some_and(|t| area / box_area >= t) {
            out.reason = StopReason::Target;
            break;
        }
    }
    out.fraction = area / box_area;
    monitor.update(out.poses.len() as u64, total, out.fraction);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::overlaps;
    use crate::sampling::streams::Unwatched;
    use std::f64::consts::PI;

    fn spec() -> RsaSpec {
        RsaSpec {
            target_fraction: None,
            max_failures: 2000,
            max_attempts: None,
            seed: 1,
            counts: None,
        }
    }

    fn no_overlaps(shapes: &[Shape], bx: &PeriodicBox, r: &Rsa) {
        for i in 0..r.poses.len() {
            for j in 0..i {
                let (a, b) = (
                    &shapes[r.species[i] as usize],
                    &shapes[r.species[j] as usize],
                );
                assert!(!overlaps(a, &r.poses[i], b, &r.poses[j], Some(bx)).unwrap());
            }
        }
    }

    #[test]
    fn disks_saturate_without_overlaps() {
        let d = [Shape::disk(0.5).unwrap()];
        let bx = PeriodicBox::new(12.0, 12.0).unwrap();
        let r = rsa(&d, &bx, &spec(), &mut Unwatched).unwrap();
        assert_eq!(r.reason, StopReason::Saturated);
        assert!(r.fraction > 0.45 && r.fraction < 0.56, "{}", r.fraction);
        no_overlaps(&d, &bx, &r);
        let again = rsa(&d, &bx, &spec(), &mut Unwatched).unwrap();
        assert_eq!(r, again);
    }

    #[test]
    fn target_counts_and_budgets_stop_the_run() {
        let s = [
            Shape::sesp(2.0, PI, 0.1, None, 1.0, None).unwrap(),
            Shape::disk(0.2).unwrap(),
        ];
        let bx = PeriodicBox::new(15.0, 10.0).unwrap();
        let mut sp = spec();
        sp.target_fraction = Some(0.1);
        let r = rsa(&s, &bx, &sp, &mut Unwatched).unwrap();
        assert_eq!(r.reason, StopReason::Target);
        let before = r.fraction - s[*r.species.last().unwrap() as usize].area() / 150.0;
        assert!(r.fraction >= 0.1 && before < 0.1);
        no_overlaps(&s, &bx, &r);
        let mut sp = spec();
        sp.counts = Some(vec![5, 7]);
        let r = rsa(&s, &bx, &sp, &mut Unwatched).unwrap();
        assert_eq!(r.reason, StopReason::Counts);
        assert_eq!(r.species.iter().filter(|&&k| k == 0).count(), 5);
        assert_eq!(r.species.iter().filter(|&&k| k == 1).count(), 7);
        let mut sp = spec();
        sp.max_attempts = Some(100);
        let r = rsa(&s, &bx, &sp, &mut Unwatched).unwrap();
        assert_eq!((r.reason, r.attempts), (StopReason::Attempts, 100));
    }

    #[test]
    fn a_stop_keeps_what_was_placed() {
        let d = [Shape::disk(0.05).unwrap()];
        let bx = PeriodicBox::new(30.0, 30.0).unwrap();
        let mut stop = |_: u64, _: u64, _: f64| false;
        let r = rsa(&d, &bx, &spec(), &mut stop).unwrap();
        assert_eq!(r.reason, StopReason::Interrupted);
        assert_eq!(r.attempts, REPORT_EVERY);
        assert!(!r.poses.is_empty());
    }

    #[test]
    fn a_box_whose_particles_do_not_fit_in_memory_is_refused_before_placing() {
        // issue #31: disperse(arc, 1e5) grew by 20 MB/s; 1e10 / 0.3 particles fit
        let arc = [Shape::sesp(2.0, PI, 0.1, None, 1.0, Some(1e-3)).unwrap()];
        let bx = PeriodicBox::new(1e7, 1e7).unwrap();
        let mut calls = 0;
        let mut count = |_: u64, _: u64, _: f64| {
            calls += 1;
            true
        };
        match rsa(&arc, &bx, &spec(), &mut count) {
            Err(SespError::InvalidParameter { name, allowed, .. }) => {
                assert_eq!(name, "box");
                assert!(allowed.contains("at most"), "{allowed}");
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(calls, 0);
        // the same box with a small attempt budget is a small run
        let mut few = spec();
        few.max_attempts = Some(100);
        let r = rsa(&arc, &bx, &few, &mut Unwatched).unwrap();
        assert_eq!((r.attempts, r.reason), (100, StopReason::Attempts));
    }

    #[test]
    fn bad_input_names_the_parameter() {
        let d = [Shape::disk(0.5).unwrap()];
        let bx = PeriodicBox::new(10.0, 10.0).unwrap();
        let name = |sp: RsaSpec, bx: &PeriodicBox| match rsa(&d, bx, &sp, &mut Unwatched) {
            Err(SespError::InvalidParameter { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        let mut sp = spec();
        sp.target_fraction = Some(1.0);
        assert_eq!(name(sp, &bx), "target_fraction");
        let mut sp = spec();
        sp.counts = Some(vec![1000]);
        assert_eq!(name(sp, &bx), "counts");
        let mut sp = spec();
        sp.counts = Some(vec![1, 2]);
        assert_eq!(name(sp, &bx), "counts");
        let mut sp = spec();
        sp.max_failures = 0;
        assert_eq!(name(sp, &bx), "max_failures");
        let tiny = PeriodicBox::new(1.5, 10.0).unwrap();
        assert!(matches!(
            rsa(&d, &tiny, &spec(), &mut Unwatched),
            Err(SespError::BoxTooSmall { .. })
        ));
    }
}
