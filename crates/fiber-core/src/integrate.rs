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

/// Consecutive steps of growing, sign-alternating change in the joint rates after which a step is
/// declared unstable. An explicit method above its stability limit amplifies the fastest elastic
/// mode by |1 − ρ dt| > 1 each step with alternating sign; a resolved solution changes smoothly
/// (successive changes point the same way), and a stable oscillation decays.
const GROWING_ALTERNATIONS: u32 = 8;

/// Changes in the joint rates below this fraction of the whole rate, or turning a joint by less
/// than `ROUND_OFF_ROTATION` radians per step, are round-off, not a mode.
const ROUND_OFF: f64 = 1e-10;
const ROUND_OFF_ROTATION: f64 = 1e-12;

/// Advances a state with a fixed step `dt`, holding the integrator's scratch vectors.
pub struct Stepper {
    pub integrator: Integrator,
    pub dt: f64,
    rate: Vec<f64>,
    /// Instability watch: the previous rate, the previous change of the joint rates, and how many
    /// steps in a row that change has grown while flipping direction.
    previous_rate: Vec<f64>,
    previous_change: Vec<f64>,
    growing_alternations: u32,
    pub stats: StepStats,
}

impl Stepper {
    pub fn new(integrator: Integrator, dt: f64, state_len: usize) -> Self {
        Stepper {
            integrator,
            dt,
            rate: vec![0.0; state_len],
            previous_rate: vec![0.0; state_len],
            previous_change: vec![0.0; state_len],
            growing_alternations: 0,
            stats: StepStats::default(),
        }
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

    /// Refuse a non-finite rate, a growing step-to-step oscillation of the joint rates (the
    /// signature of a step above the stability limit), and a joint rotation no step can follow.
    fn check_rate(&mut self, n: usize, t: f64) -> Result<()> {
        let step = self.stats.steps + 1;
        if self.rate.iter().any(|r| !r.is_finite()) {
            return Err(Error::NonFinite { step, t, what: "the solution of Z ω = t" });
        }
        if self.stats.steps > 0 {
            let joints = 4..4 * n;
            let (mut change2, mut previous2, mut dot) = (0.0, 0.0, 0.0);
            for i in joints.clone() {
                let d = self.rate[i] - self.previous_rate[i];
                change2 += d * d;
                previous2 += self.previous_change[i] * self.previous_change[i];
                dot += d * self.previous_change[i];
                self.previous_change[i] = d;
            }
            let scale2 = self.rate.iter().map(|r| r * r).sum::<f64>();
            let floor = ROUND_OFF * scale2.sqrt() + ROUND_OFF_ROTATION / self.dt;
            let oscillating = dot < 0.0 && change2 > previous2 && change2 > floor * floor;
            self.growing_alternations = if oscillating { self.growing_alternations + 1 } else { 0 };
            if self.growing_alternations >= GROWING_ALTERNATIONS {
                let joint = (1..n)
                    .max_by(|&a, &b| {
                        let norm = |b: usize| self.previous_change[4 * b..4 * b + 4].iter().map(|c| c * c).sum::<f64>();
                        norm(a).total_cmp(&norm(b))
                    })
                    .unwrap_or(1);
                let rotation = 2.0 * self.dt * self.rate[4 * joint..4 * joint + 4].iter().map(|c| c * c).sum::<f64>().sqrt();
                return Err(Error::Unstable { step, t, joint: joint - 1, rotation, growth: (change2 / previous2).sqrt(), dt: self.dt });
            }
        }
        self.previous_rate.copy_from_slice(&self.rate);
        for b in 1..n {
            // |q̇| = |Ω|/2 for a unit quaternion, so the joint turns by 2|q̇|·dt.
            let qdot = &self.rate[4 * b..4 * b + 4];
            let rotation = 2.0 * self.dt * qdot.iter().map(|c| c * c).sum::<f64>().sqrt();
            if rotation > MAX_JOINT_ROTATION_PER_STEP {
                return Err(Error::Unstable { step, t, joint: b - 1, rotation, growth: f64::NAN, dt: self.dt });
            }
        }
        Ok(())
    }
}
