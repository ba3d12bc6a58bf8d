//! # sesp-core
//!
//! Pure-Rust engine for packings and dispersions of superellipse sector particles
//! (SeSPs). The pipeline is shape → sampling → dynamics → rigidity → analysis; this
//! crate holds the physics of every stage and knows nothing of Python.
//!
//! - [`geometry`]: shapes, poses, periodic boxes, overlap, distance and contacts.
//! - [`sampling`]: random placements: pairwise Monte Carlo, reproducible streams.
//! - [`analysis`]: g(r), SODA tables and maps (the hot loops; normalising is Python's).
//! - [`dynamics`]: Hertzian contacts, relaxation, quasi-static compression (packings).
//! - [`rigidity`]: the (k, l) pebble game and rigid clusters.
//! - [`error`]: the one error type.
//! - [`memory`]: what a request may allocate (estimates checked before allocating).

#![warn(missing_docs)]

pub mod analysis;
pub mod dynamics;
pub mod error;
pub mod geometry;
pub mod memory;
pub mod rigidity;
pub mod sampling;

pub use error::{Result, SespError};
pub use geometry::{PeriodicBox, Pose, Shape};
