//! Rigidity: the (k, l) pebble game and rigid-cluster decomposition.
//!
//! Works on graphs alone (bodies and bars); the packing code turns contacts into bars.

pub mod pebble;

pub use pebble::{pebble_game, PebbleGame};
