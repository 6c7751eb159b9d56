//! How one instant is solved: Z ω = t for the beads' angular velocities (Eqs. 27–29), and, for the
//! stiffness-aware integrators, (Z + γhK) ω = t with the joints' stiffness K. Free-draining, two
//! ways, chosen by the `solver` key: dense, faer's LU of the assembled 3N×3N Z ([`dense`]), or
//! through the chain's hinge forces in O(N) ([`chain`], on the generic [`block_tridiagonal`]
//! elimination). With bead–bead hydrodynamic interactions (`hydrodynamics` = rpy, rpy-wall) the
//! hinge forces against the dense grand mobility ([`mobility`]). The model talks to [`Instant`]
//! alone; no layer above it names a way.
//!
//! Layer: above [`crate::physics`] (the chain's topology, the joints' stiffness blocks, the
//! mobilities), below [`crate::model`].

pub(crate) mod block_tridiagonal;
pub(crate) mod chain;
pub(crate) mod dense;
mod extrapolation;
pub(crate) mod krylov;
pub(crate) mod mobility;
pub(crate) mod preconditioner;

use crate::math::Vec3;
use crate::params::{Hydrodynamics, Solver};
use crate::physics::geometry::{ChainTopology, Configuration};
use crate::physics::joints;
use crate::physics::scene::Scene;
use block_tridiagonal::Block;
use chain::{ChainSystem, StiffChainSystem};
use dense::{AngularVelocitySystem, DenseLu, ResistanceSums};
use krylov::{KrylovSystem, Newton};
pub use krylov::{KrylovWork, Unconverged};
use mobility::{MobilitySystem, Motion, ShiftedMobility};

/// The way `solver` names, `auto` resolved: free-draining, the chain's O(N) elimination (the same
/// ω as the dense LU to round-off, 2× its speed at N = 10 and 6× at 30 on whole runs:
/// docs/accuracy.md); with interactions the dense way, but the iterative way where it is faster,
/// from [`krylov::FROM_BEADS`] on, unbounded and above the wall (docs/hydrodynamics.md).
pub(crate) fn resolved(solver: Solver, hydrodynamics: Hydrodynamics, n_beads: usize) -> Solver {
    match solver {
        Solver::Auto if hydrodynamics == Hydrodynamics::FreeDraining => Solver::Chain,
        Solver::Auto if n_beads >= krylov::FROM_BEADS => Solver::Krylov,
        Solver::Auto => Solver::Lu,
        chosen => chosen,
    }
}

/// What one evaluation gathers for the instant, per bead: the model fills it, the instant reads it.
pub(crate) struct Loads {
    /// The joints' torques M^p.
    pub moment: Vec<Vec3>,
    /// The excluded-volume and wall forces F^p.
    pub force: Vec<Vec3>,
    /// The ambient flow's velocity U^∞ and spin Ω^∞ (half its vorticity) at the bead centres.
    pub velocity: Vec<Vec3>,
    pub spin: Vec<Vec3>,
    /// Free-draining, the right-hand side in maximal coordinates: ζt U^∞ + F^p and ζr Ω^∞ + M^p.
    pub drive: Vec<Vec3>,
    pub torque: Vec<Vec3>,
    /// Diagonals of each bead's own resistances ζt_n, ζr_n (isotropic unless the wall resists).
    pub zeta_t: Vec<Vec3>,
    pub zeta_r: Vec<Vec3>,
    /// Their sums over the chain, with wall resistance only.
    pub sums: Option<ResistanceSums>,
}

/// One way of solving an instant, with its storage (allocated once per fiber) and the storage of
/// Z + γhK, made at the first stiffness-aware step.
pub(crate) enum Instant {
    /// Z assembled (3N×3N) and factored by faer's LU; Z + γhK likewise.
    Dense { z: AngularVelocitySystem, shifted: Option<DenseLu> },
    /// The hinge forces' block-tridiagonal system; for Z + γhK, the (ω, f) system of 6×6 blocks.
    Chain { z: ChainSystem, shifted: Option<StiffChainSystem> },
    /// The hinge forces against the grand mobility (Cholesky); for Z + γhK, the LU of I + P γhK.
    Interacting { z: MobilitySystem, shifted: Option<ShiftedMobility> },
    /// The hinge forces by conjugate gradients, the grand mobility applied; for Z + γhK, the
    /// interacting chain's for a stiff fiber ([`krylov::dense_newton`]: its mobility formed when
    /// the stepper asks for a fresh Jacobian), else the free-draining chain's (ω, f) system of the
    /// beads' own mobilities.
    Krylov { z: Box<KrylovSystem>, shifted: Option<Newton>, dense_newton: bool },
}

/// The iterative way's Newton matrix, its storage made at the first stiffness-aware step.
fn newton_of<'a>(shifted: &'a mut Option<Newton>, z: &KrylovSystem, topology: &ChainTopology, dense: bool) -> &'a mut Newton {
    shifted.get_or_insert_with(|| Newton::new(topology.n, topology.half_ball, topology.half_socket, z.hydrodynamics(), dense))
}

/// How [`Instant::factor_shifted`] made Z + γhK.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Factored {
    /// From this configuration, by a solve.
    Solved,
    /// From this configuration, without a solve.
    Unsolved,
    /// With the mobility formed at an earlier one (only γhK is this configuration's).
    Kept,
}

impl Instant {
    /// The storage of `solver` (resolved: [`resolved`]; with interactions in `scene`, of the
    /// mobility) for the chain `topology` with the bead resistances of `loads`; `mu_bar`, the
    /// chain's elastoviscous number at its stiffest joint, chooses the iterative way's Newton matrix.
    pub(crate) fn new(solver: Solver, scene: &Scene, topology: &ChainTopology, loads: &Loads, mu_bar: f64) -> Self {
        let (n, a, b) = (topology.n, topology.half_ball, topology.half_socket);
        match (scene.hydrodynamics, solver) {
            // Free-draining it is the chain's instant, solved in one iteration (runs refuse it: it
            // holds no wall resistance, and the chain's elimination is the way).
            (_, Solver::Krylov) => Instant::Krylov {
                z: Box::new(KrylovSystem::new(n, a, b, scene.hydrodynamics, krylov::DEFAULT_TOLERANCE)),
                shifted: None,
                dense_newton: krylov::dense_newton(n, mu_bar),
            },
            (Hydrodynamics::Rpy | Hydrodynamics::RpyWall, _) => Instant::Interacting { z: MobilitySystem::new(n, a, b, scene.hydrodynamics), shifted: None },
            (Hydrodynamics::FreeDraining, Solver::Lu | Solver::Auto) => Instant::Dense { z: AngularVelocitySystem::new(topology), shifted: None },
            (Hydrodynamics::FreeDraining, Solver::Chain) => Instant::Chain { z: ChainSystem::new(a, b, &loads.zeta_t, &loads.zeta_r), shifted: None },
        }
    }

    /// Whether the way reads the ambient flow at the beads ([`Loads::velocity`], `spin`): the
    /// mobility forms do; the resistance forms read the drive.
    pub(crate) fn reads_ambient_flow(&self) -> bool {
        matches!(self, Instant::Interacting { .. } | Instant::Krylov { .. })
    }

    /// The dense system, when Z is solved densely.
    pub(crate) fn dense(&self) -> Option<&AngularVelocitySystem> {
        match self {
            Instant::Dense { z, .. } => Some(z),
            _ => None,
        }
    }

    /// The interacting system, when the beads interact.
    pub(crate) fn interacting(&self) -> Option<&MobilitySystem> {
        match self {
            Instant::Interacting { z, .. } => Some(z),
            _ => None,
        }
    }

    /// Everything the way keeps of a configuration before it solves: the dense Z and t, the
    /// chain's bead mobilities near a resisting wall, the grand mobility and its hinge system.
    pub(crate) fn assemble(&mut self, scene: &Scene, topology: &ChainTopology, config: &Configuration, loads: &Loads) {
        let axis = &config.axis;
        match self {
            Instant::Dense { z, .. } => {
                match &loads.sums {
                    None => z.assemble_matrix(axis),
                    Some(sums) => z.assemble_matrix_anisotropic(axis, &loads.zeta_r, sums),
                }
                z.assemble_rhs(topology, axis, &loads.drive, &loads.torque, loads.sums.as_ref());
            }
            // Near a resisting wall the resistances change with every configuration.
            Instant::Chain { z, .. } if loads.sums.is_some() => z.set_resistances(&loads.zeta_t, &loads.zeta_r),
            Instant::Chain { .. } => {}
            Instant::Interacting { z, .. } => z.assemble(&config.position, axis, scene.height, &loads.velocity, &loads.spin, &loads.force, &loads.moment),
            Instant::Krylov { z, .. } => z.assemble(&config.position, axis, scene.height, &loads.velocity, &loads.spin, &loads.force, &loads.moment),
        }
    }

    /// Solve Z ω = t for the configuration last assembled.
    pub(crate) fn solve(&mut self, config: &Configuration, loads: &Loads) {
        match self {
            Instant::Dense { z, .. } => z.solve(),
            Instant::Chain { z, .. } => {
                z.factor(&config.axis);
                z.solve(&config.axis, &loads.drive, &loads.torque);
            }
            Instant::Interacting { z, .. } => z.solve(),
            Instant::Krylov { z, .. } => z.solve(),
        }
    }

    /// Why a solve left ω NaN since the failures were last cleared, where the way can fail to
    /// converge.
    pub(crate) fn failure(&self) -> Option<Unconverged> {
        match self {
            Instant::Krylov { z, .. } => z.failure(),
            _ => None,
        }
    }

    /// Forget the failures so far.
    pub(crate) fn clear_failure(&mut self) {
        if let Instant::Krylov { z, .. } = self {
            z.clear_failure();
        }
    }

    /// The iterative way's work so far (none for the direct ways).
    pub(crate) fn krylov_work(&self) -> KrylovWork {
        match self {
            Instant::Krylov { z, .. } => z.work(),
            _ => KrylovWork::default(),
        }
    }

    /// Set the relative tolerance and the iterations allowed of the iterative way (the others are
    /// direct).
    pub(crate) fn set_limits(&mut self, tolerance: f64, max_iterations: usize) {
        if let Instant::Krylov { z, .. } = self {
            z.set_limits(tolerance, max_iterations);
        }
    }

    /// ω of every bead (3N) after [`Self::solve`].
    pub(crate) fn solution(&self) -> &[f64] {
        match self {
            Instant::Dense { z, .. } => z.rhs(),
            Instant::Chain { z, .. } => z.omega(),
            Instant::Interacting { z, .. } => &z.motion().omega,
            Instant::Krylov { z, .. } => &z.motion().omega,
        }
    }

    /// The centre of mass's velocity after [`Self::solve`], where the way finds it with ω (the
    /// interacting beads'); free-draining it follows from ω by Eq. 21 (the model's).
    pub(crate) fn centre_velocity(&self) -> Option<Vec3> {
        self.motion().map(|m| m.centre)
    }

    /// What an interacting way's solve found.
    fn motion(&self) -> Option<&Motion> {
        match self {
            Instant::Interacting { z, .. } => Some(z.motion()),
            Instant::Krylov { z, .. } => Some(z.motion()),
            _ => None,
        }
    }

    /// The hinge forces after [`Self::solve`], where the way finds them with ω (the interacting
    /// beads'); free-draining the fluid's forces follow from the beads' motion (the model's).
    pub(crate) fn hinge_forces(&self) -> Option<&[f64]> {
        self.motion().map(|m| m.hinge_forces.as_slice())
    }

    /// Solve (Z + γhK) ω = t into `omega` for the configuration last assembled (and not yet solved),
    /// `stiffness[j]` being γhK of joint j; the factors stay for [`Self::solve_shifted_torques`].
    /// Returns the centre's velocity where the way finds it (as [`Self::centre_velocity`]).
    pub(crate) fn solve_shifted(
        &mut self,
        topology: &ChainTopology,
        config: &Configuration,
        loads: &Loads,
        stiffness: &[Block<3>],
        omega: &mut [f64],
    ) -> Option<Vec3> {
        let axis = &config.axis;
        match self {
            Instant::Dense { z, shifted } => {
                let dim = 3 * topology.n;
                let w = shifted.get_or_insert_with(|| DenseLu::new(dim));
                w.a.copy_from_slice(z.matrix_storage());
                joints::add_stiffness(stiffness, &mut w.a, dim);
                w.factor();
                omega.copy_from_slice(z.rhs());
                w.solve(omega);
                None
            }
            Instant::Chain { shifted, .. } => {
                let w = shifted.get_or_insert_with(|| StiffChainSystem::new(topology.n, topology.half_ball, topology.half_socket));
                w.factor(axis, &loads.zeta_t, &loads.zeta_r, stiffness);
                w.solve(Some(&loads.drive), &loads.torque);
                omega.copy_from_slice(w.omega());
                None
            }
            Instant::Interacting { z, shifted } => {
                let w = shifted.get_or_insert_with(|| ShiftedMobility::new(topology.n));
                Some(z.solve_shifted(stiffness, w, omega))
            }
            Instant::Krylov { z, shifted, dense_newton } => match newton_of(shifted, z, topology, *dense_newton) {
                Newton::Chain(w) => Some(z.solve_shifted(axis, stiffness, w, omega)),
                Newton::Dense(dense) => {
                    let (system, w) = &mut **dense;
                    system.assemble(&config.position, axis, z.height(), &loads.velocity, &loads.spin, &loads.force, &loads.moment);
                    Some(system.solve_shifted(stiffness, w, omega))
                }
            },
        }
    }

    /// Factor Z + γhK as [`Self::solve_shifted`] does, for the configuration last assembled: by
    /// that solve into `omega`, or without one where the way can (the iterative way's free-draining
    /// chain; if `reuse`, its interacting chain's with the mobility P last formed: a Newton
    /// matrix's Jacobian kept over steps, bdf's rule).
    pub(crate) fn factor_shifted(
        &mut self,
        topology: &ChainTopology,
        config: &Configuration,
        loads: &Loads,
        stiffness: &[Block<3>],
        omega: &mut [f64],
        reuse: bool,
    ) -> Factored {
        if let Instant::Krylov { z, shifted, dense_newton } = self {
            match newton_of(shifted, z, topology, *dense_newton) {
                Newton::Chain(w) => {
                    z.factor_shifted(&config.axis, stiffness, w);
                    return Factored::Unsolved;
                }
                Newton::Dense(dense) if reuse && dense.1.formed() => {
                    dense.1.factor(stiffness);
                    return Factored::Kept;
                }
                Newton::Dense(_) => {}
            }
        }
        self.solve_shifted(topology, config, loads, stiffness, omega);
        Factored::Solved
    }

    /// Solve (Z + γhK) ω = τ into `omega` with the factors of the last [`Self::solve_shifted`] or
    /// [`Self::factor_shifted`], for bead torques τ alone (no forces).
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
            Instant::Interacting { shifted, .. } => shifted.as_mut().expect(FIRST).solve_torques(torque, omega),
            Instant::Krylov { shifted, .. } => shifted.as_mut().expect(FIRST).solve_torques(torque, omega),
        }
    }
}
