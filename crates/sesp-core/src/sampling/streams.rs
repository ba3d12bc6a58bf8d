//! Reproducible random streams.
//!
//! Work is cut into chunks of fixed size before any thread sees it; chunk `k` draws from
//! ChaCha8 stream `k` of the run's seed. Which thread runs a chunk, and when, cannot
//! change what it draws, so results are bit-identical for any thread count. ChaCha
//! streams are independent by construction (distinct nonces), unlike seeds derived by
//! arithmetic on one generator.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// The generator of chunk `index` of a run seeded with `seed`.
pub fn stream(seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}

/// Something that watches long work: told how much is done, it answers whether to go on
/// (false stops the run; each method documents what it then returns).
pub trait Monitor {
    /// `done` of `total` units finished (`total` 0 when unknown), with the method's
    /// running estimate `value` (pairwise: A_ex; dispersion: packing fraction); return
    /// false to stop.
    fn update(&mut self, done: u64, total: u64, value: f64) -> bool;

    /// Asked now and then *inside* a long unit of work (a packing's relaxation), where
    /// nothing new is done yet: return false to stop, and the unit is dropped (a
    /// Ctrl-C need not wait for it). By default work goes on.
    fn keep_going(&mut self) -> bool {
        true
    }
}

impl<F: FnMut(u64, u64, f64) -> bool> Monitor for F {
    fn update(&mut self, done: u64, total: u64, value: f64) -> bool {
        self(done, total, value)
    }
}

/// A monitor that never stops the work.
pub struct Unwatched;

impl Monitor for Unwatched {
    fn update(&mut self, _: u64, _: u64, _: f64) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_differ_and_repeat() {
        let a: Vec<u64> = (0..4).map(|_| stream(7, 0).random()).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]), "same stream repeats");
        let x: u64 = stream(7, 0).random();
        let y: u64 = stream(7, 1).random();
        let z: u64 = stream(8, 0).random();
        assert!(x != y && x != z && y != z);
    }
}
