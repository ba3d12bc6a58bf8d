//! Dynamics: elastic contacts, relaxation to rest, quasi-static compression.
//!
//! - [`forces`]: the contact network of a configuration and its elastic forces.
//! - [`friction`]: Coulomb friction, a tangential spring per contact (only when μ > 0).
//! - [`relax`]: overdamped relaxation (monotone energy), FIRE or L-BFGS, to a documented
//!   rest.
//! - [`precondition`]: the contact network's stiffness as L-BFGS's initial inverse
//!   Hessian (`lbfgs-network`).
//! - [`pack`]: the compression protocol with bisection at the jamming onset and RCP.

pub mod forces;
pub mod friction;
pub mod pack;
pub mod precondition;
pub mod relax;

pub use forces::{elastic, Forces, PairContact, PairList, System};
pub use friction::Spring;
pub use pack::{
    finished, pack, rattlers, resume, start, Crossing, Frame, PackSpec, Packing, Row, Until,
    EARLY_MARGIN, EARLY_OVERLAP, EARLY_RESIDUAL, ONSET_REFINEMENT, POLL_STEPS,
};
pub use relax::{
    relax, relax_from, relax_watched, Progress, RelaxOutcome, RelaxSpec, Relaxer, MAX_FRICTION,
};
