//! Elastic joints (Eqs. 24–25): bending and twisting torques, as exact negative gradients of
//!
//!   E = Σ_a ½ k(B)_a (θ_a − θ_a^eq)² + ½ k(T)_a (φ_a − φ_a^eq)².
//!
//! Joint a (0-based) joins bead a (inboard) to bead a+1 (outboard); q = (w, v) is the outboard
//! bead's orientation relative to the inboard one, with components in the inboard frame.
//! - Bend angle θ between the axes u = e_a and w = e_{a+1}: θ = atan2(|u × w|, u·w), accurate at
//!   θ → 0 where acos is not. Turning bead a+1 by δ changes θ by n̂·δ with n̂ = u×w/|u×w|, so
//!   bead a+1 receives −k(B)(θ − θeq) n̂ and bead a the opposite. The product (θ − θeq)·n̂ is
//!   written as ((θ − θeq)/sin θ)·(u × w), which tends to u × w at the straight state.
//! - Twist angle φ: the twist part of the swing–twist decomposition of q about the body axis x̂,
//!   φ = 2·atan2(v_x, w) with w ≥ 0, so φ ∈ [−π, π] carries its sign. Its gradient with respect to
//!   a rotation δ of the outboard bead (inboard components) is
//!   g = (1, (w v_z + v_x v_y)/(w² + v_x²), (v_x v_z − w v_y)/(w² + v_x²)); the torque is
//!   −k(T)(φ − φeq) g on the outboard bead and the opposite on the inboard one. At θ = 0, g = x̂:
//!   the paper's twist torque along n_pt = e_a. (The printed Eq. 24 with the printed S convention
//!   has the opposite, un-restoring sign; these signs are checked against finite differences of E
//!   and by relaxation in a quiescent fluid.) This is `twist_reading = "gradient"`, the default;
//!   the other readings of Eq. 25 (`axial`, `printed-a`, `printed-b`: [`TwistReading`]) put the
//!   torque along the inboard axis and exist to explain the paper's Table II. The energy E and the
//!   observed angles are the swing–twist ones under every reading.

use crate::math::{Quat, Vec3};
use crate::params::{Fiber, TwistReading};
use crate::physics::geometry::Configuration;

/// Bend and twist angles of one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointAngles {
    /// Bend angle θ, radians.
    pub theta: f64,
    /// Twist angle φ, radians.
    pub phi: f64,
}

/// The relative orientation with the sign chosen so that w ≥ 0 (q and −q are the same rotation).
fn canonical(q: Quat) -> Quat {
    if q.w < 0.0 {
        Quat { w: -q.w, v: -q.v }
    } else {
        q
    }
}

fn bend_angle(u: Vec3, w: Vec3) -> f64 {
    u.cross(w).norm().atan2(u.dot(w))
}

/// Angles of joint `a` from the relative orientation `q_rel` and the two bead axes.
pub fn joint_angles(q_rel: Quat, e_in: Vec3, e_out: Vec3) -> JointAngles {
    let q = canonical(q_rel);
    JointAngles { theta: bend_angle(e_in, e_out), phi: 2.0 * q.v.x.atan2(q.w) }
}

/// All joint angles of a configuration. `y` is the state (relative quaternions).
pub fn angles<'a>(config: &'a Configuration, y: &'a [f64]) -> impl Iterator<Item = JointAngles> + 'a {
    (1..config.axis.len()).map(move |b| joint_angles(Quat::from_slice(&y[4 * b..4 * b + 4]), config.axis[b - 1], config.axis[b]))
}

/// Elastic energy E in πσ³ηγ̇ (units of k(B)*).
pub fn elastic_energy(fiber: &Fiber, config: &Configuration, y: &[f64]) -> f64 {
    angles(config, y)
        .enumerate()
        .map(|(a, ang)| 0.5 * fiber.k_bend[a] * (ang.theta - fiber.theta_eq[a]).powi(2) + 0.5 * fiber.k_twist[a] * (ang.phi - fiber.phi_eq[a]).powi(2))
        .sum()
}

/// Add every joint's bending and twisting torque to `torque` (one entry per bead, lab frame).
pub fn add_joint_torques(fiber: &Fiber, config: &Configuration, y: &[f64], torque: &mut [Vec3]) {
    for a in 0..fiber.n_beads - 1 {
        let (inb, out) = (a, a + 1);
        let q = canonical(Quat::from_slice(&y[4 * out..4 * out + 4]));
        let (u, w) = (config.axis[inb], config.axis[out]);

        // Bending.
        let normal = u.cross(w);
        let sin_theta = normal.norm();
        let theta = sin_theta.atan2(u.dot(w));
        let excess = theta - fiber.theta_eq[a];
        let bend = if sin_theta > 1e-8 {
            (excess / sin_theta) * normal
        } else if fiber.theta_eq[a] == 0.0 {
            // θ/sin θ = 1 + θ²/6 + …: the limit is well defined.
            (1.0 + theta * theta / 6.0) * normal
        } else {
            // Straight but meant to be bent: the bend direction is undefined (a cone of minima).
            // Push along the inboard bead's reference vector, a deterministic choice.
            excess * config.orientation[inb].rotate(Vec3::Y)
        };
        let bend = -fiber.k_bend[a] * bend;

        let twist = twist_torque(fiber, config, a, q);

        torque[out] += bend + twist;
        torque[inb] -= bend + twist;
    }
}

/// The twisting torque of joint `a` on its outboard bead (the inboard one gets the opposite), by the
/// fiber's reading of Eq. 25 ([`TwistReading`]); `q` is the joint's canonical relative orientation.
fn twist_torque(fiber: &Fiber, config: &Configuration, a: usize, q: Quat) -> Vec3 {
    let (k, phi_eq) = (fiber.k_twist[a], fiber.phi_eq[a]);
    if k == 0.0 {
        return Vec3::ZERO;
    }
    let (inb, out) = (a, a + 1);
    if fiber.twist_reading == TwistReading::Gradient {
        let phi = 2.0 * q.v.x.atan2(q.w);
        let denom = q.w * q.w + q.v.x * q.v.x;
        if denom <= 1e-300 {
            return Vec3::ZERO; // folded back by π: twist is undefined; excluded volume keeps the chain away
        }
        let g = Vec3::new(1.0, (q.w * q.v.z + q.v.x * q.v.y) / denom, (q.v.x * q.v.z - q.w * q.v.y) / denom);
        return (-k * (phi - phi_eq)) * config.orientation[inb].rotate(g);
    }
    // The angle Eq. 25 prints: from u_i to the projection p of u_o on the plane normal to t_i.
    let t = config.axis[inb];
    let (u_in, u_out) = (config.orientation[inb].rotate(Vec3::Y), config.orientation[out].rotate(Vec3::Y));
    let p = u_out - u_out.dot(t) * t;
    let (sine, cosine) = (t.dot(u_in.cross(p)), u_in.dot(p));
    match fiber.twist_reading {
        TwistReading::Gradient => unreachable!("handled above"),
        TwistReading::Axial => (-k * (sine.atan2(cosine) - phi_eq)) * t,
        TwistReading::PrintedA => (-k * (sine.abs().atan2(cosine) - phi_eq)) * t,
        TwistReading::PrintedB => (k * (sine.abs().atan2(cosine) - phi_eq)) * t,
    }
}

/// `scale`·K_j, the stiffness of joint j linearised about the straight joint,
/// K ≈ ∂(−M^p)/∂(bead rotations): with e the mean of the two bead axes,
/// K_j = k(B)(I − e eᵀ) + k(T) e eᵀ acting on the relative rotation φ_{j+1} − φ_j. Exact at θ = 0;
/// it omits the O(k θ) geometric terms of bent joints, which a W-method tolerates (its order does
/// not depend on the Jacobian it is given).
pub fn stiffness_block(fiber: &Fiber, axis: &[Vec3], j: usize, scale: f64) -> [[f64; 3]; 3] {
    let e = (axis[j] + axis[j + 1]).normalized().to_array();
    let (kb, kt) = (scale * fiber.k_bend[j], scale * fiber.k_twist[j]);
    let mut k = [[0.0; 3]; 3];
    for (r, row) in k.iter_mut().enumerate() {
        for (s, x) in row.iter_mut().enumerate() {
            let delta = if r == s { 1.0 } else { 0.0 };
            *x = kb * (delta - e[r] * e[s]) + kt * e[r] * e[s];
        }
    }
    k
}

/// Add the joints' blocks `stiffness` (K_j, see [`stiffness_block`]) to the column-major
/// `dim`×`dim` matrix `a`: +K_j on beads j and j+1, −K_j between them.
pub fn add_stiffness(stiffness: &[[[f64; 3]; 3]], a: &mut [f64], dim: usize) {
    for (j, k) in stiffness.iter().enumerate() {
        for (r, row) in k.iter().enumerate() {
            for (s, x) in row.iter().enumerate() {
                for (bead_r, bead_s, sign) in [(j, j, 1.0), (j + 1, j + 1, 1.0), (j, j + 1, -1.0), (j + 1, j, -1.0)] {
                    a[(3 * bead_s + s) * dim + 3 * bead_r + r] += sign * x;
                }
            }
        }
    }
}

/// `out` = K p for bead rotations `p` (3N), given the joints' blocks `stiffness` (K_j).
pub fn apply_stiffness(stiffness: &[[[f64; 3]; 3]], p: &[f64], out: &mut [Vec3]) {
    out.iter_mut().for_each(|o| *o = Vec3::ZERO);
    for (j, k) in stiffness.iter().enumerate() {
        let rel = [p[3 * j + 3] - p[3 * j], p[3 * j + 4] - p[3 * j + 1], p[3 * j + 5] - p[3 * j + 2]];
        let t = Vec3::new((0..3).map(|s| k[0][s] * rel[s]).sum(), (0..3).map(|s| k[1][s] * rel[s]).sum(), (0..3).map(|s| k[2][s] * rel[s]).sum());
        out[j + 1] += t;
        out[j] -= t;
    }
}
