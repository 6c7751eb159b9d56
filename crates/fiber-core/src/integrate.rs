//! Time integration of ẏ = f(y). A [`Stepper`] advances the state by one step, renormalises the
//! Euler parameters and refuses a step an explicit method cannot follow, with the step and time
//! in the error. Integrators are a closed enum, so each new one is one more arm.

use crate::error::{Error, Result};
use crate::geometry::renormalize;
use crate::model::Model;
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// Explicit (forward) Euler, first order, as in the paper: one solve per step, stable for
    /// dt < 2/ρ with ρ ≈ 3.9·k(B)* (N = 15).
    #[default]
    Euler,
}

impl Integrator {
    pub fn name(self) -> &'static str {
        match self {
            Integrator::Euler => "euler",
        }
    }
}

/// Work counters of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct StepStats {
    pub steps: u64,
    pub rejected: u64,
    pub solves: u64,
}

/// Largest rotation (radians) a joint may make in one step. Far above what an accurate step does
/// (|Ω|·dt ≲ 0.02 in the paper's runs) and far below the O(1) rotations of an unstable one.
pub const MAX_JOINT_ROTATION_PER_STEP: f64 = 0.25;

/// Advances a state with a fixed step `dt`, holding the integrator's scratch vectors.
pub struct Stepper {
    pub integrator: Integrator,
    pub dt: f64,
    rate: Vec<f64>,
    pub stats: StepStats,
}

impl Stepper {
    pub fn new(integrator: Integrator, dt: f64, state_len: usize) -> Self {
        Stepper { integrator, dt, rate: vec![0.0; state_len], stats: StepStats::default() }
    }

    /// Advance `y` from `t` by one step; on success `t` is the new time.
    pub fn step(&mut self, model: &mut Model, t: &mut f64, y: &mut [f64]) -> Result<()> {
        let n = model.fiber.n_beads;
        match self.integrator {
            Integrator::Euler => {
                model.rates(y, &mut self.rate);
                self.check_rate(n, *t)?;
                for (yi, ri) in y.iter_mut().zip(&self.rate) {
                    *yi += self.dt * ri;
                }
            }
        }
        renormalize(y, n);
        self.stats.steps += 1;
        self.stats.solves = model.solves;
        *t += self.dt;
        Ok(())
    }

    /// Refuse a non-finite rate and a joint rotation an explicit step cannot follow.
    fn check_rate(&self, n: usize, t: f64) -> Result<()> {
        let step = self.stats.steps + 1;
        if self.rate.iter().any(|r| !r.is_finite()) {
            return Err(Error::NonFinite { step, t, what: "the solution of Z ω = t" });
        }
        for b in 1..n {
            // |q̇| = |Ω|/2 for a unit quaternion, so the joint turns by 2|q̇|·dt.
            let qdot = &self.rate[4 * b..4 * b + 4];
            let rotation = 2.0 * self.dt * qdot.iter().map(|c| c * c).sum::<f64>().sqrt();
            if rotation > MAX_JOINT_ROTATION_PER_STEP {
                return Err(Error::Unstable { step, t, joint: b - 1, rotation, limit: MAX_JOINT_ROTATION_PER_STEP, dt: self.dt });
            }
        }
        Ok(())
    }
}
