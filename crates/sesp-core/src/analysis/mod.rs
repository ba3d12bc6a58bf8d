//! Analysis: the hot loops behind g(r), SODA tables and SODA maps.
//!
//! - [`neighbours`]: every ordered pair of origins closer than r_max in a periodic box
//!   (cell grid), with the displacement in the lab frame.
//! - [`structure`]: pair-distance histograms (g(r)), SODA tables (j's position in i's
//!   body frame and the relative angle), and per-pixel sums for the orientation and
//!   density maps.
//!
//! Normalisations, circular statistics on the sums and plotting live in Python: they
//! are arithmetic on small arrays.

pub mod neighbours;
pub mod structure;

pub use neighbours::neighbour_pairs;
pub use structure::{distance_histogram, soda, soda_maps, MapSums, Soda};
