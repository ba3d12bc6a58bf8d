//! Rigidity: the (k, l) pebble game and rigid-cluster decomposition.
//!
//! Works on graphs alone (bodies and bars, with branch vectors for the periodic
//! spanning test); the packing code turns contacts into bars.

pub mod network;
pub mod pebble;
pub mod spanning;

pub use network::{analyse, min_contacts, rattlers, NetworkRigidity};
pub use pebble::{pebble_game, PebbleGame};
pub use spanning::wrapping;
