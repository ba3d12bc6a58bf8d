//! From a frictionless contact network to rigid clusters and spanning: the analysis
//! that locates random loose packing.
//!
//! Each contact point is a bar (a pair touching at two points gives two bars). Bodies
//! with fewer than [`min_contacts`] bars (3 for disks, 4 otherwise) are rattlers,
//! removed iteratively since removing one may make its neighbours rattlers; the packing
//! protocol's rattler counts use the same rule. All-disk networks
//! play the (2, 3) game on the centres with one bar per touching pair (a frictionless
//! disk's rotation is decoupled from its contacts); others the (3, 3) body-bar game
//! (Tay's theorem). The largest cluster spans if it wraps the periodic box.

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

impl NetworkRigidity {
    /// Bodies in the largest cluster over all bodies (rattlers included).
    pub fn largest_fraction(&self) -> f64 {
        let n = self.rattler.len().max(1);
        self.game.cluster_sizes.first().copied().unwrap_or(0) as f64 / n as f64
    }

    /// Whether the largest cluster wraps the box along x or y.
    pub fn spans(&self) -> bool {
        self.wraps.first().is_some_and(|w| w[0] || w[1])
    }
}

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

/// Rigid clusters of the bodies `disk` lists (true for a disk) touching at `contacts`
/// (i, j, branch x_j − x_i), in contact order. All-disk networks play the (2, 3) game
/// with one bar per pair; rattlers follow [`min_contacts`] body by body.
pub fn analyse(
    disk: &[bool],
    contacts: &[(u32, u32, [f64; 2])],
    pbox: &PeriodicBox,
) -> Result<NetworkRigidity> {
    let n = disk.len();
    let disks = disk.iter().all(|&d| d);
    if let Some(c) = contacts
        .iter()
        .find(|c| c.0 as usize >= n || c.1 as usize >= n)
    {
        return Err(crate::error::SespError::invalid(
            "contacts",
            format!("({}, {})", c.0, c.1),
            format!("body indices below {n}"),
        ));
    }
    let mut list: Vec<(u32, u32, [f64; 2])> = contacts.to_vec();
    if disks {
        // one bar per touching pair, the first contact's branch
        let mut seen = std::collections::HashSet::new();
        list.retain(|c| seen.insert((c.0, c.1)));
    }
    let need: Vec<u32> = disk.iter().map(|&d| min_contacts(d)).collect();
    let pairs: Vec<(u32, u32)> = list.iter().map(|c| (c.0, c.1)).collect();
    let rattler = rattlers(&need, &pairs);
    let kept: Vec<&(u32, u32, [f64; 2])> = list
        .iter()
        .filter(|c| !rattler[c.0 as usize] && !rattler[c.1 as usize])
        .collect();
    let bars: Vec<[u32; 2]> = kept.iter().map(|c| [c.0, c.1]).collect();
    let branch: Vec<[f64; 2]> = kept.iter().map(|c| c.2).collect();
    let (k, l) = if disks { (2, 3) } else { (3, 3) };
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
        // a lone body with two contacts is a rattler, and so on down the chain
        let chain = [(0, 1, [1.0, 0.0]), (1, 2, [1.0, 0.0])];
        let r = analyse(&[true; 3], &chain, &pbox).unwrap();
        assert!(r.rattler.iter().all(|&x| x) && !r.spans());
    }
}
