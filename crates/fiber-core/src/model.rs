//! The fiber's equations of motion: state y → rates ẏ. One evaluation rebuilds the configuration,
//! gathers the joint torques, excluded-volume forces and flow, assembles and solves Z ω = t, and
//! turns ω into Euler-parameter rates (Eq. 30) and the centre-of-mass velocity (Eq. 21).

use crate::excluded_volume;
use crate::flow::Flow;
use crate::geometry::{ChainTopology, Configuration};
use crate::joints;
use crate::math::{Quat, Vec3};
use crate::params::Fiber;
use crate::resistance::{ZETA_R, ZETA_T};
use crate::system::AngularVelocitySystem;

/// A fiber in a flow, with every buffer an evaluation needs allocated once.
pub struct Model {
    pub fiber: Fiber,
    pub flow: Flow,
    /// Channel height H/σ (places the flow's reference wall at y = −H/2).
    pub height: f64,
    pub topology: ChainTopology,
    /// Configuration of the last evaluated state.
    pub config: Configuration,
    pub system: AngularVelocitySystem,
    /// ω of every bead at the last evaluated state.
    pub omega: Vec<Vec3>,
    /// Joint torques M^p per bead at the last evaluated state.
    pub joint_torque: Vec<Vec3>,
    /// Excluded-volume forces F^p per bead at the last evaluated state.
    pub force: Vec<Vec3>,
    drive: Vec<Vec3>,
    torque: Vec<Vec3>,
    /// Linear solves done so far.
    pub solves: u64,
}

impl Model {
    pub fn new(fiber: Fiber, flow: Flow, height: f64) -> Self {
        let n = fiber.n_beads;
        Model {
            topology: ChainTopology::new(&fiber),
            config: Configuration::new(n),
            system: AngularVelocitySystem::new(n),
            omega: vec![Vec3::ZERO; n],
            joint_torque: vec![Vec3::ZERO; n],
            force: vec![Vec3::ZERO; n],
            drive: vec![Vec3::ZERO; n],
            torque: vec![Vec3::ZERO; n],
            fiber,
            flow,
            height,
            solves: 0,
        }
    }

    /// Rebuild the configuration of `y` and assemble Z and t for it.
    pub fn assemble(&mut self, y: &[f64]) {
        self.config.update(&self.topology, y);
        self.joint_torque.iter_mut().for_each(|t| *t = Vec3::ZERO);
        self.force.iter_mut().for_each(|f| *f = Vec3::ZERO);
        joints::add_joint_torques(&self.fiber, &self.config, y, &mut self.joint_torque);
        excluded_volume::add_forces(&self.fiber, &self.config.position, &mut self.force);
        for k in 0..self.fiber.n_beads {
            let r = self.config.position[k];
            self.drive[k] = ZETA_T * self.flow.velocity(r, self.height) + self.force[k];
            self.torque[k] = ZETA_R * self.flow.half_vorticity(r, self.height) + self.joint_torque[k];
        }
        self.system.assemble_matrix(&self.topology, &self.config.axis);
        self.system.assemble_rhs(&self.topology, &self.config.axis, &self.drive, &self.torque);
    }

    /// ẏ at state `y`: assemble, solve, then Eq. 30 and Eq. 21.
    pub fn rates(&mut self, y: &[f64], dydt: &mut [f64]) {
        self.assemble(y);
        self.system.solve();
        self.solves += 1;
        for b in 0..self.fiber.n_beads {
            self.omega[b] = self.system.omega(b);
        }
        orientation_rates(&self.config.orientation, y, self.system.rhs(), dydt);
        self.centre_of_mass_rate(dydt);
    }

    /// ṙ_cm (Eq. 21) of the configuration last assembled, into the tail of `dydt`. With equal,
    /// isotropic beads Σ_k b_hk = 0, so it does not depend on ω.
    pub fn centre_of_mass_rate(&self, dydt: &mut [f64]) {
        let n = self.fiber.n_beads;
        let v_cm = (1.0 / (n as f64 * ZETA_T)) * self.drive.iter().fold(Vec3::ZERO, |a, &d| a + d);
        dydt[4 * n..4 * n + 3].copy_from_slice(&v_cm.to_array());
    }

    /// Velocity of bead k at the last evaluated state, given the centre-of-mass velocity:
    /// ṙ_k = ṙ_cm + Σ_h ω_h × b_hk.
    pub fn bead_velocity(&self, k: usize, v_cm: Vec3) -> Vec3 {
        let mut v = v_cm;
        for h in 0..self.fiber.n_beads {
            v += self.topology.beta(h, k) * self.omega[h].cross(self.config.axis[h]);
        }
        v
    }
}

/// Euler-parameter rates (Eq. 30) for bead angular velocities `omega` (3N, lab frame), given the
/// beads' absolute `orientation`: q̇_b = ½ q_b ⊗ Ω_b, Ω_b = ω_b − ω_{b−1} in bead b's frame.
pub fn orientation_rates(orientation: &[Quat], y: &[f64], omega: &[f64], dydt: &mut [f64]) {
    let mut inboard = Vec3::ZERO;
    for (b, abs) in orientation.iter().enumerate() {
        let w = Vec3::new(omega[3 * b], omega[3 * b + 1], omega[3 * b + 2]);
        let relative = abs.rotate_inv(w - inboard);
        inboard = w;
        let qdot = Quat::from_slice(&y[4 * b..4 * b + 4]) * Quat { w: 0.0, v: relative };
        dydt[4 * b..4 * b + 4].copy_from_slice(&[0.5 * qdot.w, 0.5 * qdot.v.x, 0.5 * qdot.v.y, 0.5 * qdot.v.z]);
    }
}

/// The inverse of [`orientation_rates`] on its range: bead angular velocities from Euler-parameter
/// rates (a radial part of a rate, which changes no rotation, is dropped).
pub fn angular_velocities(orientation: &[Quat], y: &[f64], rates: &[f64], omega: &mut [f64]) {
    let mut w = Vec3::ZERO;
    for (b, abs) in orientation.iter().enumerate() {
        let q = Quat::from_slice(&y[4 * b..4 * b + 4]);
        let qdot = Quat::from_slice(&rates[4 * b..4 * b + 4]);
        let body = (2.0 / (q.w * q.w + q.v.dot(q.v))) * (Quat { w: q.w, v: -q.v } * qdot).v;
        w += abs.rotate(body);
        omega[3 * b..3 * b + 3].copy_from_slice(&w.to_array());
    }
}
