//! Sampling: random placements of particles, the paper's first two methods.
//!
//! - [`pairwise`]: one particle fixed, a second placed at random → excluded area and the
//!   map of allowed pair configurations.
//! - [`streams`]: reproducible random streams, one per fixed chunk of work, so a seed
//!   gives the same result whatever the thread count.

pub mod pairwise;
pub mod streams;

pub use pairwise::{pairwise, Keep, Pairwise, PairwiseSpec, Sampler};
