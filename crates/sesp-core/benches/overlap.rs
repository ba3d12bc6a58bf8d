//! Criterion group `overlap`: near-contact pair tests for n ∈ {0.5, 2, 8}, ψ ∈ {0, π}
//! at the default tolerance. Near-contact poses are where the narrow phase works
//! hardest (far pairs leave at the bounding-circle test).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use sesp_core::geometry::{distance, overlaps, Pose, Shape};
use std::f64::consts::PI;
use std::hint::black_box;

/// Relative poses of b whose surface distance to a is within ±0.05.
fn near_contact(a: &Shape, count: usize, seed: u64) -> Vec<Pose> {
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
        if distance(a, &origin, a, &p, None).unwrap().abs() < 0.05 {
            out.push(p);
        }
    }
    out
}

fn bench_overlap(c: &mut Criterion) {
    let mut g = c.benchmark_group("overlap");
    for n in [0.5, 2.0, 8.0] {
        for (psi, label) in [(0.0, "0"), (PI, "pi")] {
            let s = Shape::sesp(n, psi, 0.1, None, 1.0, None).unwrap();
            let poses = near_contact(&s, 1024, 1);
            let origin = Pose::default();
            g.throughput(Throughput::Elements(poses.len() as u64));
            g.bench_with_input(
                BenchmarkId::new(format!("n={n}"), format!("psi={label}")),
                &poses,
                |b, poses| {
                    b.iter(|| {
                        poses
                            .iter()
                            .filter(|p| overlaps(&s, &origin, &s, black_box(p), None).unwrap())
                            .count()
                    })
                },
            );
        }
    }
    g.finish();
}

criterion_group!(benches, bench_overlap);
criterion_main!(benches);
