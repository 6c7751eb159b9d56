//! Rosenbrock-W methods: linearly implicit, with an approximation A of the Jacobian that need not
//! be exact (W-methods keep their order for any A on non-stiff problems, and are L-stable when A
//! holds the stiff part; on stiff fibers both methods here converge at order 2, because the
//! joints' K leaves out couplings the stiff modes amplify: docs/accuracy.md, "Fewer steps").
//! With W = I − γ h A, a step of s stages is written in transformed variables (Hairer & Wanner
//! IV.7), so that no product with A is needed, only solves with W:
//!
//!   W k_i = f(y_n + h Σ_{j<i} α_ij k_j) + Σ_{j<i} β_ij k_j,   y_{n+1} = y_n + h Σ b_i k_i,
//!
//! and h Σ e_i k_i estimates the error of the embedded solution of one order lower.
//!
//! - ROS2 (Verwer, Spee, Blom & Hundsdorfer 1999), γ = 1 + 1/√2, order 2 (1), printed in this form:
//!   W k1 = f(y_n), W k2 = f(y_n + h k1) − 2 k1, y_{n+1} = y_n + h (3/2 k1 + 1/2 k2).
//! - ROS34PW2 (Rang & Angermann 2005), γ = 0.4358…, four stages, order 3 (2) for any A, L-stable,
//!   stiffly accurate, with a third-order dense output (PETSc's `ra34pw2`). Published in the
//!   standard form W K_i = h f(y_n + Σ a_ij K_j) + h A Σ γ_ij K_j; [`transform`] turns that table
//!   into the one above at compile time, so the printed coefficients are the ones in this file.
//!
//! The stiffness of a fiber is its joints: ω = Z⁻¹ t with t ∋ −K φ for bead rotations φ, so
//! A = −Q Z⁻¹ K P, where Q turns bead angular velocities into Euler-parameter rates and P is its
//! inverse on the tangent space (the model's `angular_velocities`). Then W k = r reduces to a
//! 3N system with the matrix Z + γhK: with p = P r, (Z + γhK) u = Z p, i.e.
//! u = p − (Z + γhK)⁻¹ γhK p, and k = r + Q (u − p). For k1 this is simply (Z + γhK) ω1 = t,
//! k1 = Q ω1. A step factors Z + γhK once (at y_n) and Z at every later stage's state; its
//! length is bounded by accuracy, not by ρ ≈ 3.7·k(B)*. The model does the solves
//! ([`Model::shifted_rates`], [`Model::shifted_correction`]); a method only combines them.

use super::stage_state;
use crate::model::Model;

/// Most stages of a method here.
const MAX_STAGES: usize = 4;
/// Most powers of the step fraction in a dense output.
const MAX_DENSE: usize = 3;

/// A Rosenbrock-W method in the transformed form of the module's documentation.
pub(crate) struct Tableau {
    stages: usize,
    gamma: f64,
    /// α_ij (j < i): where stage i evaluates f.
    alpha: [[f64; MAX_STAGES]; MAX_STAGES],
    /// β_ij (j < i): the earlier stages added to stage i's right side.
    beta: [[f64; MAX_STAGES]; MAX_STAGES],
    b: [f64; MAX_STAGES],
    /// b − b̂ of the embedded solution.
    error: [f64; MAX_STAGES],
    /// y(t_n + s h) = y_n + h Σ_j Σ_p dense[j][p] s^(p+1) k_j, if the method has a dense output.
    dense: Option<[[f64; MAX_DENSE]; MAX_STAGES]>,
}

pub(crate) const ROS2: Tableau = {
    let mut alpha = [[0.0; MAX_STAGES]; MAX_STAGES];
    let mut beta = [[0.0; MAX_STAGES]; MAX_STAGES];
    alpha[1][0] = 1.0;
    beta[1][0] = -2.0;
    Tableau { stages: 2, gamma: 1.0 + std::f64::consts::FRAC_1_SQRT_2, alpha, beta, b: [1.5, 0.5, 0.0, 0.0], error: [0.5, 0.5, 0.0, 0.0], dense: None }
};

/// A method as published in the standard form: γ_ii = gamma, a (strictly lower), γ_ij (j < i),
/// b, the embedded b̂ and the dense output b_i(s) = Σ_p interp[i][p] s^(p+1) of y_n + Σ b_i(s) K_i.
struct Published {
    stages: usize,
    gamma: f64,
    a: [[f64; MAX_STAGES]; MAX_STAGES],
    g: [[f64; MAX_STAGES]; MAX_STAGES],
    b: [f64; MAX_STAGES],
    b_hat: [f64; MAX_STAGES],
    interp: [[f64; MAX_DENSE]; MAX_STAGES],
}

/// Rang & Angermann (2005), Table 4.2 (the coefficients as PETSc's `rosw.c` registers them; the
/// digits as published, beyond what a double holds).
#[allow(clippy::excessive_precision)]
const ROS34PW2_PUBLISHED: Published = Published {
    stages: 4,
    gamma: 4.3586652150845900e-01,
    a: [[0.0; 4], [8.7173304301691801e-01, 0.0, 0.0, 0.0], [8.4457060015369423e-01, -1.1299064236484185e-01, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]],
    g: [
        [0.0; 4],
        [-8.7173304301691801e-01, 0.0, 0.0, 0.0],
        [-9.0338057013044082e-01, 5.4180672388095326e-02, 0.0, 0.0],
        [2.4212380706095346e-01, -1.2232505839045147e+00, 5.4526025533510214e-01, 0.0],
    ],
    b: [2.4212380706095346e-01, -1.2232505839045147e+00, 1.5452602553351020e+00, 4.3586652150845900e-01],
    b_hat: [3.7810903145819369e-01, -9.6042292212423178e-02, 5.0000000000000000e-01, 2.1793326075422950e-01],
    interp: [
        [1.0564298455794094, -1.3864882699759573, 0.5721822314575016],
        [2.296429974281067, -8.262611700275677, 4.742931142090097],
        [-1.307599564525376, 7.250979895056055, -4.398120075195578],
        [-1.045260255335102, 2.398120075195581, -0.9169932983520199],
    ],
};

pub(crate) const ROS34PW2: Tableau = transform(&ROS34PW2_PUBLISHED);
/// The standard form in transformed variables: with Γ the lower-triangular matrix of γ_ij (γ on
/// the diagonal) and U = Γ K, U_i = γ h k_i, the stages become those of [`Tableau`] with
/// α = γ a Γ⁻¹, β_ij = −γ (Γ⁻¹)_ij, and every weight w of K turned into γ wᵀΓ⁻¹.
const fn transform(m: &Published) -> Tableau {
    let s = m.stages;
    // Γ⁻¹ by forward substitution.
    let mut inv = [[0.0; MAX_STAGES]; MAX_STAGES];
    let mut j = 0;
    while j < s {
        inv[j][j] = 1.0 / m.gamma;
        let mut i = j + 1;
        while i < s {
            let mut sum = 0.0;
            let mut k = j;
            while k < i {
                sum += m.g[i][k] * inv[k][j];
                k += 1;
            }
            inv[i][j] = -sum / m.gamma;
            i += 1;
        }
        j += 1;
    }
    let (mut alpha, mut beta) = ([[0.0; MAX_STAGES]; MAX_STAGES], [[0.0; MAX_STAGES]; MAX_STAGES]);
    let (mut b, mut error, mut dense) = ([0.0; MAX_STAGES], [0.0; MAX_STAGES], [[0.0; MAX_DENSE]; MAX_STAGES]);
    let mut j = 0;
    while j < s {
        let mut i = 0;
        while i < s {
            if j < i {
                beta[i][j] = -m.gamma * inv[i][j];
                let mut k = j;
                while k < i {
                    alpha[i][j] += m.gamma * m.a[i][k] * inv[k][j];
                    k += 1;
                }
            }
            b[j] += m.gamma * m.b[i] * inv[i][j];
            error[j] += m.gamma * (m.b[i] - m.b_hat[i]) * inv[i][j];
            let mut p = 0;
            while p < MAX_DENSE {
                dense[j][p] += m.gamma * m.interp[i][p] * inv[i][j];
                p += 1;
            }
            i += 1;
        }
        j += 1;
    }
    Tableau { stages: s, gamma: m.gamma, alpha, beta, b, error, dense: Some(dense) }
}

/// The stages and the proposed state of a step.
pub(crate) struct Work {
    k: [Vec<f64>; MAX_STAGES],
    stage: Vec<f64>,
    proposal: Vec<f64>,
    error: Vec<f64>,
}

impl Work {
    pub(crate) fn new(len: usize) -> Self {
        Work { k: std::array::from_fn(|_| vec![0.0; len]), stage: vec![0.0; len], proposal: vec![0.0; len], error: vec![0.0; len] }
    }

    /// The local error estimate of the last step (when asked for).
    pub(crate) fn error(&self) -> &[f64] {
        &self.error
    }
    /// The state the last step proposed.
    pub(crate) fn proposal(&self) -> &[f64] {
        &self.proposal
    }
    /// The stages of the last step.
    pub(crate) fn stages(&self) -> &[Vec<f64>] {
        &self.k
    }

    /// Propose a step of size `h` from `y` (and its error estimate if `estimate`).
    pub(crate) fn step(&mut self, model: &mut Model, y: &[f64], h: f64, tableau: &Tableau, estimate: bool) {
        // Stage 1 at y_n: (Z + γhK) ω1 = t.
        model.shifted_rates(y, tableau.gamma * h, &mut self.k[0]);
        for i in 1..tableau.stages {
            let (done, rest) = self.k.split_at_mut(i);
            let k = &mut rest[0];
            stage_state(&mut self.stage, y, h, &tableau.alpha[i][..i], done);
            // r = f(stage) + Σ β_ij k_j, then k_i = W⁻¹ r.
            model.rates(&self.stage, k);
            for (kj, beta) in done.iter().zip(&tableau.beta[i]) {
                for (k, kj) in k.iter_mut().zip(kj) {
                    *k += beta * kj;
                }
            }
            model.shifted_correction(y, k);
        }
        combine(&mut self.proposal, Some(y), h, &self.k[..tableau.stages], &tableau.b);
        if estimate {
            combine(&mut self.error, None, h, &self.k[..tableau.stages], &tableau.error);
        }
    }
}

/// out = y + h Σ_i w_i k_i (y = 0 if `None`).
fn combine(out: &mut [f64], y: Option<&[f64]>, h: f64, k: &[Vec<f64>], w: &[f64]) {
    for (c, out) in out.iter_mut().enumerate() {
        let mut sum = 0.0;
        for (k, w) in k.iter().zip(w) {
            sum += w * k[c];
        }
        *out = y.map_or(0.0, |y| y[c]) + h * sum;
    }
}

/// The method's own interpolant of a step, if it has one: the state at fraction `s` of a step of
/// `h` from `y0` with stages `k`, into `out`.
pub(crate) fn dense_state(tableau: &Tableau, y0: &[f64], h: f64, k: &[Vec<f64>], s: f64, out: &mut [f64]) {
    let dense = tableau.dense.as_ref().expect("a method with a dense output");
    let mut w = [0.0; MAX_STAGES];
    for (w, d) in w.iter_mut().zip(dense) {
        *w = s * (d[0] + s * (d[1] + s * d[2]));
    }
    combine(out, Some(y0), h, &k[..tableau.stages], &w[..tableau.stages]);
}

/// Whether the method interpolates its steps itself.
pub(crate) fn has_dense_output(tableau: &Tableau) -> bool {
    tableau.dense.is_some()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Order conditions of a Rosenbrock method up to order 3 (Hairer & Wanner IV.7, Table 7.1),
    /// checked on the published table, and the transformed one against it: the same step of the
    /// scalar test equation y' = λ y with the exact Jacobian, and the dense output's ends.
    #[test]
    fn ros34pw2_order_conditions_and_transformation() {
        let m = &ROS34PW2_PUBLISHED;
        let s = m.stages;
        let alpha_i: Vec<f64> = (0..s).map(|i| m.a[i].iter().sum()).collect();
        let beta_i: Vec<f64> = (0..s).map(|i| (0..i).map(|j| m.a[i][j] + m.g[i][j]).sum()).collect();
        let bsum: f64 = m.b.iter().sum();
        let b_beta: f64 = (0..s).map(|i| m.b[i] * beta_i[i]).sum();
        let b_alpha2: f64 = (0..s).map(|i| m.b[i] * alpha_i[i] * alpha_i[i]).sum();
        let b_beta_beta: f64 = (0..s).map(|i| m.b[i] * (0..i).map(|k| (m.a[i][k] + m.g[i][k]) * beta_i[k]).sum::<f64>()).sum();
        let g = m.gamma;
        assert!((bsum - 1.0).abs() < 1e-14, "Σ b = {bsum}");
        assert!((b_beta - (0.5 - g)).abs() < 1e-14, "Σ b β' = {b_beta}");
        assert!((b_alpha2 - 1.0 / 3.0).abs() < 1e-14, "Σ b α² = {b_alpha2}");
        assert!((b_beta_beta - (1.0 / 6.0 - g + g * g)).abs() < 1e-14, "Σ b β' β' = {b_beta_beta}");
        // One step of y' = λ y from y = 1 in both forms, with the exact Jacobian (A = λ).
        let lambda = -3.0;
        let step = |h: f64| {
            let w = 1.0 - g * h * lambda;
            let mut big_k = [0.0; MAX_STAGES];
            for i in 0..s {
                let arg = 1.0 + (0..i).map(|j| m.a[i][j] * big_k[j]).sum::<f64>();
                let coupling: f64 = (0..i).map(|j| m.g[i][j] * big_k[j]).sum();
                big_k[i] = (h * lambda * arg + h * lambda * coupling) / w;
            }
            let t = &ROS34PW2;
            let mut k = [0.0; MAX_STAGES];
            for i in 0..s {
                let arg = 1.0 + h * (0..i).map(|j| t.alpha[i][j] * k[j]).sum::<f64>();
                k[i] = (lambda * arg + (0..i).map(|j| t.beta[i][j] * k[j]).sum::<f64>()) / w;
            }
            (big_k, k)
        };
        let h = 0.1;
        let (big_k, k) = step(h);
        let standard = 1.0 + (0..s).map(|i| m.b[i] * big_k[i]).sum::<f64>();
        let t = &ROS34PW2;
        let transformed = 1.0 + h * (0..s).map(|i| t.b[i] * k[i]).sum::<f64>();
        assert!((standard - transformed).abs() < 1e-15, "{standard} against {transformed}");
        let embedded = 1.0 + (0..s).map(|i| m.b_hat[i] * big_k[i]).sum::<f64>();
        let estimate = h * (0..s).map(|i| t.error[i] * k[i]).sum::<f64>();
        assert!((standard - embedded - estimate).abs() < 1e-15);
        // Local error O(h⁴): a halved step has 1/16 of it.
        let local = |h: f64| {
            let (big_k, _) = step(h);
            1.0 + (0..s).map(|i| m.b[i] * big_k[i]).sum::<f64>() - (lambda * h).exp()
        };
        let ratio = local(0.02) / local(0.01);
        assert!((ratio - 16.0).abs() < 1.0, "local error ratio on halving {ratio}");
        // The dense output ends at the step's end.
        let ks: Vec<Vec<f64>> = k[..s].iter().map(|k| vec![*k]).collect();
        let mut out = [0.0];
        dense_state(t, &[1.0], h, &ks, 1.0, &mut out);
        assert!((out[0] - transformed).abs() < 1e-14, "dense output at s = 1: {} against {transformed}", out[0]);
        dense_state(t, &[1.0], h, &ks, 0.0, &mut out);
        assert_eq!(out[0], 1.0);
    }
}
