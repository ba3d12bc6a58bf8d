//! The one error type of the core. Every fallible public function returns
//! [`Result`]; the Python binding maps each variant to a `sesp` exception.

use thiserror::Error;

/// Why a sesp-core call refused its input.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SespError {
    /// A parameter lies outside its allowed range. `allowed` says the range in words
    /// so the message can be shown to a user as it is.
    #[error("{name} = {value} is out of range: {allowed}")]
    InvalidParameter {
        /// Parameter name as the user spells it (e.g. `psi`).
        name: &'static str,
        /// The offending value, formatted.
        value: String,
        /// The allowed range, in words (e.g. `0 <= psi < 2*pi`).
        allowed: String,
    },
    /// A periodic box cannot hold a pair under the minimum-image convention.
    #[error("box = ({lx}, {ly}) is too small for this pair: each side must be >= {needed} (twice the sum of the bounding radii)")]
    BoxTooSmall {
        /// Box side along x.
        lx: f64,
        /// Box side along y.
        ly: f64,
        /// Smallest side that works.
        needed: f64,
    },
    /// The computation was interrupted by the caller (e.g. Ctrl-C); what was finished is kept.
    #[error("interrupted")]
    Interrupted,
}

/// Shorthand for results of the core.
pub type Result<T> = std::result::Result<T, SespError>;

impl SespError {
    /// Builds an [`SespError::InvalidParameter`].
    pub fn invalid(
        name: &'static str,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        SespError::InvalidParameter {
            name,
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// `x` for a message: as Rust writes it where that is short, else in exponent form
/// (`1e300`, not three hundred digits; `1e-9`, not `0.000000001`).
pub fn num(x: f64) -> String {
    let a = x.abs();
    if !x.is_finite() || a == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SespError::invalid(
            name,
            value,
            format!("{name} must be finite and > 0"),
        ))
    }
}
