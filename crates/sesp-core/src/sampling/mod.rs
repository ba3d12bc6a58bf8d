//! Sampling: random placements of particles, the paper's first two methods.
//!
//! - [`pairwise`]: one particle fixed, a second placed at random → excluded area and the
//!   map of allowed pair configurations.
//! - [`rsa`]: random sequential addition in a periodic box → dispersions.
//! - [`streams`]: reproducible random streams, one per fixed chunk of work, so a seed
//!   gives the same result whatever the thread count.

pub mod pairwise;
pub mod rsa;
pub mod streams;

pub use pairwise::{pairwise, Keep, Pairwise, PairwiseSpec, Sampler};
pub use rsa::{rsa, Rsa, RsaSpec, StopReason};
