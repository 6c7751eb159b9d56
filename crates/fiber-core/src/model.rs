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
        let n = self.fiber.n_beads;
        self.assemble(y);
        self.system.solve();
        self.solves += 1;
        let mut inboard = Vec3::ZERO;
        for b in 0..n {
            self.omega[b] = self.system.omega(b);
            // Ω_b: angular velocity of bead b relative to bead b−1, in bead b's own frame.
            let relative = self.config.orientation[b].rotate_inv(self.omega[b] - inboard);
            inboard = self.omega[b];
            let q = Quat::from_slice(&y[4 * b..4 * b + 4]);
            let qdot = q.mul(Quat { w: 0.0, v: relative });
            dydt[4 * b..4 * b + 4].copy_from_slice(&[0.5 * qdot.w, 0.5 * qdot.v.x, 0.5 * qdot.v.y, 0.5 * qdot.v.z]);
        }
        // Σ_k b_hk = 0 for equal isotropic beads, so the ω term of Eq. 21 drops out.
        let mut v_cm = Vec3::ZERO;
        for d in &self.drive {
            v_cm += *d;
        }
        let v_cm = (1.0 / (n as f64 * ZETA_T)) * v_cm;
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
