//! The fiber's equations of motion: state y → rates ẏ. One evaluation rebuilds the configuration,
//! gathers the joint torques, excluded-volume forces and flow, solves Z ω = t (the way the run's
//! `solver` names, [`crate::solve`]), and turns ω into Euler-parameter rates (Eq. 30) and the
//! centre-of-mass velocity (Eq. 21).
//!
//! Layer: the one interface between the problem and the integrators. [`Model`] offers what a
//! method needs (the rates of a state; for stiffness-aware methods a solve with Z + γhK; the error
//! norm and the wall check of a proposed step) and hides how it solves. It uses
//! [`crate::physics`] and [`crate::solve`]; [`crate::integrate`] and the layers above use it.

use crate::math::{Quat, Vec3};
use crate::params::{Fiber, Solver, Wall};
use crate::physics::geometry::{ChainTopology, Configuration};
use crate::physics::resistance::{ZETA_R, ZETA_T};
use crate::physics::scene::Scene;
use crate::physics::stress::Stresslet;
use crate::physics::{continuum, excluded_volume, joints, wall};
use crate::solve::block_tridiagonal::Block;
use crate::solve::dense::{AngularVelocitySystem, ResistanceSums};
use crate::solve::{Factored, Instant, KrylovWork, Loads, Unconverged};

/// Gaps (σ) below which a step's relative gap error is controlled: the near-field range of the
/// wall's resistance (ε < 1) and of its repulsion (F0·e⁻¹⁰ at 1σ).
const NEAR_WALL: f64 = 1.0;

/// A fiber in a flow, with every buffer an evaluation needs allocated once.
pub struct Model {
    fiber: Fiber,
    /// The effects computed besides the joints: flow, wall (see [`crate::physics::scene`]).
    scene: Scene,
    topology: ChainTopology,
    /// Configuration of the last evaluated state.
    config: Configuration,
    /// How Z ω = t (and Z + γhK) is solved, with its storage.
    instant: Instant,
    /// What the last evaluated state puts on the beads: loads, ambient flow, resistances.
    loads: Loads,
    /// Scratch configurations and state for checking a proposed step against the wall.
    probe: Configuration,
    probe_other: Configuration,
    probe_state: Vec<f64>,
    /// What a stiffness-aware step keeps between its two solves with Z + γhK (made at the first).
    shift: Option<Shift>,
    /// Linear solves done so far, and of them the evaluations of the rates (with Z).
    solves: u64,
    evaluations: u64,
    /// Factorisations of Z + γhK.
    factorizations: u64,
}

/// A step with Z + γhK between [`Model::shifted_rates`] and [`Model::shifted_correction`].
struct Shift {
    /// γhK_j per joint at y_n.
    stiffness: Vec<Block<3>>,
    /// The beads' orientations at y_n.
    orientation: Vec<Quat>,
    omega: Vec<f64>,
    p: Vec<f64>,
    stiff_p: Vec<Vec3>,
    /// Euler-parameter rates of the correction.
    rates: Vec<f64>,
}

impl Shift {
    fn new(n: usize) -> Self {
        Shift {
            stiffness: vec![[[0.0; 3]; 3]; n - 1],
            orientation: vec![Quat::IDENTITY; n],
            omega: vec![0.0; 3 * n],
            p: vec![0.0; 3 * n],
            stiff_p: vec![Vec3::ZERO; n],
            rates: vec![0.0; 4 * n],
        }
    }
}

impl Model {
    /// A model solving Z ω = t by the default, dense LU.
    pub fn new(fiber: Fiber, scene: Scene) -> Self {
        Model::with_solver(fiber, scene, Solver::Lu)
    }

    /// A model solving Z ω = t by `solver` (an iterative one to its default tolerance).
    pub fn with_solver(fiber: Fiber, scene: Scene, solver: Solver) -> Self {
        let n = fiber.n_beads;
        let solver = crate::solve::resolved(solver, scene.hydrodynamics, n);
        let topology = ChainTopology::new(&fiber);
        let zero = vec![Vec3::ZERO; n];
        let loads = Loads {
            moment: zero.clone(),
            force: zero.clone(),
            velocity: zero.clone(),
            spin: zero.clone(),
            drive: zero.clone(),
            torque: zero,
            zeta_t: vec![Vec3::new(ZETA_T, ZETA_T, ZETA_T); n],
            zeta_r: vec![Vec3::new(ZETA_R, ZETA_R, ZETA_R); n],
            sums: (scene.wall == Wall::Hydro).then(|| ResistanceSums::new(n, solver == Solver::Lu)),
        };
        Model {
            // The stiffest joint's μ̄: what decides how stiff the Newton iteration's modes are.
            instant: Instant::new(solver, &scene, &topology, &loads, continuum::elastoviscous_number(&fiber) * fiber.k_bend[0] / fiber.max_k_bend()),
            loads,
            probe: Configuration::new(if scene.wall == Wall::None { 0 } else { n }),
            probe_other: Configuration::new(if scene.wall == Wall::None { 0 } else { n }),
            probe_state: Vec::new(),
            topology,
            config: Configuration::new(n),
            fiber,
            scene,
            shift: None,
            solves: 0,
            evaluations: 0,
            factorizations: 0,
        }
    }

    /// Solve Z ω = t to the relative `tolerance` in at most `max_iterations` where the way is
    /// iterative (`solver` = krylov; the others are direct). Runs allow
    /// 200 (`MAX_ITERATIONS` of the solver).
    pub fn set_solve_limits(&mut self, tolerance: f64, max_iterations: usize) {
        self.instant.set_limits(tolerance, max_iterations);
    }

    /// Why a solve left ω NaN since [`Self::clear_solve_failure`], where the way is iterative and
    /// did not converge (or its preconditioner could not be factored at a trial state).
    pub fn solve_failure(&self) -> Option<Unconverged> {
        self.instant.failure()
    }

    /// Forget the solves' failures so far: a step begins.
    pub fn clear_solve_failure(&mut self) {
        self.instant.clear_failure();
    }

    /// The dense system, when Z is solved densely.
    pub fn dense(&self) -> Option<&AngularVelocitySystem> {
        self.instant.dense()
    }

    /// Rebuild the configuration of `y` and everything Z ω = t needs for it (with the dense
    /// solver, Z and t themselves).
    pub fn assemble(&mut self, y: &[f64]) {
        self.config.update(&self.topology, y);
        let loads = &mut self.loads;
        loads.moment.iter_mut().for_each(|t| *t = Vec3::ZERO);
        loads.force.iter_mut().for_each(|f| *f = Vec3::ZERO);
        joints::add_joint_torques(&self.fiber, &self.config, y, &mut loads.moment);
        excluded_volume::add_forces(&self.fiber, &self.config.position, &mut loads.force);
        if self.scene.wall != Wall::None {
            wall::add_repulsion(&self.scene, self.fiber.f0, &self.config.position, &mut loads.force);
        }
        if let Some(sums) = &mut loads.sums {
            wall::resistance(&self.scene, &self.config.position, &mut loads.zeta_t, &mut loads.zeta_r);
            sums.update(&self.topology, &loads.zeta_t);
        }
        let (flow, height) = (self.scene.flow, self.scene.height);
        // The ambient flow itself only where the mobility form reads it.
        let ambient = self.instant.reads_ambient_flow();
        for k in 0..self.fiber.n_beads {
            let r = self.config.position[k];
            let (u, w) = (flow.velocity(r, height), flow.half_vorticity(r, height));
            if ambient {
                (loads.velocity[k], loads.spin[k]) = (u, w);
            }
            loads.drive[k] = u.scaled(loads.zeta_t[k]) + loads.force[k];
            loads.torque[k] = w.scaled(loads.zeta_r[k]) + loads.moment[k];
        }
        self.instant.assemble(&self.scene, &self.topology, &self.config, &self.loads);
    }

    /// Solve Z ω = t for the state last assembled; ω is then [`Self::solution`].
    pub fn solve(&mut self) {
        self.solves += 1;
        self.evaluations += 1;
        self.instant.solve(&self.config, &self.loads);
    }

    /// ω of every bead (3N) after [`Self::solve`].
    pub fn solution(&self) -> &[f64] {
        self.instant.solution()
    }

    /// ω of bead `b` after [`Self::solve`].
    pub fn omega(&self, b: usize) -> Vec3 {
        let w = &self.solution()[3 * b..3 * b + 3];
        Vec3::new(w[0], w[1], w[2])
    }

    /// ẏ at state `y`: assemble, solve, then Eq. 30 and Eq. 21.
    pub fn rates(&mut self, y: &[f64], dydt: &mut [f64]) {
        self.assemble(y);
        self.solve();
        let omega = self.solution();
        orientation_rates(&self.config.orientation, y, omega, dydt);
        self.write_centre_rate(self.instant.centre_velocity(), omega, dydt);
    }

    /// For a stiffness-aware step from `y` = y_n: the rate with the joints' stiffness K taken
    /// implicitly, from (Z + γhK) ω = t with `gamma_h` = γh, into `dydt` (ROS2's k1). Keeps the
    /// factors of Z + γhK and the orientations at y_n for [`Self::shifted_correction`].
    pub fn shifted_rates(&mut self, y: &[f64], gamma_h: f64, dydt: &mut [f64]) {
        let mut shift = self.shifted(y, gamma_h);
        let centre = self.instant.solve_shifted(&self.topology, &self.config, &self.loads, &shift.stiffness, &mut shift.omega);
        self.solves += 1;
        orientation_rates(&shift.orientation, y, &shift.omega, dydt);
        self.write_centre_rate(centre, &shift.omega, dydt);
        self.shift = Some(shift);
    }

    /// For a Newton iteration from `y` (bdf's): the factors of Z + γhK, `gamma_h` = γh, at `y` and
    /// its orientations for [`Self::shifted_correction`], without the rate where the way can make
    /// them without a solve; if `reuse`, Z may be the one last formed, where the way keeps one.
    /// Whether Z is `y`'s (false: it was kept).
    pub fn factor_shifted(&mut self, y: &[f64], gamma_h: f64, reuse: bool) -> bool {
        let mut shift = self.shifted(y, gamma_h);
        let factored = self.instant.factor_shifted(&self.topology, &self.config, &self.loads, &shift.stiffness, &mut shift.omega, reuse);
        if factored == Factored::Solved {
            self.solves += 1;
        }
        self.shift = Some(shift);
        factored != Factored::Kept
    }

    /// The state `y` assembled, and the joints' γhK and the orientations there kept for a step with
    /// Z + γhK (out of `self` while the model is used: the caller puts it back; a move, nothing is
    /// allocated after the first step).
    fn shifted(&mut self, y: &[f64], gamma_h: f64) -> Shift {
        self.assemble(y);
        let mut shift = self.shift.take().unwrap_or_else(|| Shift::new(self.fiber.n_beads));
        for (j, k) in shift.stiffness.iter_mut().enumerate() {
            *k = joints::stiffness_block(&self.fiber, &self.config.axis, j, gamma_h);
        }
        shift.orientation.copy_from_slice(&self.config.orientation);
        self.factorizations += 1;
        shift
    }

    /// The stage correction of the step of the last [`Self::shifted_rates`] from `y`, in place:
    /// r ← r + Q (u − p), with p = P r the beads' angular velocities of the rate r and
    /// u − p = −(Z + γhK)⁻¹ γhK p (a Rosenbrock-W stage with the joints' stiffness as its Jacobian,
    /// [`crate::integrate`]).
    pub fn shifted_correction(&mut self, y: &[f64], r: &mut [f64]) {
        let shift = self.shift.as_mut().expect("shifted_rates comes first");
        angular_velocities(&shift.orientation, y, r, &mut shift.p);
        joints::apply_stiffness(&shift.stiffness, &shift.p, &mut shift.stiff_p);
        self.instant.solve_shifted_torques(&shift.stiff_p, &mut shift.omega);
        shift.omega.iter_mut().for_each(|u| *u = -*u);
        orientation_rates(&shift.orientation, y, &shift.omega, &mut shift.rates);
        for (r, q) in r.iter_mut().zip(&shift.rates) {
            *r += q;
        }
    }

    /// Size of a local error estimate `err` at state `y` relative to the tolerance, in a norm that
    /// respects the geometry: each bead's orientation error in radians (2|δq| for a small
    /// rotation) and the centre-of-mass error in σ relative to 1 + |r_cm|; the largest of them,
    /// over `tol`.
    pub fn error_norm(&self, err: &[f64], y: &[f64], tol: f64) -> f64 {
        let n = self.fiber.n_beads;
        let mut worst: f64 = 0.0;
        for q in err[..4 * n].chunks_exact(4) {
            worst = worst.max(2.0 * q.iter().map(|c| c * c).sum::<f64>().sqrt());
        }
        let cm = (err[4 * n].powi(2) + err[4 * n + 1].powi(2) + err[4 * n + 2].powi(2)).sqrt();
        let r = (y[4 * n].powi(2) + y[4 * n + 1].powi(2) + y[4 * n + 2].powi(2)).sqrt();
        worst.max(cm / (1.0 + r)) / tol
    }

    /// A proposed state `y` against the wall (nothing to check without one): the first bead whose
    /// centre it puts on or beyond the wall plane, with its signed distance, as the error; else,
    /// given the step's local error estimate `err`, the error in the beads' gaps relative to the
    /// gaps, the largest |g(y) − g(y − err)| / g(y) over beads within 1σ of the wall (below the
    /// resistance cap a·ε_min, relative to the repulsion's decay length instead). The lubrication
    /// and the repulsion act on the gap, which near contact is far smaller than anything the
    /// orientation and centre-of-mass errors are measured against, so an adaptive step must
    /// resolve it in relative terms.
    pub fn wall_check(&mut self, y: &[f64], err: Option<&[f64]>) -> Result<f64, (usize, f64)> {
        if self.scene.wall == Wall::None {
            return Ok(0.0);
        }
        self.probe.update(&self.topology, y);
        let scene = self.scene;
        if let Some(beyond) = self.probe.position.iter().map(|p| scene.distance_from_wall(p.y)).enumerate().find(|(_, h)| *h <= 0.0 || h.is_nan()) {
            return Err(beyond);
        }
        let Some(err) = err else { return Ok(0.0) };
        self.probe_state.clear();
        self.probe_state.extend(y.iter().zip(err).map(|(y, e)| y - e));
        self.probe_other.update(&self.topology, &self.probe_state);
        let capped = 0.5 * scene.eps_min; // the gap a·ε_min below which the resistance is constant
        let mut worst: f64 = 0.0;
        for (p, q) in self.probe.position.iter().zip(&self.probe_other.position) {
            let (g, h) = (wall::gap(&scene, *p), wall::gap(&scene, *q));
            if g < NEAR_WALL {
                // Above the cap the resistance varies on the scale of the gap itself; below it only
                // the repulsion varies, on its decay length.
                let scale = if g > capped { g } else { wall::DECAY_LENGTH };
                worst = worst.max((g - h).abs() / scale);
            }
        }
        Ok(worst)
    }

    /// ṙ_cm into the tail of `dydt`: `found` where the instant found it with ω (interacting beads),
    /// else Eq. 21 for bead angular velocities `omega` (3N) of the configuration last assembled:
    /// μ [Σ_k drive_k − Σ_h W_h (ω_h × e_h)], W_h = Σ_k β_hk ζt_k. With equal, isotropic beads
    /// W_h = 0 (Σ_k β_hk = 0), so it does not depend on ω.
    fn write_centre_rate(&self, found: Option<Vec3>, omega: &[f64], dydt: &mut [f64]) {
        let n = self.fiber.n_beads;
        dydt[4 * n..4 * n + 3].copy_from_slice(&self.centre_velocity(found, omega).to_array());
    }

    /// ṙ_cm as [`Self::write_centre_rate`] writes it.
    fn centre_velocity(&self, found: Option<Vec3>, omega: &[f64]) -> Vec3 {
        let n = self.fiber.n_beads;
        found.unwrap_or_else(|| {
            let total = self.loads.drive.iter().fold(Vec3::ZERO, |a, &d| a + d);
            match &self.loads.sums {
                None => (1.0 / (n as f64 * ZETA_T)) * total,
                Some(sums) => {
                    let mut drag = Vec3::ZERO;
                    for h in 0..n {
                        let w = Vec3::new(omega[3 * h], omega[3 * h + 1], omega[3 * h + 2]);
                        drag += w.cross(self.config.axis[h]).scaled(sums.weight[h]);
                    }
                    (total - drag).scaled(sums.mobility)
                }
            }
        })
    }

    /// The fiber's stresslet at state `y` ([`crate::physics::stress`]): one evaluation (counted
    /// as a solve), then the fluid's force and torque on every bead. Free-draining they are each
    /// bead's resistance times its slip, ζt (u∞ − v_n) and ζr (Ω∞ − ω_n); with interactions, by
    /// each bead's balance, minus its loads: the joints', excluded volume's and wall's, and the
    /// hinge forces' (+f_j on bead j+1 at lever −b e_{j+1}, −f_j on bead j at +a e_j).
    pub fn stress_at(&mut self, y: &[f64]) -> Stresslet {
        self.assemble(y);
        self.solve();
        let n = self.fiber.n_beads;
        let omega = self.solution();
        let spin = |b: usize| Vec3::new(omega[3 * b], omega[3 * b + 1], omega[3 * b + 2]);
        let config = &self.config;
        let (a, b) = (self.topology.half_ball, self.topology.half_socket);
        // Bead velocities walked hinge to hinge from the base (bead k's relative to bead 0's), then
        // shifted to the centre's: walked once for their mean, again beside the forces (no buffer).
        let hinge_rate = |k: usize| if k == 0 { Vec3::ZERO } else { a * spin(k - 1).cross(config.axis[k - 1]) + b * spin(k).cross(config.axis[k]) };
        let mut v = Vec3::ZERO;
        let sum = (0..n).fold(Vec3::ZERO, |sum, k| {
            v += hinge_rate(k);
            sum + v
        });
        let shift = self.centre_velocity(self.instant.centre_velocity(), omega) - (1.0 / n as f64) * sum;
        let (flow, height, loads) = (self.scene.flow, self.scene.height, &self.loads);
        let hinges = self.instant.hinge_forces();
        let hinge = |j: usize| hinges.map_or(Vec3::ZERO, |f| Vec3::new(f[3 * j], f[3 * j + 1], f[3 * j + 2]));
        let mut stress = Stresslet::new(flow.reading_rate(config.centre_of_mass.y, height));
        let mut v = Vec3::ZERO;
        for (k, &x) in config.position.iter().enumerate() {
            v += hinge_rate(k);
            let slip = flow.velocity(x, height) - (v + shift);
            let spin_slip = flow.half_vorticity(x, height) - spin(k);
            let (force, torque) = match hinges {
                None => (slip.scaled(loads.zeta_t[k]), spin_slip.scaled(loads.zeta_r[k])),
                Some(_) => {
                    let inboard = if k > 0 { hinge(k - 1) } else { Vec3::ZERO };
                    let outboard = if k + 1 < n { hinge(k) } else { Vec3::ZERO };
                    let lever_torque = -(a * config.axis[k].cross(outboard)) - b * config.axis[k].cross(inboard);
                    (-(loads.force[k] + inboard - outboard), -(loads.moment[k] + lever_torque))
                }
            };
            stress.add(x - config.centre_of_mass, force, torque, slip, spin_slip);
        }
        stress
    }

    /// Velocity of bead k at the last evaluated state, given the centre-of-mass velocity:
    /// ṙ_k = ṙ_cm + Σ_h ω_h × b_hk.
    pub fn bead_velocity(&self, k: usize, v_cm: Vec3) -> Vec3 {
        let mut v = v_cm;
        for h in 0..self.fiber.n_beads {
            v += self.topology.beta(h, k) * self.omega(h).cross(self.config.axis[h]);
        }
        v
    }
    /// Number of beads N.
    pub fn n_beads(&self) -> usize {
        self.fiber.n_beads
    }
    /// Linear solves done so far (with Z and with Z + γhK alike).
    pub fn solves(&self) -> u64 {
        self.solves
    }
    /// Of them, evaluations of the rates (solves with Z).
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }
    /// Factorisations of Z + γhK done so far (each with a solve but bdf's on the iterative way's
    /// free-draining Newton matrix, which needs none).
    pub fn factorizations(&self) -> u64 {
        self.factorizations
    }
    /// The iterative way's work so far: its iterations (each one product M x) and the
    /// factorisations of its preconditioner; zeros for the direct ways.
    pub fn krylov_work(&self) -> KrylovWork {
        self.instant.krylov_work()
    }
    /// The fiber.
    pub fn fiber(&self) -> &Fiber {
        &self.fiber
    }
    /// The effects computed besides the joints.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
    /// Move the wall (and the flow profiles, which refer to it) to y = −`height`/2.
    pub fn set_height(&mut self, height: f64) {
        self.scene.height = height;
    }
    /// The chain's fixed geometry.
    pub fn topology(&self) -> &ChainTopology {
        &self.topology
    }
    /// The configuration of the last evaluated state.
    pub fn config(&self) -> &Configuration {
        &self.config
    }
    /// The configuration of state `y`, rebuilt in the model's own buffer (which every evaluation
    /// rebuilds, so this changes nothing an evaluation reads).
    pub fn configuration_of(&mut self, y: &[f64]) -> &Configuration {
        self.config.update(&self.topology, y);
        &self.config
    }
    /// Joint torques M^p per bead at the last evaluated state.
    pub fn joint_torques(&self) -> &[Vec3] {
        &self.loads.moment
    }
    /// Excluded-volume (and wall repulsion) forces F^p per bead at the last evaluated state.
    pub fn forces(&self) -> &[Vec3] {
        &self.loads.force
    }
    /// Diagonals of each bead's translational and rotational resistance at the last evaluated state.
    pub fn resistances(&self) -> (&[Vec3], &[Vec3]) {
        (&self.loads.zeta_t, &self.loads.zeta_r)
    }
    /// The grand mobility (6N×6N) of the last evaluated state, when the beads interact.
    pub fn grand_mobility(&self) -> Option<faer::MatRef<'_, f64>> {
        self.instant.interacting().map(|z| z.mobility())
    }
}

/// Euler-parameter rates (Eq. 30) for bead angular velocities `omega` (3N, lab frame), given the
/// beads' absolute `orientation`: q̇_b = ½ q_b ⊗ Ω_b, Ω_b = ω_b − ω_{b−1} in bead b's frame.
pub(crate) fn orientation_rates(orientation: &[Quat], y: &[f64], omega: &[f64], dydt: &mut [f64]) {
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
pub(crate) fn angular_velocities(orientation: &[Quat], y: &[f64], rates: &[f64], omega: &mut [f64]) {
    let mut w = Vec3::ZERO;
    for (b, abs) in orientation.iter().enumerate() {
        let q = Quat::from_slice(&y[4 * b..4 * b + 4]);
        let qdot = Quat::from_slice(&rates[4 * b..4 * b + 4]);
        let body = (2.0 / (q.w * q.w + q.v.dot(q.v))) * (Quat { w: q.w, v: -q.v } * qdot).v;
        w += abs.rotate(body);
        omega[3 * b..3 * b + 3].copy_from_slice(&w.to_array());
    }
}
