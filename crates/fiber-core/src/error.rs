//! Errors of the model. Every message carries the values that explain it.

/// What can go wrong when a fiber is set up or advanced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A parameter is outside the range the model accepts. Raised before any step is taken.
    #[error("parameter `{key}` = {value}: expected {expected}")]
    InvalidParameter { key: &'static str, value: String, expected: String },

    /// A joint turned further in one step than an explicit integrator can follow: the step is above
    /// the integrator's stability limit (the fastest elastic mode decays at about 3.9·k(B)* for N = 15).
    #[error(
        "step {step} at t = {t:.6}: joint {joint} turned {rotation:.3} rad in one step (limit {limit} rad); \
         dt = {dt} is above the stability limit of this integrator for this stiffness"
    )]
    Unstable { step: u64, t: f64, joint: usize, rotation: f64, limit: f64, dt: f64 },

    /// The state or the solution of the angular-velocity system is not finite.
    #[error("step {step} at t = {t:.6}: {what} is not finite")]
    NonFinite { step: u64, t: f64, what: &'static str },
}

pub type Result<T> = std::result::Result<T, Error>;

/// Shorthand for an [`Error::InvalidParameter`].
pub(crate) fn invalid(key: &'static str, value: impl std::fmt::Display, expected: impl Into<String>) -> Error {
    Error::InvalidParameter { key, value: value.to_string(), expected: expected.into() }
}
