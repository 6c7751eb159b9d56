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
//! inverse on the tangent space ([`crate::model::angular_velocities`]). Then W k = r reduces to a
//! 3N system with the matrix Z + γhK: with p = P r, solve (Z + γhK) u = Z p and set
//! k = r + Q (u − p). For k1 this is simply (Z + γhK) ω1 = t, k1 = Q ω1. Each step costs two LU
//! factorisations (of Z + γhK, and of Z at the stage state), like Heun's method, but its step is
//! bounded by accuracy, not by ρ ≈ 3.7·k(B)*.

use crate::joints;
use crate::math::Quat;
use crate::model::{angular_velocities, orientation_rates, Model};
use crate::system::DenseLu;

const GAMMA: f64 = 1.0 + std::f64::consts::FRAC_1_SQRT_2;

pub struct Work {
    k1: Vec<f64>,
    k2: Vec<f64>,
    stage: Vec<f64>,
    proposal: Vec<f64>,
    error: Vec<f64>,
    /// Z at y_n, kept for the product Z p of the second stage.
    z: Vec<f64>,
    /// Z + γhK and its LU.
    w: Option<DenseLu>,
    orientation: Vec<Quat>,
    omega: Vec<f64>,
    p: Vec<f64>,
}

impl Work {
    pub fn new(len: usize) -> Self {
        Work {
            k1: vec![0.0; len],
            k2: vec![0.0; len],
            stage: vec![0.0; len],
            proposal: vec![0.0; len],
            error: vec![0.0; len],
            z: Vec::new(),
            w: None,
            orientation: Vec::new(),
            omega: Vec::new(),
            p: Vec::new(),
        }
    }

    /// k1: an approximation of the rate at y_n (what the instability checks look at).
    pub fn first_rate(&self) -> &[f64] {
        &self.k1
    }
    pub fn error(&self) -> &[f64] {
        &self.error
    }
    pub fn proposal(&self) -> &[f64] {
        &self.proposal
    }

    pub fn step(&mut self, model: &mut Model, y: &[f64], h: f64, estimate: bool) {
        let n = model.fiber.n_beads;
        let dim = 3 * n;
        let len = y.len();
        if self.w.is_none() {
            self.w = Some(DenseLu::new(dim));
            self.z = vec![0.0; dim * dim];
            self.orientation = vec![Quat::IDENTITY; n];
            self.omega = vec![0.0; dim];
            self.p = vec![0.0; dim];
        }
        let w = self.w.as_mut().expect("allocated above");

        // Stage 1 at y_n: (Z + γhK) ω1 = t.
        model.assemble(y);
        self.z.copy_from_slice(model.system.matrix_storage());
        w.a.copy_from_slice(&self.z);
        joints::add_stiffness(&model.fiber, &model.config, GAMMA * h, &mut w.a, dim);
        w.factor();
        model.solves += 1;
        self.omega.copy_from_slice(model.system.rhs());
        w.solve(&mut self.omega);
        self.orientation.copy_from_slice(&model.config.orientation);
        orientation_rates(&self.orientation, y, &self.omega, &mut self.k1);
        model.centre_of_mass_rate(&self.omega, &mut self.k1);

        // Stage 2 at y_n + h k1: r = f(stage) − 2 k1, p = P r, (Z + γhK) u = Z p, k2 = r + Q (u − p).
        for ((stage, y), k1) in self.stage.iter_mut().zip(y).zip(&self.k1) {
            *stage = y + h * k1;
        }
        model.rates(&self.stage, &mut self.k2);
        for i in 0..len {
            self.k2[i] -= 2.0 * self.k1[i];
        }
        angular_velocities(&self.orientation, y, &self.k2, &mut self.p);
        for (row, u) in self.omega.iter_mut().enumerate() {
            *u = (0..dim).map(|col| self.z[col * dim + row] * self.p[col]).sum();
        }
        w.solve(&mut self.omega);
        for (u, p) in self.omega.iter_mut().zip(&self.p) {
            *u -= p;
        }
        // k2 += Q (u − p), using `stage` as scratch for the quaternion rates.
        orientation_rates(&self.orientation, y, &self.omega, &mut self.stage);
        for i in 0..4 * n {
            self.k2[i] += self.stage[i];
        }

        for (((proposal, y), k1), k2) in self.proposal.iter_mut().zip(y).zip(&self.k1).zip(&self.k2) {
            *proposal = y + h * (1.5 * k1 + 0.5 * k2);
        }
        if estimate {
            for i in 0..len {
                self.error[i] = 0.5 * h * (self.k1[i] + self.k2[i]);
            }
        }
    }
}
