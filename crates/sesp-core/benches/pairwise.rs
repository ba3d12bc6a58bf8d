//! Criterion group `pairwise`: placements per second of the pair Monte Carlo on one
//! thread, n = 2, ψ = π (the target shape) and n = 0.5, ψ = 0, default tolerance.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sesp_core::geometry::Shape;
use sesp_core::sampling::streams::Unwatched;
use sesp_core::sampling::{pairwise, Keep, PairwiseSpec, Sampler};
use std::f64::consts::PI;

fn bench_pairwise(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("pairwise");
    g.sample_size(10);
    for (n, psi, label) in [(2.0, PI, "n=2/psi=pi"), (0.5, 0.0, "n=0.5/psi=0")] {
        let s = Shape::sesp(n, psi, 0.1, None, 1.0, None).unwrap();
        for sampler in [Sampler::Random, Sampler::Stratified] {
            let spec = PairwiseSpec {
                samples: 1 << 17,
                seed: 1,
                half_width: None,
                keep: Keep::None,
                sampler,
            };
            g.throughput(Throughput::Elements(spec.samples));
            g.bench_with_input(
                BenchmarkId::new(label, format!("{sampler:?}")),
                &spec,
                |bch, spec| {
                    bch.iter(|| pool.install(|| pairwise(&s, &s, spec, &mut Unwatched).unwrap()))
                },
            );
        }
    }
    g.finish();
}

criterion_group!(benches, bench_pairwise);
criterion_main!(benches);
