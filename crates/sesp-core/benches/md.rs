//! Criterion group `md`: one contact-network + Hertz force evaluation of bidisperse
//! disks (1:1.4) and of semicircles (n = 2, ψ = π, t = 0.2) affinely compressed from a
//! random dispersion to φ = 0.8 (disks) / 0.35 (semicircles), N ∈ {100, 500, 2000, 10⁴}.
//! Semicircles are sampled at the packing's default search tolerance (1e-3), as `pack`
//! runs them; their contacts are placed on the exact curve. `*_listed`: the same
//! evaluation through the relaxation's pair list, built (a step between rebuilds).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sesp_core::dynamics::{elastic, PairList, System};
use sesp_core::geometry::{PeriodicBox, Pose, Shape};
use sesp_core::sampling::streams::Unwatched;
use sesp_core::sampling::{rsa, RsaSpec};
use std::f64::consts::PI;

/// A dispersion at φ = 0.1 squeezed affinely to `phi` (overlapping, as mid-compression).
fn squeezed(shapes: &[Shape], counts: Vec<u64>, phi: f64) -> (Vec<u32>, Vec<Pose>, PeriodicBox) {
    let area: f64 = counts
        .iter()
        .zip(shapes)
        .map(|(&k, s)| k as f64 * s.area())
        .sum();
    let side = (area / 0.1).sqrt();
    let bx = PeriodicBox::new(side, side).unwrap();
    let spec = RsaSpec {
        target_fraction: None,
        max_failures: 1_000_000,
        max_attempts: None,
        seed: 1,
        counts: Some(counts),
    };
    let r = rsa(shapes, &bx, &spec, &mut Unwatched).unwrap();
    let s = (0.1 / phi).sqrt();
    let poses = r
        .poses
        .iter()
        .map(|p| Pose::new(p.x * s, p.y * s, p.angle))
        .collect();
    (
        r.species,
        poses,
        PeriodicBox::new(side * s, side * s).unwrap(),
    )
}

fn bench_md(c: &mut Criterion) {
    let mut g = c.benchmark_group("md");
    g.sample_size(10);
    let disks = [Shape::disk(0.5).unwrap(), Shape::disk(0.7).unwrap()];
    let semi = [Shape::sesp(2.0, PI, 0.2, None, 1.0, Some(1e-3)).unwrap()];
    for n in [100u64, 500, 2000, 10_000] {
        for (label, shapes, counts, phi) in [
            ("disks", &disks[..], vec![n / 2, n - n / 2], 0.8),
            ("semicircles", &semi[..], vec![n], 0.35),
        ] {
            let (species, poses, pbox) = squeezed(shapes, counts, phi);
            let sys = System {
                shapes,
                species: &species,
                poses,
                pbox,
            };
            g.throughput(Throughput::Elements(n));
            g.bench_with_input(BenchmarkId::new(label, format!("n={n}")), &sys, |b, sys| {
                b.iter(|| elastic(&sys.network().unwrap(), &sys.poses, 1.0))
            });
            // A relaxation step: the pair list (and each pair's segment pairs) built,
            // as between rebuilds (the relaxation's skin: 5 × 0.05 × thinnest thickness).
            let thin = shapes
                .iter()
                .map(|s| s.thickness())
                .fold(f64::INFINITY, f64::min);
            let mut list = PairList::new(0.25 * thin);
            sys.network_listed(&mut list).unwrap();
            let id = BenchmarkId::new(format!("{label}_listed"), format!("n={n}"));
            g.bench_with_input(id, &sys, |b, sys| {
                b.iter(|| elastic(&sys.network_listed(&mut list).unwrap(), &sys.poses, 1.0))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench_md);
criterion_main!(benches);
