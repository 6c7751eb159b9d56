//! ROS2 (Verwer, Spee, Blom & Hundsdorfer 1999), a Rosenbrock-W method: second order for any
//! approximation A of the Jacobian, L-stable when A holds the stiff part. With γ = 1 + 1/√2 and
//! W = I − γ h A:
//!
//!   W k1 = f(y_n),   W k2 = f(y_n + h k1) − 2 k1,   y_{n+1} = y_n + h (3/2 k1 + 1/2 k2),
//!
//! and y_{n+1} − (y_n + h k1) = h (k1 + k2)/2 estimates the error of the first-order solution.
//!
//! The stiffness of a fiber is its joints: ω = Z⁻¹ t with t ∋ −K φ for bead rotations φ, so
//! A = −Q Z⁻¹ K P, where Q turns bead angular velocities into Euler-parameter rates and P is its
//! inverse on the tangent space (the model's `angular_velocities`). Then W k = r reduces to a
//! 3N system with the matrix Z + γhK: with p = P r, (Z + γhK) u = Z p, i.e.
//! u = p − (Z + γhK)⁻¹ γhK p, and k = r + Q (u − p). For k1 this is simply (Z + γhK) ω1 = t,
//! k1 = Q ω1. Each step costs two factorisations (of Z + γhK, and of Z at the stage state), like
//! Heun's method, but its step is bounded by accuracy, not by ρ ≈ 3.7·k(B)*. Z + γhK is solved
//! like Z, the way the model solves it: the model does both stages' solves
//! ([`Model::shifted_rates`], [`Model::shifted_correction`]), this method only combines them.

use crate::model::Model;

const GAMMA: f64 = 1.0 + std::f64::consts::FRAC_1_SQRT_2;

/// The stages and the proposed state of a step.
pub(crate) struct Work {
    k1: Vec<f64>,
    k2: Vec<f64>,
    stage: Vec<f64>,
    proposal: Vec<f64>,
    error: Vec<f64>,
}

impl Work {
    pub(crate) fn new(len: usize) -> Self {
        Work { k1: vec![0.0; len], k2: vec![0.0; len], stage: vec![0.0; len], proposal: vec![0.0; len], error: vec![0.0; len] }
    }

    /// k1: an approximation of the rate at y_n (what the instability checks look at).
    pub(crate) fn first_rate(&self) -> &[f64] {
        &self.k1
    }
    /// The local error estimate of the last step (when asked for).
    pub(crate) fn error(&self) -> &[f64] {
        &self.error
    }
    /// The state the last step proposed.
    pub(crate) fn proposal(&self) -> &[f64] {
        &self.proposal
    }

    /// Propose a step of size `h` from `y` (and its error estimate if `estimate`).
    pub(crate) fn step(&mut self, model: &mut Model, y: &[f64], h: f64, estimate: bool) {
        // Stage 1 at y_n: (Z + γhK) ω1 = t.
        model.shifted_rates(y, GAMMA * h, &mut self.k1);
        // Stage 2 at y_n + h k1: r = f(stage) − 2 k1, then k2 = r + Q (u − p).
        for ((stage, y), k1) in self.stage.iter_mut().zip(y).zip(&self.k1) {
            *stage = y + h * k1;
        }
        model.rates(&self.stage, &mut self.k2);
        for (k2, k1) in self.k2.iter_mut().zip(&self.k1) {
            *k2 -= 2.0 * k1;
        }
        model.shifted_correction(y, &mut self.k2);

        for (((proposal, y), k1), k2) in self.proposal.iter_mut().zip(y).zip(&self.k1).zip(&self.k2) {
            *proposal = y + h * (1.5 * k1 + 0.5 * k2);
        }
        if estimate {
            for ((e, k1), k2) in self.error.iter_mut().zip(&self.k1).zip(&self.k2) {
                *e = 0.5 * h * (k1 + k2);
            }
        }
    }
}
