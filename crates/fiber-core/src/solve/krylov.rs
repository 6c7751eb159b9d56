//! The instant with bead–bead hydrodynamic interactions, the mobility applied and never formed
//! (`solver = "krylov"`): the hinge forces of [`super::mobility`]'s system
//!
//!   G f = −C (V^∞ + M L),   G = C M Cᵀ   (symmetric positive definite),
//!
//! by preconditioned conjugate gradients, each iteration one product M x by direct summation over
//! the bead pairs, O(N²) ([`crate::physics::summation::apply`], on the spare threads of the pool it
//! runs in), V moved with f so that the solve ends with the beads' motion. The preconditioner is
//! G itself at a past configuration, factored ([`super::preconditioner`]).
//!
//! Each solve starts from the past solves' forces, extrapolated along the path the configurations
//! took ([`super::extrapolation`]): a Newton iterate starts within round-off of its answer, a new
//! step within the error of the stepper's own prediction.
//!
//! The iteration stops when the preconditioned residual √(rᵀ P⁻¹ r) (the hinge forces' error, in
//! the interacting chain's norm) is below `tolerance` times the forces' own size in the
//! free-draining chain's norm, √(fᵀ G̃ f); a run takes a tenth of its `tol` ([`tolerance_for`]).
//! An iteration that does not get there in [`MAX_ITERATIONS`] leaves ω NaN and says why
//! ([`Unconverged`], a job's failure): never a silently wrong ω.
//!
//! Mixed precision: the start's residual b − G f₀ is taken in double precision, and an
//! iteration's product G p has its pairs summed in single ([`Precision::Single`], half the time)
//! while the error that may add stays within half the tolerance: each such product may leave the
//! recursively updated residual r off the true b − G f by [`SINGLE_ERROR`] of the step it takes,
//! ‖α G p‖, and the iteration stops only when √(rᵀ P⁻¹ r) and that drift together are within the
//! tolerance. A solve that starts near its answer (a Newton iterate's, a step's extrapolated start:
//! nearly all) iterates in single precision throughout; one from far does so in its last
//! iterations. Measured, N = 120, one rotation: the whole run 15 % faster, the same iterations
//! (docs/hydrodynamics.md).
//!
//! With the joints' stiffness taken implicitly (Z + γhK), the interacting chain's mobility would
//! have to be factored; the stiffness-aware methods take the free-draining chain's instead,
//! (Z̃ + γhK) in O(N) ([`super::chain::StiffChainSystem`]), as the W of a Rosenbrock-W method and
//! the Newton matrix of bdf: ω = (I + Z̃⁻¹γhK)⁻¹ ω₀ = ω₀ − (Z̃ + γhK)⁻¹ γhK ω₀, ω₀ this instant's.
//! The methods' order does not depend on W; how their iterations and steps change is measured in
//! docs/hydrodynamics.md.

use super::block_tridiagonal::Block;
use super::chain::StiffChainSystem;
use super::extrapolation::Path;
use super::mobility::{add_hinge_loads, hinge_mismatches, MobilitySystem, Motion, ShiftedMobility};
use super::preconditioner::Reference;
use crate::math::Vec3;
use crate::params::Hydrodynamics;
use crate::physics::joints;
use crate::physics::resistance::{ZETA_R, ZETA_T};
use crate::physics::summation::{self, Components, Precision, SINGLE_ERROR};

/// Iterations a solve may take. Measured: 4–12 at tolerances 10⁻⁶–10⁻¹² for N = 15–480
/// (docs/hydrodynamics.md); conjugate gradients that have not converged by here are not going to.
pub const MAX_ITERATIONS: usize = 200;
/// From this many interacting beads on, `solver` = auto takes this way, unbounded and above the
/// wall: krylov's time over lu's (`python3 scripts/bench_long_fibers.py --crossover`: one thread,
/// two runs each; k(B)* = 100 over four rotations, and 4σ above the wall the pole-vault's fiber and
/// k(B)* = 100 over one): N = 15 0.95–1.03, N = 20 1.06–1.38, N = 25 0.79–0.96, N = 30 0.64–0.91
/// (docs/hydrodynamics.md; below 25 the tiles of 16 beads are mostly padding).
pub const FROM_BEADS: usize = 25;
/// The tolerance of a model that names none, and of a run with fixed steps.
pub const DEFAULT_TOLERANCE: f64 = 1e-10;

/// The solves' tolerance for a run of local error tolerance `tol` (none: fixed steps): a tenth
/// of it, so that its error stays the integrator's. Measured (N = 60, bdf, tol 10⁻⁸): at tol itself
/// the Newton iterations see the solves' error and the steps grow 4 % more numerous; at a tenth the
/// crossings are within the decade of the dense solver's distance from converged ones (N = 60 and
/// 120: 1.7× and 3× it), and a hundredth brings them no nearer (docs/hydrodynamics.md).
pub fn tolerance_for(tol: Option<f64>) -> f64 {
    tol.map_or(DEFAULT_TOLERANCE, |tol| 0.1 * tol)
}

/// The iterative way's work so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct KrylovWork {
    /// Iterations, each one product M x.
    pub iterations: u64,
    /// Of them, those whose product's pairs were summed in single precision.
    pub single: u64,
    /// Factorisations of the preconditioner.
    pub factorizations: u64,
}

/// A solve that did not reach its tolerance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unconverged {
    /// Iterations taken.
    pub iterations: usize,
    /// The relative preconditioned residual reached (NaN: the preconditioner failed).
    pub residual: f64,
    /// The one asked for.
    pub tolerance: f64,
}

/// The instant's storage, allocated once per fiber.
pub struct KrylovSystem {
    n: usize,
    /// The hinges' levers a = ½ + k1 and b = ½ + k2.
    a: f64,
    b: f64,
    hydrodynamics: Hydrodynamics,
    height: f64,
    tolerance: f64,
    max_iterations: usize,
    position: Vec<Vec3>,
    /// The same by component, for the unbounded product's loop.
    components: Components,
    levers: Vec<(Vec3, Vec3)>,
    /// V^∞ (6N) and the loads L (6N) of the configuration last assembled.
    ambient: Vec<f64>,
    loads: Vec<f64>,
    /// The preconditioner.
    reference: Reference,
    /// The past solves the next one starts from.
    path: Path,
    /// The beads' own resistances, the inverses of M's diagonal blocks' diagonals: the
    /// free-draining chain that measures the forces' size and makes the shifted system.
    zeta_t: Vec<Vec3>,
    zeta_r: Vec<Vec3>,
    /// The hinge forces being iterated (3 per hinge): the last solve's, the next one's start.
    f: Vec<f64>,
    /// V, moved with f.
    v: Vec<f64>,
    /// What the last solve found.
    motion: Motion,
    /// Iterations so far, and of them those whose product was summed in single precision.
    total_iterations: u64,
    single_iterations: u64,
    failure: Option<Unconverged>,
    // Scratch: hinge-space r, z, p, G p; bead-space loads and M applied to them.
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    gp: Vec<f64>,
    x: Vec<f64>,
    mx: Vec<f64>,
}

/// What a stiffness-aware step keeps: the free-draining chain's (Z̃ + γhK), factored, and scratch.
pub struct ShiftedChain {
    system: StiffChainSystem,
    torque: Vec<Vec3>,
}

impl ShiftedChain {
    /// Storage for N beads with hinge levers `half_ball`, `half_socket`.
    pub fn new(n: usize, half_ball: f64, half_socket: f64) -> Self {
        ShiftedChain { system: StiffChainSystem::new(n, half_ball, half_socket), torque: vec![Vec3::ZERO; n] }
    }

    /// (Z̃ + γhK) ω = τ for bead torques τ alone, with the factors of the last
    /// [`KrylovSystem::solve_shifted`].
    pub fn solve_torques(&mut self, torque: &[Vec3], omega: &mut [f64]) {
        self.system.solve(None, torque);
        omega.copy_from_slice(self.system.omega());
    }
}

/// The Newton matrix (Z + γhK) of the iterative way. For a stiff fiber ([`dense_newton`]) the
/// interacting chain's own: the grand mobility formed and factored when the stepper refactors
/// with a fresh Jacobian (O(N³), but only then; [`super::mobility::MobilitySystem::solve_shifted`];
/// a refactorisation for a new step keeps its P, [`super::mobility::ShiftedMobility::factor`]), so that its Newton
/// iteration converges as the dense way's does. Otherwise the free-draining chain's (Z̃ + γhK), O(N).
pub enum Newton {
    /// The free-draining chain's.
    Chain(ShiftedChain),
    /// The interacting chain's, with the dense system it is formed from.
    Dense(Box<(MobilitySystem, ShiftedMobility)>),
}

/// Up to this elastoviscous number (the chain's, at its stiffest joint) the iterative way's Newton
/// matrix is the interacting chain's. Measured (N = 80, one rotation, bdf, c0 = ∞, wall time, the
/// free-draining chain's matrix against the interacting one's): μ̄ = 1500 20× (24 409 steps
/// against 1 088), 10⁴ 4.0×, 3·10⁴ 1.4×, 10⁵ 0.82×, 10⁶ 0.78×; docs/hydrodynamics.md.
pub const DENSE_NEWTON_MU_BAR: f64 = 5e4;
/// And up to this many beads (its factorisation is O(N³); measured to there).
pub const DENSE_NEWTON_UP_TO: usize = 240;

/// Whether a fiber of `n_beads` and chain elastoviscous number `mu_bar` takes the interacting
/// chain's Newton matrix.
pub fn dense_newton(n_beads: usize, mu_bar: f64) -> bool {
    n_beads <= DENSE_NEWTON_UP_TO && mu_bar <= DENSE_NEWTON_MU_BAR
}

impl Newton {
    /// The Newton matrix's storage for N beads (`half_ball`, `half_socket` the hinge levers), the
    /// interacting chain's if `dense`.
    pub fn new(n: usize, half_ball: f64, half_socket: f64, hydrodynamics: Hydrodynamics, dense: bool) -> Self {
        if dense {
            Newton::Dense(Box::new((MobilitySystem::new(n, half_ball, half_socket, hydrodynamics), ShiftedMobility::new(n))))
        } else {
            Newton::Chain(ShiftedChain::new(n, half_ball, half_socket))
        }
    }

    /// (Z + γhK) ω = τ for bead torques τ alone, with the factors of the last shifted solve.
    pub fn solve_torques(&mut self, torque: &[Vec3], omega: &mut [f64]) {
        match self {
            Newton::Chain(chain) => chain.solve_torques(torque, omega),
            Newton::Dense(dense) => dense.1.solve_torques(torque, omega),
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl KrylovSystem {
    /// The system of N beads with hinge levers `half_ball`, `half_socket`, the mobility of
    /// `hydrodynamics`, solved to the relative `tolerance`.
    pub fn new(n: usize, half_ball: f64, half_socket: f64, hydrodynamics: Hydrodynamics, tolerance: f64) -> Self {
        let (dim, hinges) = (6 * n, 3 * (n - 1));
        let (zeta_t, zeta_r) = (vec![Vec3::new(ZETA_T, ZETA_T, ZETA_T); n], vec![Vec3::new(ZETA_R, ZETA_R, ZETA_R); n]);
        KrylovSystem {
            n,
            a: half_ball,
            b: half_socket,
            hydrodynamics,
            height: 0.0,
            tolerance,
            max_iterations: MAX_ITERATIONS,
            position: vec![Vec3::ZERO; n],
            components: Components::new(n),
            levers: vec![(Vec3::ZERO, Vec3::ZERO); n - 1],
            ambient: vec![0.0; dim],
            loads: vec![0.0; dim],
            reference: Reference::new(hinges),
            path: Path::new(n),
            zeta_t,
            zeta_r,
            f: vec![0.0; hinges],
            v: vec![0.0; dim],
            motion: Motion::new(n),
            total_iterations: 0,
            single_iterations: 0,
            failure: None,
            r: vec![0.0; hinges],
            z: vec![0.0; hinges],
            p: vec![0.0; hinges],
            gp: vec![0.0; hinges],
            x: vec![0.0; dim],
            mx: vec![0.0; dim],
        }
    }

    /// The wall's distance parameter the configuration was assembled with (y = −height/2).
    pub fn height(&self) -> f64 {
        self.height
    }

    /// The interactions it applies.
    pub fn hydrodynamics(&self) -> Hydrodynamics {
        self.hydrodynamics
    }

    /// The work so far.
    pub fn work(&self) -> KrylovWork {
        KrylovWork { iterations: self.total_iterations, single: self.single_iterations, factorizations: self.reference.factorizations }
    }

    /// Solve to the relative `tolerance` in at most `max_iterations` from now on.
    pub fn set_limits(&mut self, tolerance: f64, max_iterations: usize) {
        (self.tolerance, self.max_iterations) = (tolerance, max_iterations);
    }

    /// Keep the configuration: beads at `position` with axes `axis` (the wall, if in the mobility,
    /// at y = −`height`/2), the ambient `velocity` and
    /// `spin` at them, the loads `force` and `moment`; near the wall, the beads' own resistances.
    #[allow(clippy::too_many_arguments)]
    pub fn assemble(&mut self, position: &[Vec3], axis: &[Vec3], height: f64, velocity: &[Vec3], spin: &[Vec3], force: &[Vec3], moment: &[Vec3]) {
        self.position.copy_from_slice(position);
        self.height = height;
        self.components.set_positions(position, (self.hydrodynamics == Hydrodynamics::RpyWall).then_some(height));
        for (j, lever) in self.levers.iter_mut().enumerate() {
            *lever = (self.a * axis[j], self.b * axis[j + 1]);
        }
        for k in 0..self.n {
            for (c, value) in [velocity[k], spin[k]].into_iter().enumerate() {
                self.ambient[6 * k + 3 * c..6 * k + 3 * c + 3].copy_from_slice(&value.to_array());
            }
            for (c, value) in [force[k], moment[k]].into_iter().enumerate() {
                self.loads[6 * k + 3 * c..6 * k + 3 * c + 3].copy_from_slice(&value.to_array());
            }
        }
        for k in 0..self.n {
            // Above the wall the beads' own mobilities the product's components already hold.
            let Some((tt, rr)) = self.components.own_diagonals(k) else { break };
            self.zeta_t[k] = Vec3::new(1.0 / tt[0], 1.0 / tt[1], 1.0 / tt[2]);
            self.zeta_r[k] = Vec3::new(1.0 / rr[0], 1.0 / rr[1], 1.0 / rr[2]);
        }
    }

    /// `mx` = M `x`, the pairs in `precision`.
    fn mobility_times(&mut self, precision: Precision) {
        summation::apply(&mut self.components, self.hydrodynamics, precision, &self.x, &mut self.mx);
    }

    /// The residual r = b − G f of the forces `f` (in double precision), z = P⁻¹ r, V of f and the
    /// search direction p = z; rᵀz returned.
    fn start_residual(&mut self) -> f64 {
        // r = −C (V^∞ + M (L + Cᵀ f)), V^∞ + M (L + Cᵀ f) being V.
        self.x.copy_from_slice(&self.loads);
        add_hinge_loads(&self.levers, &self.f, &mut self.x);
        self.mobility_times(Precision::Double);
        self.v.iter_mut().zip(self.ambient.iter().zip(&self.mx)).for_each(|(v, (u, m))| *v = u + m);
        hinge_mismatches(&self.levers, &self.v, 0, &mut self.r);
        self.r.iter_mut().for_each(|r| *r = -*r);
        self.precondition();
        self.p.copy_from_slice(&self.z);
        dot(&self.r, &self.z)
    }

    /// Solve for the hinge forces, then every bead's motion; ω NaN and [`Self::failure`] set if the
    /// iteration does not converge (or the preconditioner is not positive definite).
    pub fn solve(&mut self) {
        if self.reference.stale && !self.reference.factor(&self.components, &self.levers, self.hydrodynamics) {
            self.fail(0, f64::NAN);
            return;
        }
        self.path.start(&self.position, &mut self.f);
        let mut rz = self.start_residual();
        let (tolerance, start) = (self.tolerance, rz.sqrt());
        // How far the residual r may have drifted from the true b − G f through single-precision
        // products: each adds at most SINGLE_ERROR of its step's size, ‖α G p‖ in the
        // preconditioned norm, which is √(rᵀz + r'ᵀz') (r'ᵀz = 0: the residuals are orthogonal in
        // P⁻¹'s inner product).
        let mut drift = 0.0;
        let mut iterations = 0;
        loop {
            let size = self.size_of_forces();
            let allowed = tolerance * size;
            if rz.sqrt() + drift <= allowed {
                break;
            }
            if iterations == self.max_iterations || !rz.is_finite() {
                // Relative to the forces' size; to the start's residual while the forces are zero.
                self.fail(iterations, (rz.sqrt() + drift) / if size > 0.0 { size } else { start });
                return;
            }
            iterations += 1;
            // Single precision while the drift it may add stays within half the tolerance (the
            // rest is the residual's, which the iterations in double precision after it reduce).
            let precision = if drift + SINGLE_ERROR * (2.0 * rz).sqrt() <= 0.5 * allowed { Precision::Single } else { Precision::Double };
            // G p = C M Cᵀ p, keeping M Cᵀ p to move V with f.
            self.x.fill(0.0);
            add_hinge_loads(&self.levers, &self.p, &mut self.x);
            self.mobility_times(precision);
            hinge_mismatches(&self.levers, &self.mx, 0, &mut self.gp);
            let alpha = rz / dot(&self.p, &self.gp);
            for ((f, r), (p, gp)) in self.f.iter_mut().zip(&mut self.r).zip(self.p.iter().zip(&self.gp)) {
                *f += alpha * p;
                *r -= alpha * gp;
            }
            self.v.iter_mut().zip(&self.mx).for_each(|(v, m)| *v += alpha * m);
            self.precondition();
            let next = dot(&self.r, &self.z);
            if precision == Precision::Single {
                self.single_iterations += 1;
                drift += SINGLE_ERROR * (rz + next).sqrt();
            }
            let beta = next / rz;
            rz = next;
            self.p.iter_mut().zip(&self.z).for_each(|(p, z)| *p = z + beta * *p);
        }
        self.total_iterations += iterations as u64;
        self.path.remember(&self.position, &self.f);
        self.reference.count(iterations, self.n);
        self.motion.hinge_forces.copy_from_slice(&self.f);
        self.motion.read(&self.v);
    }

    /// The shifted instant of the configuration last assembled, with the beads' `axis` and
    /// `stiffness[j]` = γhK of joint j: this instant's ω₀, then ω = ω₀ − (Z̃ + γhK)⁻¹ γhK ω₀ into
    /// `omega` (the module notes), (Z̃ + γhK) factored into `shifted`; the centre's velocity
    /// returned (the free-draining chain's joints do not move it).
    pub fn solve_shifted(&mut self, axis: &[Vec3], stiffness: &[Block<3>], shifted: &mut ShiftedChain, omega: &mut [f64]) -> Vec3 {
        self.solve();
        self.factor_shifted(axis, stiffness, shifted);
        joints::apply_stiffness(stiffness, &self.motion.omega, &mut shifted.torque);
        shifted.system.solve(None, &shifted.torque);
        for (o, (w0, c)) in omega.iter_mut().zip(self.motion.omega.iter().zip(shifted.system.omega())) {
            *o = w0 - c;
        }
        self.motion.centre
    }

    /// (Z̃ + γhK) of the configuration last assembled factored into `shifted`, without a solve:
    /// the free-draining chain needs only the beads' axes and own resistances.
    pub fn factor_shifted(&mut self, axis: &[Vec3], stiffness: &[Block<3>], shifted: &mut ShiftedChain) {
        shifted.system.factor(axis, &self.zeta_t, &self.zeta_r, stiffness);
    }

    /// z = P⁻¹ r.
    fn precondition(&mut self) {
        self.z.copy_from_slice(&self.r);
        self.reference.solve(&mut self.z);
    }

    /// √(fᵀ G̃ f), G̃ the free-draining chain's: the hinge forces' size in the norm the residual's
    /// is measured in.
    fn size_of_forces(&mut self) -> f64 {
        self.x.fill(0.0);
        add_hinge_loads(&self.levers, &self.f, &mut self.x);
        let mut sum = 0.0;
        for (k, load) in self.x.chunks_exact(6).enumerate() {
            let (t, r) = (self.zeta_t[k], self.zeta_r[k]);
            sum += load[0] * load[0] / t.x + load[1] * load[1] / t.y + load[2] * load[2] / t.z;
            sum += load[3] * load[3] / r.x + load[4] * load[4] / r.y + load[5] * load[5] / r.z;
        }
        sum.sqrt()
    }

    fn fail(&mut self, iterations: usize, residual: f64) {
        self.total_iterations += iterations as u64;
        // The first failure since it was cleared is the reason (what follows from its NaN fails too).
        self.failure.get_or_insert(Unconverged { iterations, residual, tolerance: self.tolerance });
        self.motion.unknown();
        // The next solve starts afresh.
        self.path.forget();
        self.reference.stale = true;
    }

    /// Why a solve left NaN since [`Self::clear_failure`], if one did.
    pub fn failure(&self) -> Option<Unconverged> {
        self.failure
    }

    /// Forget the failures so far (a step that recovered from them, by a smaller step, owes no reason).
    pub fn clear_failure(&mut self) {
        self.failure = None;
    }

    /// What the last [`Self::solve`] found.
    pub fn motion(&self) -> &Motion {
        &self.motion
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chain of `n` touching beads bent along a helix of `turns`, its lowest bead `gap` above the
    /// wall at y = −height/2 (its axes, positions).
    fn bent_chain(n: usize, turns: f64, height: f64, gap: f64) -> (Vec<Vec3>, Vec<Vec3>) {
        let axis: Vec<Vec3> = (0..n)
            .map(|k| {
                let phase = 2.0 * std::f64::consts::PI * turns * k as f64 / n as f64;
                Vec3::new(1.0, 0.6 * phase.sin(), 0.6 * phase.cos()).normalized()
            })
            .collect();
        let mut position = vec![Vec3::new(3.0, 0.0, -2.0)];
        for k in 1..n {
            position.push(position[k - 1] + 0.5 * axis[k - 1] + 0.5 * axis[k]);
        }
        let lowest = position.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
        let lift = -0.5 * height + 0.5 + gap - lowest;
        (axis, position.iter().map(|p| *p + Vec3::new(0.0, lift, 0.0)).collect())
    }

    /// [`SINGLE_ERROR`] bounds the single-precision product's error: ‖(G₃₂ − G) p‖ against ‖G p‖ in
    /// the preconditioned norm, for rough, smooth and preconditioned hinge forces p on bent chains
    /// of 15–480 beads, unbounded, 0.05σ above the wall and through its plane, with a tenfold margin. A kernel that
    /// rounded its positions before taking their differences (1.4·10⁻⁵ at N = 480), or summed a
    /// pair's blocks wrongly, fails it.
    #[test]
    fn the_single_product_s_error_is_within_its_bound() {
        let mut largest = 0.0f64;
        for n in [15, 60, 120, 480] {
            // Above the wall 0.05σ clear of it, and with the lowest bead 0.2σ through its plane.
            for (hydrodynamics, gap) in [(Hydrodynamics::Rpy, 0.05), (Hydrodynamics::RpyWall, 0.05), (Hydrodynamics::RpyWall, -0.2)] {
                let height = 40.0;
                let (axis, position) = bent_chain(n, 1.5, height, gap);
                let mut system = KrylovSystem::new(n, 0.5, 0.5, hydrodynamics, 1e-10);
                let zero = vec![Vec3::ZERO; n];
                system.assemble(&position, &axis, height, &zero, &zero, &zero, &zero);
                assert!(system.reference.factor(&system.components, &system.levers, hydrodynamics));
                let hinges = 3 * (n - 1);
                let rough: Vec<f64> = (0..hinges).map(|k| (k * 7919 % 101) as f64 / 50.0 - 1.0).collect();
                let smooth: Vec<f64> = (0..hinges).map(|k| if k % 3 == 0 { 1.0 } else { 0.1 * (k as f64 / hinges as f64) }).collect();
                let mut preconditioned = rough.clone();
                system.reference.solve(&mut preconditioned);
                for p in [rough, smooth, preconditioned] {
                    let mut product = |precision| {
                        system.x.fill(0.0);
                        add_hinge_loads(&system.levers, &p, &mut system.x);
                        system.mobility_times(precision);
                        let mut gp = vec![0.0; hinges];
                        hinge_mismatches(&system.levers, &system.mx, 0, &mut gp);
                        gp
                    };
                    let (double, single) = (product(Precision::Double), product(Precision::Single));
                    let mut norm = |v: &[f64]| {
                        let mut z = v.to_vec();
                        system.reference.solve(&mut z);
                        dot(v, &z).sqrt()
                    };
                    let difference: Vec<f64> = single.iter().zip(&double).map(|(a, b)| a - b).collect();
                    let error = norm(&difference) / norm(&double);
                    largest = largest.max(error);
                    assert!(error > 0.0, "N = {n}, {hydrodynamics:?}: the single product is not single");
                }
            }
        }
        eprintln!("largest relative error of the single product: {largest:.2e}");
        assert!(largest < SINGLE_ERROR / 10.0, "{largest:e}");
    }

    #[test]
    fn a_stiff_fiber_not_too_long_takes_the_interacting_newton_matrix() {
        assert!(dense_newton(40, 1500.0) && dense_newton(DENSE_NEWTON_UP_TO, DENSE_NEWTON_MU_BAR));
        assert!(!dense_newton(40, 1e5) && !dense_newton(DENSE_NEWTON_UP_TO + 1, 1500.0));
    }
}
