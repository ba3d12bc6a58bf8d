//! Pairwise Monte Carlo: particle a fixed at the origin, particle b placed at random.
//!
//! b's origin is uniform in the square [−h, h]² and its angle uniform in [0, 2π), all in
//! a's body frame. The fraction of placements that overlap, times the sampled volume's
//! area (2h)², is the excluded area A_ex = ∫ overlap(x, y, Δθ) dx dy dΔθ / 2π. Every
//! overlapping placement has |(x, y)| below the sum of the two bounding radii, so any h
//! at least that large gives the same A_ex; larger h only wastes samples.
//!
//! Samples are drawn in chunks of [`CHUNK`] from per-chunk streams
//! ([`super::streams`]), so the result is the same for any thread count. Counts by
//! relative angle and by distance are always gathered in fine histograms (cheap), so
//! A_ex(Δθ) and the radial profile need no table of samples.

use super::streams::{stream, Monitor};
use crate::error::{Result, SespError};
use crate::geometry::{overlaps_relative, Pose, Shape};
use rand::Rng;
use rayon::prelude::*;
use std::f64::consts::TAU;
use std::str::FromStr;

/// Samples per chunk: one random stream each, and for the stratified sampler one full
/// 16 × 16 × 16 grid of strata in (x, y, Δθ).
pub const CHUNK: u64 = 4096;
/// Strata per axis of a stratified chunk (16³ = [`CHUNK`]).
const STRATA: u64 = 16;
/// Chunks run between two calls of the monitor (≈ 0.1–0.3 s of work on one core).
const BATCH: u64 = 64;
/// Fine bins in Δθ over [0, 2π); coarser binnings are exact sums of these.
pub const ANGLE_BINS: usize = 720;
/// Fine bins in centre distance over [0, reach), reach = sum of the bounding radii.
pub const RADIUS_BINS: usize = 960;
/// Largest half-width of the sampled square in units of the reach (the sum of the
/// bounding radii): a placement overlaps with probability ≈ A_ex / (2h)², 1e-6 of
/// A_ex / reach² here, so a larger square only wastes samples (issue #31:
/// `half_width=1e300` gave A_ex = NaN without an error).
pub const MAX_HALF_WIDTH: f64 = 1e3;
/// Fewest full chunks for a stratified run: its error comes from the spread of the
/// chunk estimates, which needs a handful of them.
pub const MIN_STRATIFIED_CHUNKS: u64 = 8;

/// Which samples a run returns (the counts and histograms are always kept).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Keep {
    /// No samples: only the excluded area and the histograms.
    None,
    /// The placements that do not overlap (the SODA plot's points).
    Allowed,
    /// Every placement, with its verdict.
    All,
}

impl FromStr for Keep {
    type Err = SespError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "none" => Ok(Keep::None),
            "allowed" => Ok(Keep::Allowed),
            "all" => Ok(Keep::All),
            _ => Err(SespError::invalid(
                "keep",
                format!("{s:?}"),
                "one of \"allowed\", \"all\", \"none\"",
            )),
        }
    }
}

/// How placements are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampler {
    /// Independent uniform placements; binomial error bars.
    Random,
    /// One jittered placement in each of 16³ strata of (x, y, Δθ) per chunk; the error
    /// bar is the spread of the chunk estimates. The overlap indicator jumps only on a
    /// surface, so stratifying cancels most of the binomial noise.
    Stratified,
}

impl FromStr for Sampler {
    type Err = SespError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "random" => Ok(Sampler::Random),
            "stratified" => Ok(Sampler::Stratified),
            _ => Err(SespError::invalid(
                "sampler",
                format!("{s:?}"),
                "one of \"random\", \"stratified\"",
            )),
        }
    }
}

/// What to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairwiseSpec {
    /// Number of placements (> 0).
    pub samples: u64,
    /// Seed of the run's random streams.
    pub seed: u64,
    /// Half-side h of the sampled square; `None` takes the sum of the bounding radii.
    pub half_width: Option<f64>,
    /// Which samples to return.
    pub keep: Keep,
    /// How placements are drawn.
    pub sampler: Sampler,
}

/// The outcome of a pairwise run.
#[derive(Debug, Clone, PartialEq)]
pub struct Pairwise {
    /// Placements made.
    pub samples: u64,
    /// Placements that overlapped.
    pub overlaps: u64,
    /// Half-side h of the sampled square.
    pub half_width: f64,
    /// Sum of the bounding radii: no placement farther than this overlaps.
    pub reach: f64,
    /// The sampler used.
    pub sampler: Sampler,
    /// The full chunks' overlap counts, summed as they come (the stratified error
    /// bar): nothing is kept per chunk, so a run's memory does not grow with its size.
    pub chunk_stats: ChunkStats,
    /// `[placements, overlaps]` per Δθ bin ([`ANGLE_BINS`] over [0, 2π)).
    pub angle_counts: Vec<[u64; 2]>,
    /// `[placements, overlaps]` per distance bin ([`RADIUS_BINS`] over [0, reach)).
    pub radius_counts: Vec<[u64; 2]>,
    /// The kept samples (b's origin and Δθ in a's frame, and the verdict).
    pub x: Vec<f64>,
    /// See `x`.
    pub y: Vec<f64>,
    /// See `x`; in [0, 2π).
    pub dtheta: Vec<f64>,
    /// See `x`.
    pub overlap: Vec<bool>,
}

impl Pairwise {
    /// Area of the sampled square, (2h)².
    pub fn square_area(&self) -> f64 {
        4.0 * self.half_width * self.half_width
    }

    /// The excluded area: overlap fraction × (2h)².
    pub fn excluded_area(&self) -> f64 {
        self.square_area() * self.overlaps as f64 / self.samples as f64
    }

    /// Standard error of [`Self::excluded_area`]: binomial for the random sampler; for
    /// the stratified one the spread of the full chunks' counts plus the binomial error
    /// of the (random) remainder.
    pub fn excluded_area_stderr(&self) -> f64 {
        let n = self.samples as f64;
        let p = self.overlaps as f64 / n;
        let var_count = match self.sampler {
            Sampler::Random => n * p * (1.0 - p),
            Sampler::Stratified => {
                let k = self.chunk_stats.chunks as f64;
                let rest = n - k * CHUNK as f64;
                self.chunk_stats.var_sum() + rest * p * (1.0 - p)
            }
        };
        self.square_area() * var_count.sqrt() / n
    }
}

/// Running sums of the full chunks' overlap counts c_k: their number, Σ c_k and
/// Σ c_k², exact integers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ChunkStats {
    /// Full chunks.
    pub chunks: u64,
    /// Σ c_k.
    pub sum: u64,
    /// Σ c_k².
    pub sum_sq: u128,
}

impl ChunkStats {
    /// Adds one full chunk's count.
    pub fn add(&mut self, c: u64) {
        self.chunks += 1;
        self.sum += c;
        self.sum_sq += c as u128 * c as u128;
    }

    /// k × the sample variance of the chunk counts, k s² = (k Σc² − (Σc)²) / (k − 1),
    /// from the exact integer sums (no cancellation); NaN below two chunks.
    pub fn var_sum(&self) -> f64 {
        let k = self.chunks as u128;
        if k < 2 {
            return f64::NAN;
        }
        let sum = self.sum as u128;
        // k Σc² ≥ (Σc)² (Cauchy–Schwarz); both below 2^64 · 2^64 · 4096² ≪ 2^128
        let spread = k * self.sum_sq - sum * sum;
        spread as f64 / (k - 1) as f64
    }
}

/// One chunk's counts and kept samples.
struct ChunkOut {
    overlaps: u64,
    angle: Vec<[u64; 2]>,
    radius: Vec<[u64; 2]>,
    x: Vec<f64>,
    y: Vec<f64>,
    dtheta: Vec<f64>,
    overlap: Vec<bool>,
}

/// Runs the pairwise Monte Carlo of b around a; `monitor` hears `(placements done,
/// total, A_ex so far)` between batches of chunks and can stop the run, which then
/// returns [`SespError::Interrupted`].
pub fn pairwise(
    a: &Shape,
    b: &Shape,
    spec: &PairwiseSpec,
    monitor: &mut dyn Monitor,
) -> Result<Pairwise> {
    if spec.samples == 0 {
        return Err(SespError::invalid("samples", 0, "an integer >= 1"));
    }
    let reach = a.bounding_radius() + b.bounding_radius();
    let h = match spec.half_width {
        None => reach,
        Some(h) if h.is_finite() && h >= reach && h <= MAX_HALF_WIDTH * reach => h,
        Some(h) => {
            return Err(SespError::invalid(
                "half_width",
                crate::error::num(h),
                format!(
                    "{reach} <= half_width <= {} (at least the sum of the bounding radii, \
                     so that every overlapping placement lies in the sampled square; at \
                     most {MAX_HALF_WIDTH:.0e} times it, beyond which hardly a placement \
                     overlaps and A_ex = (2h)² × 0 / n is 0 ± 0, or NaN once (2h)² \
                     overflows)",
                    MAX_HALF_WIDTH * reach
                ),
            ))
        }
    };
    let full = spec.samples / CHUNK;
    if spec.sampler == Sampler::Stratified && full < MIN_STRATIFIED_CHUNKS {
        return Err(SespError::invalid(
            "samples",
            spec.samples,
            format!(
                "samples >= {} for sampler=\"stratified\" ({} chunks of {CHUNK})",
                MIN_STRATIFIED_CHUNKS * CHUNK,
                MIN_STRATIFIED_CHUNKS
            ),
        ));
    }
    let chunks = spec.samples.div_ceil(CHUNK);
    let mut out = Pairwise {
        samples: spec.samples,
        overlaps: 0,
        half_width: h,
        reach,
        sampler: spec.sampler,
        chunk_stats: ChunkStats::default(),
        angle_counts: vec![[0; 2]; ANGLE_BINS],
        radius_counts: vec![[0; 2]; RADIUS_BINS],
        x: Vec::new(),
        y: Vec::new(),
        dtheta: Vec::new(),
        overlap: Vec::new(),
    };
    // Kept samples are the only part that grows with the run: at most every sample,
    // checked against what is left before the first one is drawn (with the caller's
    // copy of the table), and reserved fallibly as they come.
    if spec.keep != Keep::None {
        let what = match spec.keep {
            Keep::All => "the samples kept with keep=\"all\" (and the table made of them)",
            _ => {
                "the samples kept with keep=\"allowed\", at most all of them (and the \
                  table made of them); keep=\"none\" keeps none"
            }
        };
        crate::memory::check(
            "samples",
            spec.samples,
            spec.samples as f64,
            2.0 * KEPT_BYTES as f64,
            what,
        )?;
        if spec.keep == Keep::All {
            let n = usize::try_from(spec.samples).unwrap_or(usize::MAX);
            reserve_kept(&mut out, n, spec.samples)?;
        }
    }
    let mut start = 0;
    while start < chunks {
        let end = (start + BATCH).min(chunks);
        let batch: Vec<ChunkOut> = (start..end)
            .into_par_iter()
            .map(|k| {
                let len = CHUNK.min(spec.samples - k * CHUNK);
                run_chunk(a, b, spec, h, reach, k, len)
            })
            .collect();
        let fresh: usize = batch.iter().map(|c| c.x.len()).sum();
        reserve_kept(&mut out, fresh, spec.samples)?;
        for (k, c) in (start..end).zip(batch) {
            out.overlaps += c.overlaps;
            if k < full {
                out.chunk_stats.add(c.overlaps);
            }
            for (t, s) in out.angle_counts.iter_mut().zip(&c.angle) {
                t[0] += s[0];
                t[1] += s[1];
            }
            for (t, s) in out.radius_counts.iter_mut().zip(&c.radius) {
                t[0] += s[0];
                t[1] += s[1];
            }
            out.x.extend_from_slice(&c.x);
            out.y.extend_from_slice(&c.y);
            out.dtheta.extend_from_slice(&c.dtheta);
            out.overlap.extend_from_slice(&c.overlap);
        }
        start = end;
        let done = (start * CHUNK).min(spec.samples);
        let estimate = out.square_area() * out.overlaps as f64 / done as f64;
        if !monitor.update(done, spec.samples, estimate) {
            return Err(SespError::Interrupted);
        }
    }
    Ok(out)
}

/// Bytes of one kept sample: x, y, Δθ and the verdict.
pub const KEPT_BYTES: usize = 3 * std::mem::size_of::<f64>() + std::mem::size_of::<bool>();

/// Room for `n` more kept samples, or an error on `samples` if the allocator refuses.
fn reserve_kept(out: &mut Pairwise, n: usize, samples: u64) -> Result<()> {
    let what = "the kept samples";
    crate::memory::reserve(&mut out.x, n, "samples", samples, what)?;
    crate::memory::reserve(&mut out.y, n, "samples", samples, what)?;
    crate::memory::reserve(&mut out.dtheta, n, "samples", samples, what)?;
    crate::memory::reserve(&mut out.overlap, n, "samples", samples, what)
}

fn run_chunk(
    a: &Shape,
    b: &Shape,
    spec: &PairwiseSpec,
    h: f64,
    reach: f64,
    k: u64,
    len: u64,
) -> ChunkOut {
    let mut rng = stream(spec.seed, k);
    let keep_cap = match spec.keep {
        Keep::None => 0,
        _ => len as usize,
    };
    let mut c = ChunkOut {
        overlaps: 0,
        angle: vec![[0; 2]; ANGLE_BINS],
        radius: vec![[0; 2]; RADIUS_BINS],
        x: Vec::with_capacity(keep_cap),
        y: Vec::with_capacity(keep_cap),
        dtheta: Vec::with_capacity(keep_cap),
        overlap: Vec::with_capacity(keep_cap),
    };
    // A partial last chunk is drawn plainly: a partial set of strata would not cover
    // the square evenly.
    let stratified = spec.sampler == Sampler::Stratified && len == CHUNK;
    let inv = 1.0 / STRATA as f64;
    for s in 0..len {
        let (u, v, w): (f64, f64, f64) = (rng.random(), rng.random(), rng.random());
        let (u, v, w) = if stratified {
            (
                ((s % STRATA) as f64 + u) * inv,
                (((s / STRATA) % STRATA) as f64 + v) * inv,
                ((s / (STRATA * STRATA)) as f64 + w) * inv,
            )
        } else {
            (u, v, w)
        };
        let x = h * (2.0 * u - 1.0);
        let y = h * (2.0 * v - 1.0);
        // w < 1 but (15 + w)/16 can round to 1.0; keep Δθ in [0, 2π).
        let dtheta = if w < 1.0 { TAU * w } else { 0.0 };
        let hit = overlaps_relative(a, b, &Pose::new(x, y, dtheta));
        c.overlaps += hit as u64;
        let ia = ((w * ANGLE_BINS as f64) as usize).min(ANGLE_BINS - 1);
        c.angle[ia][0] += 1;
        c.angle[ia][1] += hit as u64;
        let r = x.hypot(y);
        if r < reach {
            let ir = ((r / reach * RADIUS_BINS as f64) as usize).min(RADIUS_BINS - 1);
            c.radius[ir][0] += 1;
            c.radius[ir][1] += hit as u64;
        }
        let kept = match spec.keep {
            Keep::None => false,
            Keep::Allowed => !hit,
            Keep::All => true,
        };
        if kept {
            c.x.push(x);
            c.y.push(y);
            c.dtheta.push(dtheta);
            c.overlap.push(hit);
        }
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::streams::Unwatched;
    use std::f64::consts::PI;

    fn spec(samples: u64, sampler: Sampler) -> PairwiseSpec {
        PairwiseSpec {
            samples,
            seed: 3,
            half_width: None,
            keep: Keep::None,
            sampler,
        }
    }

    #[test]
    fn disks_match_pi_r_squared() {
        // Two disks of radii 0.3 and 0.5: A_ex = π (0.8)² = 2.0106.
        let (a, b) = (Shape::disk(0.3).unwrap(), Shape::disk(0.5).unwrap());
        let r = pairwise(&a, &b, &spec(200_000, Sampler::Random), &mut Unwatched).unwrap();
        let want = PI * 0.8 * 0.8;
        assert!((r.excluded_area() - want).abs() < 4.0 * r.excluded_area_stderr());
        let s = pairwise(&a, &b, &spec(200_000, Sampler::Stratified), &mut Unwatched).unwrap();
        assert!((s.excluded_area() - want).abs() < 4.0 * s.excluded_area_stderr());
        // Measured ratio 0.42 (2.4× smaller error bar for the same samples); the
        // stratified bar is itself estimated from 48 chunks (±10 %).
        assert!(s.excluded_area_stderr() < 0.6 * r.excluded_area_stderr());
    }

    #[test]
    fn thread_count_does_not_change_the_result() {
        let a = Shape::sesp(2.0, PI, 0.1, None, 1.0, Some(1e-3)).unwrap();
        let mut sp = spec(50_000, Sampler::Random);
        sp.keep = Keep::All;
        let run = |threads| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| pairwise(&a, &a, &sp, &mut Unwatched).unwrap())
        };
        assert_eq!(run(1), run(2));
    }

    #[test]
    fn histograms_add_up() {
        let a = Shape::sesp(2.0, PI, 0.1, None, 1.0, Some(1e-3)).unwrap();
        let mut sp = spec(10_001, Sampler::Random);
        sp.keep = Keep::Allowed;
        let r = pairwise(&a, &a, &sp, &mut Unwatched).unwrap();
        let tot: u64 = r.angle_counts.iter().map(|c| c[0]).sum();
        let hits: u64 = r.angle_counts.iter().map(|c| c[1]).sum();
        let rhits: u64 = r.radius_counts.iter().map(|c| c[1]).sum();
        assert_eq!((tot, hits, rhits), (10_001, r.overlaps, r.overlaps));
        assert_eq!(r.x.len() as u64, 10_001 - r.overlaps);
        assert!(r.overlap.iter().all(|&o| !o));
        assert_eq!(r.chunk_stats.chunks, 2);
    }

    #[test]
    fn bad_input_names_the_parameter() {
        let a = Shape::disk(0.5).unwrap();
        let err = |sp: PairwiseSpec| match pairwise(&a, &a, &sp, &mut Unwatched) {
            Err(SespError::InvalidParameter { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        assert_eq!(err(spec(0, Sampler::Random)), "samples");
        assert_eq!(err(spec(100, Sampler::Stratified)), "samples");
        let mut sp = spec(100, Sampler::Random);
        sp.half_width = Some(0.9);
        assert_eq!(err(sp), "half_width");
        sp.half_width = Some(f64::NAN);
        assert_eq!(err(sp), "half_width");
        sp.half_width = Some(1e300);
        assert_eq!(err(sp), "half_width");
        sp.half_width = Some(1e3); // 1000 × the reach of 1: the largest
        assert!(pairwise(&a, &a, &sp, &mut Unwatched).is_ok());
        assert!("some".parse::<Keep>().is_err());
        assert!("sobol".parse::<Sampler>().is_err());
    }

    #[test]
    fn chunk_sums_give_the_spread_of_the_chunks() {
        let mut st = ChunkStats::default();
        for c in [10u64, 12, 11, 15] {
            st.add(c);
        }
        // counts 10, 12, 11, 15: mean 12, Σ(c − 12)² = 14, s² = 14/3, k s² = 56/3
        assert!((st.var_sum() - 56.0 / 3.0).abs() < 1e-12);
        assert!(ChunkStats::default().var_sum().is_nan());
    }

    #[test]
    fn a_run_too_large_to_keep_is_refused_before_it_starts() {
        // 2^62 samples kept: exabytes; refused at once, naming samples and the estimate
        let a = Shape::disk(0.5).unwrap();
        let mut sp = spec(1 << 62, Sampler::Random);
        sp.keep = Keep::All;
        let mut calls = 0;
        let mut count = |_: u64, _: u64, _: f64| {
            calls += 1;
            true
        };
        match pairwise(&a, &a, &sp, &mut count) {
            Err(SespError::InvalidParameter { name, allowed, .. }) => {
                assert_eq!(name, "samples");
                assert!(
                    allowed.contains("EB") || allowed.contains("e+"),
                    "{allowed}"
                );
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(calls, 0);
        // with keep=none nothing grows: the same request starts (stopped at once here)
        sp.keep = Keep::None;
        let mut stop = |_: u64, _: u64, _: f64| false;
        assert_eq!(
            pairwise(&a, &a, &sp, &mut stop),
            Err(SespError::Interrupted)
        );
    }

    #[test]
    fn a_monitor_can_stop_the_run() {
        let a = Shape::disk(0.5).unwrap();
        let mut calls = 0;
        let mut stop = |_: u64, _: u64, _: f64| {
            calls += 1;
            false
        };
        let r = pairwise(&a, &a, &spec(1_000_000, Sampler::Random), &mut stop);
        assert_eq!(r, Err(SespError::Interrupted));
        assert_eq!(calls, 1);
    }
}
