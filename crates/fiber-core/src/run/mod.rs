//! One fiber from its description to its conclusions: the checked run ([`setup`]: what a user
//! describes, resolved and checked into the [`crate::Run`] everything downstream trusts), the run
//! itself ([`simulate`]: the model, a stepper and the observer from the start to the outcome),
//! and the converged check of an outcome against the same run one refinement finer ([`converge`]).
//!
//! Layer: the top; it may use every layer below.

pub(crate) mod converge;
pub(crate) mod setup;
pub(crate) mod simulate;
