//! How one instant is solved: Z ω = t for the beads' angular velocities (Eqs. 27–29), and, for the
//! stiffness-aware integrators, (Z + γhK) ω = t with the joints' stiffness K. Two ways, chosen by
//! the `solver` key: dense, faer's LU of the assembled 3N×3N Z ([`dense`]), or through the chain's
//! hinge forces in O(N) ([`chain`], on the generic [`block_tridiagonal`] elimination). The model
//! talks to [`Instant`] alone; no layer above it names a way, so a new one (the dense resistance
//! of bead–bead hydrodynamic interactions) is a variant here.
//!
//! Layer: above [`crate::physics`] (the chain's topology, the joints' stiffness blocks), below
//! [`crate::model`].

pub(crate) mod block_tridiagonal;
pub(crate) mod chain;
pub(crate) mod dense;

use crate::math::Vec3;
use crate::params::Solver;
use crate::physics::geometry::ChainTopology;
use crate::physics::joints;
use block_tridiagonal::Block;
use chain::{ChainSystem, StiffChainSystem};
use dense::{AngularVelocitySystem, DenseLu, ResistanceSums};

/// One way of solving an instant, with its storage (allocated once per fiber) and the storage of
/// Z + γhK, made at the first stiffness-aware step.
pub(crate) enum Instant {
    /// Z assembled (3N×3N) and factored by faer's LU; Z + γhK likewise.
    Dense { z: AngularVelocitySystem, shifted: Option<DenseLu> },
    /// The hinge forces' block-tridiagonal system; for Z + γhK, the (ω, f) system of 6×6 blocks.
    Chain { z: ChainSystem, shifted: Option<StiffChainSystem> },
}

impl Instant {
    /// The storage of `solver` for the chain `topology` with bead resistances `zeta_t`, `zeta_r`.
    pub(crate) fn new(solver: Solver, topology: &ChainTopology, zeta_t: &[Vec3], zeta_r: &[Vec3]) -> Self {
        match solver {
            Solver::Lu => Instant::Dense { z: AngularVelocitySystem::new(topology), shifted: None },
            Solver::Chain => Instant::Chain { z: ChainSystem::new(topology.half_ball, topology.half_socket, zeta_t, zeta_r), shifted: None },
        }
    }

    /// The dense system, when Z is solved densely.
    pub(crate) fn dense(&self) -> Option<&AngularVelocitySystem> {
        match self {
            Instant::Dense { z, .. } => Some(z),
            Instant::Chain { .. } => None,
        }
    }

    /// New bead resistances (near a resisting wall they change with every configuration). The dense
    /// way reads them at [`Self::assemble`].
    pub(crate) fn set_resistances(&mut self, zeta_t: &[Vec3], zeta_r: &[Vec3]) {
        if let Instant::Chain { z, .. } = self {
            z.set_resistances(zeta_t, zeta_r);
        }
    }

    /// Everything the way keeps of a configuration before it solves: the dense Z and t (`sums`:
    /// the wall's anisotropic resistances). The chain assembles as it factors.
    pub(crate) fn assemble(
        &mut self,
        topology: &ChainTopology,
        axis: &[Vec3],
        zeta_r: &[Vec3],
        drive: &[Vec3],
        torque: &[Vec3],
        sums: Option<&ResistanceSums>,
    ) {
        if let Instant::Dense { z, .. } = self {
            match sums {
                None => z.assemble_matrix(axis),
                Some(sums) => z.assemble_matrix_anisotropic(axis, zeta_r, sums),
            }
            z.assemble_rhs(topology, axis, drive, torque, sums);
        }
    }

    /// Solve Z ω = t for the configuration last assembled, given each bead's drive and torque.
    pub(crate) fn solve(&mut self, axis: &[Vec3], drive: &[Vec3], torque: &[Vec3]) {
        match self {
            Instant::Dense { z, .. } => z.solve(),
            Instant::Chain { z, .. } => {
                z.factor(axis);
                z.solve(axis, drive, torque);
            }
        }
    }

    /// ω of every bead (3N) after [`Self::solve`].
    pub(crate) fn solution(&self) -> &[f64] {
        match self {
            Instant::Dense { z, .. } => z.rhs(),
            Instant::Chain { z, .. } => z.omega(),
        }
    }

    /// Solve (Z + γhK) ω = t into `omega` for the configuration last assembled (and not yet solved),
    /// `stiffness[j]` being γhK of joint j; the factors stay for [`Self::solve_shifted_torques`].
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn solve_shifted(
        &mut self,
        topology: &ChainTopology,
        axis: &[Vec3],
        zeta_t: &[Vec3],
        zeta_r: &[Vec3],
        drive: &[Vec3],
        torque: &[Vec3],
        stiffness: &[Block<3>],
        omega: &mut [f64],
    ) {
        match self {
            Instant::Dense { z, shifted } => {
                let dim = 3 * topology.n;
                let w = shifted.get_or_insert_with(|| DenseLu::new(dim));
                w.a.copy_from_slice(z.matrix_storage());
                joints::add_stiffness(stiffness, &mut w.a, dim);
                w.factor();
                omega.copy_from_slice(z.rhs());
                w.solve(omega);
            }
            Instant::Chain { shifted, .. } => {
                let w = shifted.get_or_insert_with(|| StiffChainSystem::new(topology.n, topology.half_ball, topology.half_socket));
                w.factor(axis, zeta_t, zeta_r, stiffness);
                w.solve(Some(drive), torque);
                omega.copy_from_slice(w.omega());
            }
        }
    }

    /// Solve (Z + γhK) ω = τ into `omega` with the factors of the last [`Self::solve_shifted`], for
    /// bead torques τ alone (no forces).
    pub(crate) fn solve_shifted_torques(&mut self, torque: &[Vec3], omega: &mut [f64]) {
        const FIRST: &str = "solve_shifted makes the factors first";
        match self {
            Instant::Dense { shifted, .. } => {
                for (u, t) in omega.chunks_exact_mut(3).zip(torque) {
                    u.copy_from_slice(&t.to_array());
                }
                shifted.as_mut().expect(FIRST).solve(omega);
            }
            Instant::Chain { shifted, .. } => {
                let w = shifted.as_mut().expect(FIRST);
                w.solve(None, torque);
                omega.copy_from_slice(w.omega());
            }
        }
    }
}
