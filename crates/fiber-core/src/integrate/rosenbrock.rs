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
//! 3N system with the matrix Z + γhK: with p = P r, (Z + γhK) u = Z p, i.e.
//! u = p − (Z + γhK)⁻¹ γhK p, and k = r + Q (u − p). For k1 this is simply (Z + γhK) ω1 = t,
//! k1 = Q ω1. Each step costs two factorisations (of Z + γhK, and of Z at the stage state), like
//! Heun's method, but its step is bounded by accuracy, not by ρ ≈ 3.7·k(B)*. Z + γhK is solved
//! like Z: densely, or through the hinge forces ([`crate::chain::StiffChainSystem`]).

use crate::chain::{Block, StiffChainSystem};
use crate::joints;
use crate::math::{Quat, Vec3};
use crate::model::{angular_velocities, orientation_rates, Linear, Model};
use crate::system::DenseLu;

const GAMMA: f64 = 1.0 + std::f64::consts::FRAC_1_SQRT_2;

/// Z + γhK and its factors, solved the way the model solves Z.
enum Implicit {
    Lu(DenseLu),
    Chain(StiffChainSystem),
}

pub struct Work {
    k1: Vec<f64>,
    k2: Vec<f64>,
    stage: Vec<f64>,
    proposal: Vec<f64>,
    error: Vec<f64>,
    /// Z + γhK and its factors, made at the first step (the model's solver decides which).
    implicit: Option<Implicit>,
    /// γhK_j per joint at y_n.
    stiffness: Vec<Block<3>>,
    orientation: Vec<Quat>,
    omega: Vec<f64>,
    p: Vec<f64>,
    stiff_p: Vec<Vec3>,
}

impl Work {
    pub fn new(len: usize) -> Self {
        Work {
            k1: vec![0.0; len],
            k2: vec![0.0; len],
            stage: vec![0.0; len],
            proposal: vec![0.0; len],
            error: vec![0.0; len],
            implicit: None,
            stiffness: Vec::new(),
            orientation: Vec::new(),
            omega: Vec::new(),
            p: Vec::new(),
            stiff_p: Vec::new(),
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
        let implicit = self.implicit.get_or_insert_with(|| match model.linear {
            Linear::Lu(_) => Implicit::Lu(DenseLu::new(dim)),
            Linear::Chain(_) => Implicit::Chain(StiffChainSystem::new(n, model.topology.half_ball, model.topology.half_socket)),
        });
        self.stiffness.resize(n - 1, [[0.0; 3]; 3]);
        self.orientation.resize(n, Quat::IDENTITY);
        self.omega.resize(dim, 0.0);
        self.p.resize(dim, 0.0);
        self.stiff_p.resize(n, Vec3::ZERO);

        // Stage 1 at y_n: (Z + γhK) ω1 = t.
        model.assemble(y);
        for (j, k) in self.stiffness.iter_mut().enumerate() {
            *k = joints::stiffness_block(&model.fiber, &model.config.axis, j, GAMMA * h);
        }
        match (&mut *implicit, &model.linear) {
            (Implicit::Lu(w), Linear::Lu(system)) => {
                w.a.copy_from_slice(system.matrix_storage());
                joints::add_stiffness(&self.stiffness, &mut w.a, dim);
                w.factor();
                self.omega.copy_from_slice(system.rhs());
                w.solve(&mut self.omega);
            }
            (Implicit::Chain(w), Linear::Chain(_)) => {
                w.factor(&model.config.axis, &model.zeta_t, &model.zeta_r, &self.stiffness);
                w.solve(Some(&model.drive), &model.torque);
                self.omega.copy_from_slice(w.omega());
            }
            _ => unreachable!("the implicit system is made for the model's solver"),
        }
        model.solves += 1;
        self.orientation.copy_from_slice(&model.config.orientation);
        orientation_rates(&self.orientation, y, &self.omega, &mut self.k1);
        model.centre_of_mass_rate(&self.omega, &mut self.k1);

        // Stage 2 at y_n + h k1: r = f(stage) − 2 k1, p = P r, u − p = −(Z + γhK)⁻¹ γhK p,
        // k2 = r + Q (u − p).
        for ((stage, y), k1) in self.stage.iter_mut().zip(y).zip(&self.k1) {
            *stage = y + h * k1;
        }
        model.rates(&self.stage, &mut self.k2);
        for i in 0..len {
            self.k2[i] -= 2.0 * self.k1[i];
        }
        angular_velocities(&self.orientation, y, &self.k2, &mut self.p);
        joints::apply_stiffness(&self.stiffness, &self.p, &mut self.stiff_p);
        match implicit {
            Implicit::Lu(w) => {
                for (u, t) in self.omega.chunks_exact_mut(3).zip(&self.stiff_p) {
                    u.copy_from_slice(&t.to_array());
                }
                w.solve(&mut self.omega);
            }
            Implicit::Chain(w) => {
                w.solve(None, &self.stiff_p);
                self.omega.copy_from_slice(w.omega());
            }
        }
        self.omega.iter_mut().for_each(|u| *u = -*u);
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
