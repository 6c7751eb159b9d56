//! Converged outcomes: a run's answer counts only if it survives a finer run. The finer run halves
//! a fixed step, or divides an adaptive run's tolerance by ten; the answer (the drift arrow and
//! the final λxz) must not move.

use crate::outcome::drift::{Drift, DriftRule};
use crate::run::setup::Run;
use crate::run::simulate::Outcome;
use serde::{Deserialize, Serialize};

/// When two runs of the same job agree.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConvergenceRule {
    /// Largest difference of the final λxz, degrees. Default 0.1.
    #[serde(default = "default_lambda_tol")]
    pub lambda_tol: f64,
}

fn default_lambda_tol() -> f64 {
    0.1
}

impl Default for ConvergenceRule {
    fn default() -> Self {
        ConvergenceRule { lambda_tol: default_lambda_tol() }
    }
}

/// The same run, one refinement finer: half the step, or a tenth of the tolerance.
pub fn refined(run: &Run) -> Run {
    let mut finer = run.clone();
    match run.tol {
        Some(tol) => finer.tol = Some(tol / 10.0),
        None => finer.dt = run.dt / 2.0,
    }
    finer
}

/// What the comparison of a run with its refinement found.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Verdict {
    /// Whether the finer run gives the same answer.
    pub converged: bool,
    /// The refined run's drift and final λxz.
    pub check_drift: Drift,
    /// The finer run's final λxz, degrees.
    pub check_lambda_last: f64,
}

impl ConvergenceRule {
    /// Compare a run's outcome with the outcome of its refinement. Both must have completed the
    /// same number of rotations, agree on the arrow, and agree on the final λxz within `lambda_tol`.
    pub fn compare(&self, drift: &DriftRule, coarse: &Outcome, fine: &Outcome) -> Verdict {
        let (a, b) = (coarse.drift(drift), fine.drift(drift));
        let (la, lb) = (coarse.lambda_last(), fine.lambda_last());
        let converged = coarse.crossings.len() == fine.crossings.len() && a.arrow == b.arrow && (la - lb).abs() <= self.lambda_tol;
        Verdict { converged, check_drift: b, check_lambda_last: lb }
    }
}
