//! Rigidity: the (k, l) pebble game and rigid-cluster decomposition, and the
//! rigidity-matrix check on it.
//!
//! `pebble` and `matrix` work on frameworks alone (bodies and bars, with branch vectors
//! for the periodic spanning test in `spanning`); `network` turns a packing's contacts
//! into bars, with or without friction.

pub mod matrix;
pub mod network;
pub mod pebble;
pub mod spanning;

pub use matrix::{matrix_rigidity, FrameworkBar, MatrixRigidity};
pub use network::{
    analyse, analyse_contacts, analyse_frictional, analyse_matrix, min_contacts, needed_contacts,
    rattlers, ContactBar, MatrixNetwork, NetworkRigidity, MIN_FRICTIONAL_CONTACTS,
};
pub use pebble::{pebble_game, PebbleGame};
pub use spanning::wrapping;
