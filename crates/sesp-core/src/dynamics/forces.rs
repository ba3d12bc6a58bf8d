//! The contact network of a configuration and the elastic forces on it.
//!
//! Every touching pair is one or more contact patches ([`crate::geometry::patch`]): the
//! elastic-foundation law along both centre lines, whose net force and torques are
//! exact gradients of its energy; disk pairs are Hertzian, F = k δ^{3/2} with energy
//! U = (2/5) k δ^{5/2}. Torques are taken about each body's origin (its centre of
//! curvature), the same point the pose places.
//!
//! Contacts are found in parallel over fixed chunks of bodies (cell grid broad phase,
//! the geometry's exact patches), then forces are summed serially in contact order:
//! the result is the same bits for any thread count.

use crate::error::Result;
use crate::geometry::cells::CellGrid;
use crate::geometry::{
    contact_reach, near_segments, norm, patches, patches_among, NearPair, Patch, PeriodicBox, Pose,
    Shape,
};
use rayon::prelude::*;

/// Per body, whether it is a disk (a single-vertex centre line): its contacts act
/// through its centre.
pub(crate) fn disk_flags(shapes: &[Shape], species: &[u32]) -> Vec<bool> {
    species
        .iter()
        .map(|&s| shapes[s as usize].vertices().len() == 1)
        .collect()
}

/// Per body, whether it is round ([`Shape::is_round`]: a disk or a circular ring), so
/// that frictionless contacts hold only its two translations: what the rattler rule and
/// rigidity count it as.
pub(crate) fn round_flags(shapes: &[Shape], species: &[u32]) -> Vec<bool> {
    species
        .iter()
        .map(|&s| shapes[s as usize].is_round())
        .collect()
}

/// Bodies per unit of parallel contact search (fixed: thread-count independent).
const CHUNK: usize = 64;

/// Listed pairs per unit of parallel work in a relaxation step (fixed: thread-count
/// independent). Small enough that a few hundred bodies make dozens of units for the
/// threads to share; 256 left 500 semicircles five units, so two threads waited on
/// the third.
const PAIR_CHUNK: usize = 32;

/// Slack on the pair list's distance bounds for the rounding of distances computed in
/// different frames: a segment pair is left out only when it is surely out of reach.
const SURE: f64 = 1e-9;

/// One contact patch between bodies i < j.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PairContact {
    /// First body.
    pub i: u32,
    /// Second body.
    pub j: u32,
    /// x_j − x_i at the minimum image (the branch vector).
    pub branch: [f64; 2],
    /// The patch (lab frame, next to i's origin; forces on j per unit stiffness).
    pub patch: Patch,
}

/// Bodies in a periodic box: the state the dynamics evolves.
#[derive(Debug, Clone)]
pub struct System<'a> {
    /// The shapes, indexed by `species`.
    pub shapes: &'a [Shape],
    /// Species of each body.
    pub species: &'a [u32],
    /// Poses (origin and angle) of each body.
    pub poses: Vec<Pose>,
    /// The periodic box.
    pub pbox: PeriodicBox,
}

impl System<'_> {
    /// [`System::network`] through a pair list: the same contacts in the same order
    /// (a pair left out cannot touch), rebuilding the list when it is stale.
    pub fn network_listed(&self, list: &mut PairList) -> Result<Vec<PairContact>> {
        let moved = match list.moves(self) {
            Some(m) => m,
            None => {
                list.build(self)?;
                vec![0.0; self.poses.len()]
            }
        };
        let list = &*list;
        // A short list is one unit: each unit's set-up costs a few µs, which doubled a
        // step of 64 disks on one thread (the contacts come out in list order however
        // the list is cut, so the bits do not depend on it).
        let unit = if list.pairs.len() <= 8 * PAIR_CHUNK {
            list.pairs.len().max(1)
        } else {
            PAIR_CHUNK
        };
        let chunks: Vec<Result<Vec<PairContact>>> = list
            .pairs
            .par_chunks(unit)
            .enumerate()
            .map(|(c, chunk)| {
                let mut out = Vec::new();
                let mut near = Vec::new();
                for (k, &(i, j)) in (c * unit..).zip(chunk) {
                    // A segment pair that was further than reach + the two bodies'
                    // moves cannot be within reach now; most listed pairs are all such.
                    let far = list.reach[k] + moved[i as usize] + moved[j as usize] + SURE;
                    if list.closest[k] >= far {
                        continue;
                    }
                    near.clear();
                    let segs = &list.segments[list.first[k] as usize..list.first[k + 1] as usize];
                    near.extend(segs.iter().filter(|s| s.distance < far).map(|s| (s.i, s.j)));
                    self.pair_contacts(i as usize, j, Some(&near), &mut out)?;
                }
                Ok(out)
            })
            .collect();
        joined(chunks)
    }

    /// The pairs i < j whose outlines are within `gap`, ordered by i, then by j, each
    /// with its segment pairs that can touch before the bodies have moved by `gap`
    /// ([`near_segments`]).
    #[allow(clippy::type_complexity)]
    fn pairs_within(&self, gap: f64) -> Result<Vec<(u32, u32, Vec<NearPair>)>> {
        let widest = self
            .shapes
            .iter()
            .map(|s| s.bounding_radius() + s.chord_error())
            .fold(0.0, f64::max);
        self.sweep(2.0 * widest + gap, |i, j, out| {
            let (pi, pj) = (&self.poses[i], &self.poses[j as usize]);
            let a = &self.shapes[self.species[i] as usize];
            let b = &self.shapes[self.species[j as usize] as usize];
            if let Some(segs) = near_segments(a, pi, b, pj, Some(&self.pbox), gap)? {
                out.push((i as u32, j, segs));
            }
            Ok(())
        })
    }

    /// Calls `visit(i, j, out)` for every pair i < j of bodies whose origins the cell
    /// grid of `reach` puts near each other, in parallel over fixed chunks of i, and
    /// joins what the visits appended in order of i, then of j: the same bits for any
    /// thread count.
    fn sweep<T: Send>(
        &self,
        reach: f64,
        visit: impl Fn(usize, u32, &mut Vec<T>) -> Result<()> + Sync,
    ) -> Result<Vec<T>> {
        let mut grid = CellGrid::new(&self.pbox, reach);
        for (k, p) in self.poses.iter().enumerate() {
            grid.insert(k as u32, p.x, p.y);
        }
        let idx: Vec<usize> = (0..self.poses.len()).collect();
        let chunks: Vec<Result<Vec<T>>> = idx
            .par_chunks(CHUNK)
            .map(|chunk| {
                let mut out = Vec::new();
                let mut near = Vec::new();
                for &i in chunk {
                    let pi = &self.poses[i];
                    near.clear();
                    grid.any_near(pi.x, pi.y, |j| {
                        if j as usize > i {
                            near.push(j);
                        }
                        false
                    });
                    near.sort_unstable();
                    for &j in &near {
                        visit(i, j, &mut out)?;
                    }
                }
                Ok(out)
            })
            .collect();
        joined(chunks)
    }

    /// Appends the contact patches of bodies i < j to `out`, searched through the capsule
    /// hierarchies (`near` None) or among the segment pairs `near` alone.
    fn pair_contacts(
        &self,
        i: usize,
        j: u32,
        near: Option<&[(u32, u32)]>,
        out: &mut Vec<PairContact>,
    ) -> Result<()> {
        let (pi, pj) = (&self.poses[i], &self.poses[j as usize]);
        let a = &self.shapes[self.species[i] as usize];
        let b = &self.shapes[self.species[j as usize] as usize];
        let branch = self.pbox.wrap([pj.x - pi.x, pj.y - pi.y]);
        let found = match near {
            None => patches(a, pi, b, pj, Some(&self.pbox))?,
            Some(near) => patches_among(a, pi, b, pj, Some(&self.pbox), near)?,
        };
        out.extend(found.into_iter().map(|patch| PairContact {
            i: i as u32,
            j,
            branch,
            patch,
        }));
        Ok(())
    }

    /// Every contact patch of every touching pair, ordered by i, then by j.
    pub fn network(&self) -> Result<Vec<PairContact>> {
        let reach = 2.0
            * self
                .shapes
                .iter()
                .map(|s| s.bounding_radius())
                .fold(0.0, f64::max);
        self.sweep(reach, |i, j, out| self.pair_contacts(i, j, None, out))
    }
}

/// The pairs that can touch before some body has moved by half a skin: a Verlet list
/// for [`System::network_listed`]. Built from the cell grid with the exact outlines
/// (pairs within `skin` of each other, [`crate::geometry::within`]), it is rebuilt when
/// a body's fastest-moving point (|Δx| + R |Δθ|) has travelled more than `skin` / 2
/// since: two bodies that were `skin` apart cannot have met before. Near jamming the
/// bodies barely move, so most evaluations skip the broad phase and every non-touching
/// pair. The same bound holds segment by segment, so each pair also keeps the segment
/// pairs within `skin` ([`near_segments`]) and its contacts are searched among those
/// alone: the capsule hierarchy is walked once per build, not at every step.
#[derive(Debug, Clone, Default)]
pub struct PairList {
    skin: f64,
    pairs: Vec<(u32, u32)>,
    /// Pair k's segment pairs that can touch (see [`near_segments`]) are
    /// `segments[first[k]..first[k + 1]]`: the narrow phase skips the hierarchy walk.
    segments: Vec<NearPair>,
    first: Vec<u32>,
    /// Pair k's smallest segment distance at the build.
    closest: Vec<f64>,
    /// Pair k's [`contact_reach`].
    reach: Vec<f64>,
    anchor: Vec<Pose>,
    pbox: Option<PeriodicBox>,
    /// Lists built so far (for the benchmarks and tests).
    pub builds: u64,
}

impl PairList {
    /// An empty list with this skin (built at the first use).
    pub fn new(skin: f64) -> Self {
        PairList {
            skin,
            ..Default::default()
        }
    }

    /// How far each body's fastest point has moved since the build (|Δx| + R |Δθ|), or
    /// None when the list is stale: the box changed or some body moved beyond half the
    /// skin.
    fn moves(&self, sys: &System) -> Option<Vec<f64>> {
        if self.pbox != Some(sys.pbox) || self.anchor.len() != sys.poses.len() {
            return None;
        }
        let half = 0.5 * self.skin;
        let mut out = Vec::with_capacity(sys.poses.len());
        for ((p, q), &s) in sys.poses.iter().zip(&self.anchor).zip(sys.species) {
            let d = sys.pbox.wrap([p.x - q.x, p.y - q.y]);
            let r = sys.shapes[s as usize].bounding_radius();
            let m = norm(d[0], d[1]) + r * (p.angle - q.angle).abs();
            if m > half {
                return None;
            }
            out.push(m);
        }
        Some(out)
    }

    /// Rebuilds the list at `sys`'s poses.
    fn build(&mut self, sys: &System) -> Result<()> {
        let near = sys.pairs_within(self.skin)?;
        self.pairs.clear();
        self.segments.clear();
        self.first.clear();
        self.closest.clear();
        self.reach.clear();
        for (i, j, segs) in near {
            let a = &sys.shapes[sys.species[i as usize] as usize];
            let b = &sys.shapes[sys.species[j as usize] as usize];
            self.reach.push(contact_reach(a, b));
            self.pairs.push((i, j));
            self.first.push(self.segments.len() as u32);
            let d = segs
                .iter()
                .map(|s| s.distance)
                .fold(f64::INFINITY, f64::min);
            self.closest.push(d);
            self.segments.extend(segs);
        }
        self.first.push(self.segments.len() as u32);
        self.anchor = sys.poses.clone();
        self.pbox = Some(sys.pbox);
        self.builds += 1;
        Ok(())
    }
}

/// The parallel chunks' results in order, or the first error.
fn joined<T>(chunks: Vec<Result<Vec<T>>>) -> Result<Vec<T>> {
    let mut all = Vec::new();
    for c in chunks {
        all.extend(c?);
    }
    Ok(all)
}

/// Forces, torques and the observables of one network.
#[derive(Debug, Clone, PartialEq)]
pub struct Forces {
    /// Net force on each body.
    pub force: Vec<[f64; 2]>,
    /// Net torque on each body about its origin.
    pub torque: Vec<f64>,
    /// Elastic energy.
    pub energy: f64,
    /// Σ branch · force on j (the contact virial; pressure = virial / (2 A)).
    pub virial: f64,
    /// Σ |branch · force on j|: bounds the virial whatever its sign (nested concave
    /// contacts push centres together and count negative in `virial`).
    pub virial_abs: f64,
    /// Mean contact force magnitude (0 without contacts).
    pub mean_force: f64,
    /// Largest overlap depth.
    pub max_depth: f64,
    /// Largest normal stiffness of a contact (0 without contacts).
    pub max_stiffness: f64,
}

impl PairContact {
    /// The arms from i's and j's origins to the contact point, j's origin taken at its
    /// image near i (what tangential forces and lever arms are computed from).
    #[inline]
    pub(crate) fn arms(&self, poses: &[Pose]) -> ([f64; 2], [f64; 2]) {
        let pi = &poses[self.i as usize];
        let p = self.patch.point;
        let ai = [p[0] - pi.x, p[1] - pi.y];
        (ai, [ai[0] - self.branch[0], ai[1] - self.branch[1]])
    }
}

impl Forces {
    /// No forces on `n` bodies.
    fn zero(n: usize) -> Self {
        Forces {
            force: vec![[0.0; 2]; n],
            torque: vec![0.0; n],
            energy: 0.0,
            virial: 0.0,
            virial_abs: 0.0,
            mean_force: 0.0,
            max_depth: 0.0,
            max_stiffness: 0.0,
        }
    }

    /// Adds force `fj` on j (and −`fj` on i) and the torques `tij` on i and j, with its
    /// virial.
    fn add(&mut self, c: &PairContact, fj: [f64; 2], tij: [f64; 2]) {
        let (i, j) = (c.i as usize, c.j as usize);
        self.force[j][0] += fj[0];
        self.force[j][1] += fj[1];
        self.force[i][0] -= fj[0];
        self.force[i][1] -= fj[1];
        self.torque[i] += tij[0];
        self.torque[j] += tij[1];
        let w = c.branch[0] * fj[0] + c.branch[1] * fj[1];
        self.virial += w;
        self.virial_abs += w.abs();
    }

    /// Adds force `fj` on j at contact `c`'s point (and −`fj` on i) with the torques it
    /// exerts about each origin and its virial; returns i's arm to the contact point.
    pub(crate) fn apply(&mut self, c: &PairContact, poses: &[Pose], fj: [f64; 2]) -> [f64; 2] {
        let (ai, aj) = c.arms(poses);
        let tij = [
            -(ai[0] * fj[1] - ai[1] * fj[0]),
            aj[0] * fj[1] - aj[1] * fj[0],
        ];
        self.add(c, fj, tij);
        ai
    }
}

/// The elastic forces of `network` on `n` bodies at `poses` with stiffness `k`: each
/// patch's net force and torques (exact gradients of its energy) scaled by k.
pub fn elastic(network: &[PairContact], poses: &[Pose], k: f64) -> Forces {
    let mut f = Forces::zero(poses.len());
    let mut total = 0.0;
    for c in network {
        let p = &c.patch;
        f.add(
            c,
            [k * p.force[0], k * p.force[1]],
            [k * p.torque[0], k * p.torque[1]],
        );
        f.energy += k * p.energy;
        f.max_depth = f.max_depth.max(p.depth);
        f.max_stiffness = f.max_stiffness.max(k * p.stiffness);
        total += k * norm(p.force[0], p.force[1]);
    }
    if !network.is_empty() {
        f.mean_force = total / network.len() as f64;
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_disks_push_apart_with_hertz() {
        let s = [Shape::disk(0.5).unwrap()];
        let sys = System {
            shapes: &s,
            species: &[0, 0],
            poses: vec![Pose::new(1.0, 1.0, 0.0), Pose::new(1.9, 1.0, 0.0)],
            pbox: PeriodicBox::new(10.0, 10.0).unwrap(),
        };
        let net = sys.network().unwrap();
        assert_eq!(net.len(), 1);
        let f = elastic(&net, &sys.poses, 2.0);
        let want = 2.0 * 0.1f64.powf(1.5);
        assert!((f.force[1][0] - want).abs() < 1e-12 && (f.force[0][0] + want).abs() < 1e-12);
        assert!(f.torque.iter().all(|t| t.abs() < 1e-12));
        assert!((f.energy - 0.4 * 2.0 * 0.1f64.powf(2.5)).abs() < 1e-14);
        assert!((f.virial - 0.9 * want).abs() < 1e-12);
    }

    #[test]
    fn forces_balance_and_across_the_wrap() {
        let s = [Shape::sesp(2.0, std::f64::consts::PI, 0.1, None, 1.0, Some(1e-3)).unwrap()];
        let sys = System {
            shapes: &s,
            species: &[0, 0],
            poses: vec![Pose::new(0.2, 3.0, 0.0), Pose::new(9.95, 3.0, 0.0)],
            pbox: PeriodicBox::new(10.0, 10.0).unwrap(),
        };
        let net = sys.network().unwrap();
        assert!(!net.is_empty());
        let f = elastic(&net, &sys.poses, 1.0);
        assert!((f.force[0][0] + f.force[1][0]).abs() < 1e-12);
        assert!((f.force[0][1] + f.force[1][1]).abs() < 1e-12);
        // total torque about a common point vanishes: τ_i + τ_j + branch × F_j = 0
        let b = net[0].branch;
        let total = f.torque[0] + f.torque[1] + b[0] * f.force[1][1] - b[1] * f.force[1][0];
        assert!(total.abs() < 1e-12, "{total}");
    }
}
