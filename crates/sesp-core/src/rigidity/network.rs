//! From a contact network to rigid clusters and spanning: the analysis that locates
//! random loose packing.
//!
//! Each contact counts as the constraints it imposes: one bar along its normal, or two
//! for an extended contact (a face pressed on a face resists relative rotation too, and
//! nested arcs resist sliding along the arc; [`crate::geometry::Patch::bars`]). Bodies
//! held by fewer than [`min_contacts`] bars (3 for disks, 4 otherwise) are rattlers,
//! removed iteratively since removing one may make its neighbours rattlers; the packing
//! protocol's rattler counts use the same rule. All-disk networks play the (2, 3) game
//! on the centres with one bar per touching pair (a frictionless disk's rotation is
//! decoupled from its contacts); others the (3, 3) body-bar game (Tay's theorem). The
//! largest cluster spans if it wraps the periodic box.
//!
//! With friction (a sliding flag per contact) a contact that does not slide also holds
//! the relative motion at its point along the tangent: one more bar; a sliding one
//! only its normal bars. Tangential forces couple a disk's rotation, so frictional disks
//! are bodies like any other ((3, 3)), and a body with fewer than
//! [`MIN_FRICTIONAL_CONTACTS`] contacts is a rattler (one contact cannot balance it).

use super::matrix::{matrix_rigidity, FrameworkBar, MatrixRigidity};
use super::pebble::{pebble_game, PebbleGame};
use super::spanning::wrapping;
use crate::error::Result;
use crate::geometry::PeriodicBox;

/// Rigid clusters of one contact network.
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkRigidity {
    /// Per body: removed as a rattler before the game.
    pub rattler: Vec<bool>,
    /// The bars played (body pairs), after rattler removal.
    pub bars: Vec<[u32; 2]>,
    /// Minimum-image branch vector of each bar played.
    pub branch: Vec<[f64; 2]>,
    /// The pebble game on `bars`.
    pub game: PebbleGame,
    /// Per cluster: whether it wraps the box along x and along y.
    pub wraps: Vec<[bool; 2]>,
}

/// Bodies in the largest of `sizes` (largest first) over all `n` bodies.
fn largest(sizes: &[u64], n: usize) -> f64 {
    sizes.first().copied().unwrap_or(0) as f64 / n.max(1) as f64
}

/// Whether the largest cluster (the first of `wraps`) wraps the box along x or y.
fn first_wraps(wraps: &[[bool; 2]]) -> bool {
    wraps.first().is_some_and(|w| w[0] || w[1])
}

impl NetworkRigidity {
    /// Bodies in the largest cluster over all bodies (rattlers included).
    pub fn largest_fraction(&self) -> f64 {
        largest(&self.game.cluster_sizes, self.rattler.len())
    }

    /// Whether the largest cluster wraps the box along x or y.
    pub fn spans(&self) -> bool {
        first_wraps(&self.wraps)
    }
}

/// Fewest frictional contacts that can hold a body (force balance needs two).
pub const MIN_FRICTIONAL_CONTACTS: u32 = 2;

/// Fewest frictionless contacts that can hold a body: 3 for a disk (two translations;
/// its rotation is decoupled from normal forces), 4 for any other body (d + 1 for its
/// three degrees of freedom). The one rattler rule of the crate.
pub fn min_contacts(disk: bool) -> u32 {
    if disk {
        3
    } else {
        4
    }
}

/// Per body, the fewest contacts that hold it: [`MIN_FRICTIONAL_CONTACTS`] with
/// friction, else [`min_contacts`] (`disk` true for a disk).
pub fn needed_contacts(disk: &[bool], frictional: bool) -> Vec<u32> {
    disk.iter()
        .map(|&d| match frictional {
            true => MIN_FRICTIONAL_CONTACTS,
            false => min_contacts(d),
        })
        .collect()
}

/// Rattlers of a network: a body with fewer than `need[body]` contacts among the
/// remaining bodies is one, and removing it may make its neighbours rattlers.
pub fn rattlers(need: &[u32], pairs: &[(u32, u32)]) -> Vec<bool> {
    let n = need.len();
    let mut count = vec![0u32; n];
    let mut nbrs: Vec<Vec<u32>> = vec![Vec::new(); n];
    for &(i, j) in pairs {
        count[i as usize] += 1;
        count[j as usize] += 1;
        nbrs[i as usize].push(j);
        nbrs[j as usize].push(i);
    }
    let mut out = vec![false; n];
    let mut stack: Vec<usize> = (0..n).filter(|&i| count[i] < need[i]).collect();
    while let Some(i) = stack.pop() {
        if out[i] {
            continue;
        }
        out[i] = true;
        for &j in &nbrs[i] {
            let j = j as usize;
            count[j] -= 1;
            if !out[j] && count[j] < need[j] {
                stack.push(j);
            }
        }
    }
    out
}

/// Which of a contact's bars is played.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Bar {
    /// The (first) normal bar.
    Normal,
    /// An extended contact's second normal bar.
    Second,
    /// The tangential bar of a frictional contact that does not slide.
    Tangential,
}

/// One bar played: the contact it comes from and which of its bars.
type Played = (usize, Bar);

/// The bars a network plays. Frictionless all-disk networks keep one contact per pair
/// and are joints (returned `joints` true); then rattlers are removed (see the module
/// docs). Returns (joints, rattler per body, bars played).
fn select(
    disk: &[bool],
    contacts: &[ContactBar],
    sliding: Option<&[bool]>,
) -> Result<(bool, Vec<bool>, Vec<Played>)> {
    let n = disk.len();
    if let Some(c) = contacts
        .iter()
        .find(|c| c.i as usize >= n || c.j as usize >= n)
    {
        return Err(crate::error::SespError::invalid(
            "contacts",
            format!("({}, {})", c.i, c.j),
            format!("body indices below {n}"),
        ));
    }
    if let Some(s) = sliding {
        if s.len() != contacts.len() {
            return Err(crate::error::SespError::invalid(
                "sliding",
                format!("{} flags", s.len()),
                format!("one per contact ({})", contacts.len()),
            ));
        }
    }
    let joints = sliding.is_none() && disk.iter().all(|&d| d);
    let mut candidates: Vec<usize> = (0..contacts.len()).collect();
    if joints {
        // one bar per touching pair, the first contact's
        let mut seen = std::collections::HashSet::new();
        candidates.retain(|&c| seen.insert((contacts[c].i, contacts[c].j)));
    }
    let need = needed_contacts(disk, sliding.is_some());
    // frictionless bodies are held by bars, frictional ones by contacts
    let mut counted: Vec<(u32, u32)> = Vec::with_capacity(candidates.len());
    for &c in &candidates {
        let (i, j) = (contacts[c].i, contacts[c].j);
        counted.push((i, j));
        if sliding.is_none() && !joints && contacts[c].second.is_some() {
            counted.push((i, j));
        }
    }
    let rattler = rattlers(&need, &counted);
    candidates.retain(|&c| !rattler[contacts[c].i as usize] && !rattler[contacts[c].j as usize]);
    let mut played = Vec::with_capacity(candidates.len());
    for c in candidates {
        played.push((c, Bar::Normal));
        if !joints && contacts[c].second.is_some() {
            played.push((c, Bar::Second));
        }
        if sliding.is_some_and(|s| !s[c]) {
            played.push((c, Bar::Tangential));
        }
    }
    Ok((joints, rattler, played))
}

/// Rigid clusters of the bodies `disk` lists (true for a disk) touching at `contacts`
/// (i, j, branch x_j − x_i), one bar each, in contact order, frictionless. All-disk
/// networks play the (2, 3) game with one bar per pair; rattlers follow
/// [`min_contacts`] body by body.
pub fn analyse(
    disk: &[bool],
    contacts: &[(u32, u32, [f64; 2])],
    pbox: &PeriodicBox,
) -> Result<NetworkRigidity> {
    analyse_frictional(disk, contacts, None, pbox)
}

/// [`analyse`] with friction where `sliding` is given (one flag per contact): a
/// contact that does not slide is two bars, a sliding one one bar, every body (disks
/// too) plays the (3, 3) game, and rattlers have fewer than
/// [`MIN_FRICTIONAL_CONTACTS`] contacts. `None` is the frictionless analysis.
pub fn analyse_frictional(
    disk: &[bool],
    contacts: &[(u32, u32, [f64; 2])],
    sliding: Option<&[bool]>,
    pbox: &PeriodicBox,
) -> Result<NetworkRigidity> {
    let bars: Vec<ContactBar> = contacts
        .iter()
        .map(|&(i, j, branch)| ContactBar::point_like(i, j, branch))
        .collect();
    analyse_contacts(disk, &bars, sliding, pbox)
}

/// [`analyse_frictional`] on contacts that say how many bars they count as
/// ([`ContactBar::second`]); their points and normals are not used by the game.
pub fn analyse_contacts(
    disk: &[bool],
    contacts: &[ContactBar],
    sliding: Option<&[bool]>,
    pbox: &PeriodicBox,
) -> Result<NetworkRigidity> {
    let n = disk.len();
    let (joints, rattler, played) = select(disk, contacts, sliding)?;
    let bars: Vec<[u32; 2]> = played
        .iter()
        .map(|&(c, _)| [contacts[c].i, contacts[c].j])
        .collect();
    let branch: Vec<[f64; 2]> = played.iter().map(|&(c, _)| contacts[c].branch).collect();
    let (k, l) = if joints { (2, 3) } else { (3, 3) };
    let game = pebble_game(n, &bars, k, l)?;
    let wraps = wrapping(n, &bars, &branch, &game.bar_cluster, pbox)?;
    Ok(NetworkRigidity {
        rattler,
        bars,
        branch,
        game,
        wraps,
    })
}

/// One contact with its geometry, for the rigidity matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactBar {
    /// The two bodies.
    pub i: u32,
    /// See `i`.
    pub j: u32,
    /// x_j − x_i at the minimum image.
    pub branch: [f64; 2],
    /// The contact point (anywhere in the plane; taken at the minimum image from i).
    pub point: [f64; 2],
    /// The contact normal (either sign).
    pub normal: [f64; 2],
    /// An extended contact's second bar (point, normal): it then counts as two bars.
    pub second: Option<([f64; 2], [f64; 2])>,
}

impl ContactBar {
    /// A contact of one bar whose geometry is not needed (the pebble game).
    pub fn point_like(i: u32, j: u32, branch: [f64; 2]) -> Self {
        ContactBar {
            i,
            j,
            branch,
            point: [0.0; 2],
            normal: [1.0, 0.0],
            second: None,
        }
    }
}

/// [`analyse_contacts`] by the rigidity matrix instead of the pebble game (see
/// [`super::matrix`]): the same rattlers and bars, each bar along its normal at its
/// point; disks as joints at their centres, bars along the branch vector.
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixNetwork {
    /// Per body: removed as a rattler.
    pub rattler: Vec<bool>,
    /// The bars used (body pairs), after rattler removal.
    pub bars: Vec<[u32; 2]>,
    /// The rank, zero modes and clusters.
    pub matrix: MatrixRigidity,
    /// Per cluster: whether it wraps the box along x and along y.
    pub wraps: Vec<[bool; 2]>,
}

impl MatrixNetwork {
    /// Bodies in the largest cluster over all bodies (rattlers included).
    pub fn largest_fraction(&self) -> f64 {
        largest(&self.matrix.cluster_sizes, self.rattler.len())
    }

    /// Whether the largest cluster wraps the box along x or y.
    pub fn spans(&self) -> bool {
        first_wraps(&self.wraps)
    }
}

/// Rigid clusters of a network by the rank of its rigidity matrix; `centres` are the
/// bodies' reference points (any point fixed in each body), `tol` the relative
/// singular value below which a mode counts as zero, `sliding` as in
/// [`analyse_frictional`] (a tangential bar acts along the tangent at the point).
pub fn analyse_matrix(
    disk: &[bool],
    centres: &[[f64; 2]],
    contacts: &[ContactBar],
    sliding: Option<&[bool]>,
    pbox: &PeriodicBox,
    tol: f64,
) -> Result<MatrixNetwork> {
    let n = disk.len();
    if centres.len() != n {
        return Err(crate::error::SespError::invalid(
            "centres",
            format!("{} rows", centres.len()),
            format!("one per body ({n})"),
        ));
    }
    let (joints, rattler, played) = select(disk, contacts, sliding)?;
    let mut fbars = Vec::with_capacity(played.len());
    for &(k, bar) in &played {
        let c = &contacts[k];
        let (point, normal) = match (bar, c.second) {
            (Bar::Second, Some(second)) => second,
            _ => (c.point, c.normal),
        };
        let v = if joints { c.branch } else { normal };
        let len = v[0].hypot(v[1]);
        let mut dir = [v[0] / len, v[1] / len];
        if bar == Bar::Tangential {
            dir = [-dir[1], dir[0]];
        }
        let ci = centres[c.i as usize];
        fbars.push(FrameworkBar {
            i: c.i,
            j: c.j,
            normal: dir,
            arm: pbox.wrap([point[0] - ci[0], point[1] - ci[1]]),
            branch: c.branch,
        });
    }
    let matrix = matrix_rigidity(n, joints, &fbars, tol)?;
    let bars: Vec<[u32; 2]> = fbars.iter().map(|b| [b.i, b.j]).collect();
    let branch: Vec<[f64; 2]> = fbars.iter().map(|b| b.branch).collect();
    let wraps = wrapping(n, &bars, &branch, &matrix.bar_cluster, pbox)?;
    Ok(MatrixNetwork {
        rattler,
        bars,
        matrix,
        wraps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_triangulated_strip_around_the_box_spans() {
        // Triangular lattice 6 × 4 in a 6 × (4·√3/2) box, every nearest-neighbour bar:
        // rigid (2, 3) and wrapping both ways; with one row of bars missing it is not.
        let (w, h) = (6usize, 4usize);
        let dy = 3f64.sqrt() / 2.0;
        let pbox = PeriodicBox::new(w as f64, h as f64 * dy).unwrap();
        let id = |x: usize, y: usize| ((y % h) * w + (x % w)) as u32;
        let mut c = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let shift = if y % 2 == 0 { 0 } else { 1 };
                c.push((id(x, y), id(x + 1, y), [1.0, 0.0]));
                c.push((id(x, y), id(x + shift, y + 1), [0.5, dy]));
                c.push((id(x, y), id(x + shift + w - 1, y + 1), [-0.5, dy]));
            }
        }
        let r = analyse(&vec![true; w * h], &c, &pbox).unwrap();
        assert!(r.rattler.iter().all(|&x| !x));
        assert_eq!(r.largest_fraction(), 1.0);
        assert!(r.spans() && r.wraps[0] == [true, true]);
        // the rigidity matrix agrees: on the torus only the two translations are free
        let centres: Vec<[f64; 2]> = (0..w * h)
            .map(|k| {
                let (x, y) = (k % w, k / w);
                let shift = if y % 2 == 0 { 0.0 } else { 0.5 };
                [x as f64 + shift, y as f64 * dy]
            })
            .collect();
        let geo: Vec<ContactBar> = c
            .iter()
            .map(|&(i, j, b)| {
                let p = centres[i as usize];
                ContactBar {
                    i,
                    j,
                    branch: b,
                    point: [p[0] + b[0] / 2.0, p[1] + b[1] / 2.0],
                    normal: b,
                    second: None,
                }
            })
            .collect();
        let m = analyse_matrix(&vec![true; w * h], &centres, &geo, None, &pbox, 1e-9).unwrap();
        assert_eq!(m.matrix.floppy_modes, 2);
        assert_eq!(m.matrix.cluster_sizes, vec![(w * h) as u64]);
        assert_eq!(m.wraps[0], [true, true]);
        // a lone body with two contacts is a rattler, and so on down the chain
        let chain = [(0, 1, [1.0, 0.0]), (1, 2, [1.0, 0.0])];
        let r = analyse(&[true; 3], &chain, &pbox).unwrap();
        assert!(r.rattler.iter().all(|&x| x) && !r.spans());
    }

    #[test]
    fn frictional_triangle_of_disks_is_rigid_until_a_contact_slides() {
        // Three disks of radius 0.5 touching pairwise. Frictionless they are a (2, 3)
        // triangle of joints. With friction each stuck contact is a hinge (two bars):
        // three hinged bodies in a triangle are rigid (6 bars, (3, 3)); one sliding
        // contact leaves five bars and a mechanism, by the count and by the matrix.
        let pbox = PeriodicBox::new(10.0, 10.0).unwrap();
        let h = 3f64.sqrt() / 2.0;
        let c = [[1.0, 1.0], [2.0, 1.0], [1.5, 1.0 + h]];
        let pairs = [(0u32, 1u32), (1, 2), (0, 2)];
        let contacts: Vec<(u32, u32, [f64; 2])> = pairs
            .iter()
            .map(|&(i, j)| {
                let (a, b) = (c[i as usize], c[j as usize]);
                (i, j, [b[0] - a[0], b[1] - a[1]])
            })
            .collect();
        let geo: Vec<ContactBar> = contacts
            .iter()
            .map(|&(i, j, b)| {
                let a = c[i as usize];
                ContactBar {
                    i,
                    j,
                    branch: b,
                    point: [a[0] + b[0] / 2.0, a[1] + b[1] / 2.0],
                    normal: b,
                    second: None,
                }
            })
            .collect();
        let disks = [true; 3];
        let free = analyse(&disks, &contacts, &pbox).unwrap();
        assert!(free.rattler.iter().all(|&r| r)); // 2 contacts < 3: frictionless rattlers
        let stuck = [false; 3];
        let r = analyse_frictional(&disks, &contacts, Some(&stuck), &pbox).unwrap();
        assert!(r.rattler.iter().all(|&x| !x));
        assert_eq!((r.bars.len(), r.game.floppy_modes), (6, 3));
        assert_eq!(r.game.cluster_sizes, vec![3]);
        let m = analyse_matrix(&disks, &c, &geo, Some(&stuck), &pbox, 1e-9).unwrap();
        assert_eq!(
            (m.matrix.rank, m.matrix.cluster_sizes.clone()),
            (6, vec![3])
        );
        let slip = [false, true, false];
        let r = analyse_frictional(&disks, &contacts, Some(&slip), &pbox).unwrap();
        assert_eq!((r.bars.len(), r.game.floppy_modes), (5, 4));
        assert!(r.game.cluster_sizes.is_empty());
        let m = analyse_matrix(&disks, &c, &geo, Some(&slip), &pbox, 1e-9).unwrap();
        assert_eq!((m.matrix.rank, m.matrix.floppy_modes), (5, 4));
        assert!(analyse_frictional(&disks, &contacts, Some(&[false]), &pbox).is_err());
    }
}
