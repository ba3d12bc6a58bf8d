//! The Verlet pair list changes nothing: along random walks of overlapping bodies, the
//! listed network (contacts searched among each pair's kept segment pairs) is the plain
//! one (contacts searched through the capsule hierarchies), contact for contact, bit for
//! bit, in the same order.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sesp_core::dynamics::{PairList, System};
use sesp_core::geometry::{PeriodicBox, Pose, Shape};
use std::f64::consts::PI;

fn walk(shapes: &[Shape], species: Vec<u32>, side: f64, step: f64, skin: f64, steps: usize) -> u64 {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let n = species.len();
    let poses: Vec<Pose> = (0..n)
        .map(|_| {
            Pose::new(
                rng.random_range(0.0..side),
                rng.random_range(0.0..side),
                rng.random_range(0.0..2.0 * PI),
            )
        })
        .collect();
    let mut sys = System {
        shapes,
        species: &species,
        poses,
        pbox: PeriodicBox::new(side, side).unwrap(),
    };
    let mut list = PairList::new(skin);
    let mut touching = 0;
    for _ in 0..steps {
        let plain = sys.network().unwrap();
        let listed = sys.network_listed(&mut list).unwrap();
        assert_eq!(plain, listed);
        touching += plain.len();
        for p in sys.poses.iter_mut() {
            let (x, y) = (
                (p.x + rng.random_range(-step..step)).rem_euclid(side),
                (p.y + rng.random_range(-step..step)).rem_euclid(side),
            );
            *p = Pose::new(x, y, p.angle + rng.random_range(-step..step));
        }
    }
    assert!(touching > steps, "the walk must meet contacts ({touching})");
    list.builds
}

#[test]
fn semicircles_cusps_and_disks_keep_their_contacts() {
    let semi = Shape::sesp(2.0, PI, 0.2, None, 1.0, Some(1e-3)).unwrap();
    let cusp = Shape::sesp(0.5, 1.0, 0.1, None, 1.0, Some(1e-3)).unwrap();
    let disk = Shape::disk(0.4).unwrap();
    // a closed ring with corners: long nested overlaps, many segment pairs per contact
    let ring = Shape::sesp(8.0, 0.0, 0.1, None, 1.0, Some(1e-3)).unwrap();
    let shapes = [semi, cusp, disk, ring];
    let species: Vec<u32> = (0..40).map(|k| k % 4).collect();
    // random steps of 0.002 against a skin of 0.1: a handful of rebuilds in 300 steps
    let builds = walk(&shapes, species.clone(), 5.7, 0.002, 0.1, 300);
    assert!((2..100).contains(&builds), "{builds} builds");
    // steps beyond the skin: rebuilt every time, still the same contacts
    let builds = walk(&shapes, species, 5.7, 0.2, 0.1, 60);
    assert_eq!(builds, 60);
}
