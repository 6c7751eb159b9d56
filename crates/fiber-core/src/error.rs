//! Errors of the model. Every message carries the values that explain it.

/// What can go wrong when a fiber is set up or advanced.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A parameter is outside the range the model accepts. Raised before any step is taken.
    #[error("parameter `{key}` = {value}: expected {expected}")]
    InvalidParameter { key: &'static str, value: String, expected: String },

    /// The step is above the integrator's stability limit: the joint rates oscillate from step to
    /// step with growing amplitude (by `growth` per step), or a joint turned by more than
    /// [`crate::integrate::MAX_JOINT_ROTATION_PER_STEP`] in one step (then `growth` is NaN).
    /// The fastest elastic mode of a straight N = 15 chain decays at ρ ≈ 3.7·k(B)*.
    #[error(
        "step {step} at t = {t:.6}: unstable, {}; dt = {dt} is above the stability limit of this integrator for this stiffness",
        unstable_symptom(*.joint, *.rotation, *.growth)
    )]
    Unstable { step: u64, t: f64, joint: usize, rotation: f64, growth: f64, dt: f64 },

    /// An adaptive step shrank below 10⁻¹² (1 + t) without meeting the tolerance.
    #[error("step {step} at t = {t:.6}: the adaptive step shrank to {dt:e} without meeting the tolerance")]
    StepTooSmall { step: u64, t: f64, dt: f64 },

    /// A fixed step put a bead's centre on or beyond the wall plane: it jumped through the wall's
    /// repulsion, which a smaller step or an adaptive integrator resolves. (Adaptive steps that do
    /// this are rejected and retried smaller.)
    #[error("step {step} at t = {t:.6}: bead {bead} would have its centre {distance:.3e}σ from the wall (on or beyond it) with dt = {dt}: the step jumps through the wall's repulsion; take a smaller dt or an adaptive integrator")]
    ThroughWall { step: u64, t: f64, bead: usize, distance: f64, dt: f64 },

    /// The state or the solution of the angular-velocity system is not finite.
    #[error("step {step} at t = {t:.6}: {what} is not finite")]
    NonFinite { step: u64, t: f64, what: &'static str },
}

fn unstable_symptom(joint: usize, rotation: f64, growth: f64) -> String {
    if growth.is_nan() {
        format!("joint {joint} turned {rotation:.2e} rad in one step")
    } else {
        format!("joint {joint} rates oscillate growing {growth:.3}× per step (turning {rotation:.2e} rad per step)")
    }
}

pub type Result<T> = std::result::Result<T, Error>;

/// Shorthand for an [`Error::InvalidParameter`].
pub(crate) fn invalid(key: &'static str, value: impl std::fmt::Display, expected: impl Into<String>) -> Error {
    Error::InvalidParameter { key, value: value.to_string(), expected: expected.into() }
}
