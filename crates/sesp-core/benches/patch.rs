//! Criterion group `patch`: the elastic-foundation contact law on shallow overlaps
//! (surface distance between −0.01 and 0, the depths of a packing near jamming) for
//! n ∈ {0.5, 1, 2, 8, 50}, ψ ∈ {0, π}, at the search tolerance `pack` uses (1e-3); the
//! Hertz disk pair beside them. One element = one pair of placed shapes, every patch
//! of it (search, integration, assembly); the point contacts of the depth peaks
//! beside each, measured in the same run.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use sesp_core::geometry::{contacts, distance, patches, Pose, Shape};
use std::f64::consts::PI;
use std::hint::black_box;

/// Relative poses of b that overlap a by at most 0.01.
fn shallow(a: &Shape, count: usize, seed: u64) -> Vec<Pose> {
    let mut rng = Pcg64::seed_from_u64(seed);
    let reach = 2.0 * a.bounding_radius();
    let origin = Pose::default();
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let p = Pose::new(
            rng.random_range(-reach..reach),
            rng.random_range(-reach..reach),
            rng.random_range(0.0..2.0 * PI),
        );
        let d = distance(a, &origin, a, &p, None).unwrap();
        if (-0.01..0.0).contains(&d) {
            out.push(p);
        }
    }
    out
}

/// Contacts of a placed pair under one law.
type Count = fn(&Shape, &Pose, &Pose) -> usize;

fn count_patches(s: &Shape, origin: &Pose, p: &Pose) -> usize {
    patches(s, origin, s, p, None).unwrap().len()
}

fn count_points(s: &Shape, origin: &Pose, p: &Pose) -> usize {
    contacts(s, origin, s, p, None).unwrap().len()
}

fn bench_patch(c: &mut Criterion) {
    let mut g = c.benchmark_group("patch");
    let origin = Pose::default();
    let mut cases: Vec<(String, Shape)> = vec![("disk".into(), Shape::disk(0.5).unwrap())];
    for n in [0.5, 1.0, 2.0, 8.0, 50.0] {
        for (psi, label) in [(0.0, "0"), (PI, "pi")] {
            let s = Shape::sesp(n, psi, 0.1, None, 1.0, Some(1e-3)).unwrap();
            cases.push((format!("n={n}/psi={label}"), s));
        }
    }
    for (name, s) in &cases {
        let poses = shallow(s, 256, 1);
        g.throughput(Throughput::Elements(poses.len() as u64));
        // the point contacts of the peaks of the centre-line distance: the reference
        let laws: [(&str, Count); 2] = [("patches", count_patches), ("points", count_points)];
        for (law, count) in laws {
            g.bench_with_input(BenchmarkId::new(law, name), &poses, |b, poses| {
                b.iter(|| {
                    poses
                        .iter()
                        .map(|p| count(s, &origin, black_box(p)))
                        .sum::<usize>()
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench_patch);
criterion_main!(benches);
