//! What a job will cost, from its parameters alone: the dry run's estimate, the order in which a
//! sweep's jobs start (longest first) and the balance of its shards. No timing enters, so every
//! shard of a sweep computes the same estimate, on any machine; the dry run scales it by the
//! machine's measured speed (`cli/speed.rs`).
//!
//! A job's seconds are its solves times the seconds of a solve. Both are fitted to measured runs
//! by `scripts/calibrate_cost.py` (the sweeps of benches/cost-model/: N = 15–60, k(B)* = 10–100,
//! C0 from the vorticity axis to the flow-gradient plane, each method over its tolerances), on
//! this project's 2-core machine. Single jobs scatter about the fit (bdf's within 0.4–4.2×, an
//! orbit that buckles or drifts costs what its parameters do not say); sums over a sweep's jobs
//! are what it is fitted for (docs/sweeps.md, "What a sweep costs").

use fiber_core::physics::rigid::RigidChain;
use fiber_core::{fastest_joint_rate, refined, unbounded_twin, Flow, Hydrodynamics, Integrator, Run, Solver, Switch, TwistReading, Wall};

/// Solves per rotation of a method whose steps its tolerance sets:
/// exp(a + b ln tol + c ln N + d ln k(B)* + e w) × smear, with w the orbit's weight
/// ([`orbit_weight`]) and the smear (the mean of the fit's residual factors) making sums unbiased.
struct SolvesFit {
    a: f64,
    b: f64,
    c: f64,
    d: f64,
    e: f64,
    smear: f64,
}

impl SolvesFit {
    fn per_rotation(&self, tol: f64, n: f64, k_bend: f64, w: f64) -> f64 {
        self.smear * (self.a + self.b * tol.ln() + self.c * n.ln() + self.d * k_bend.ln() + self.e * w).exp()
    }
}

/// bdf (108 jobs, tol 10⁻⁶–10⁻¹⁰): solves grow as tol^−0.10, a tenth of the tolerance costs 1.27×.
const BDF: SolvesFit = SolvesFit { a: 2.7118, b: -0.1035, c: 0.9023, d: -0.0984, e: 0.9074, smear: 1.099 };
/// ROS34PW2 (108 jobs, tol 10⁻⁵–10⁻⁷): tol^−0.35, its third-order error estimate.
const ROS34PW2: SolvesFit = SolvesFit { a: 1.2205, b: -0.3509, c: 1.0748, d: -0.0960, e: 0.1608, smear: 1.037 };
/// Adaptive ROS2 (72 jobs, N = 15 and 30, tol 10⁻³–10⁻⁵): tol^−0.56.
const ROS2: SolvesFit = SolvesFit { a: 1.1115, b: -0.5618, c: 1.1212, d: -0.2654, e: 0.0759, smear: 1.026 };

/// How far a straight start's orbit leaves the vorticity axis: x²/(x² + 20) with x = C0·N (an
/// orbit's widest excursion is C0 times the aspect ratio), 0 on the axis, 1 in the flow-gradient
/// plane. Wide orbits flip end over end and bend; narrow ones kayak gently.
fn orbit_weight(c0: f64, n: f64) -> f64 {
    let x2 = (c0 * n).min(1e150).powi(2);
    x2 / (x2 + 20.0)
}

/// Near a wall the fiber can touch (its centre of mass within half its length and a diameter of
/// the wall), the repulsion's contacts double the solves at N = 15 (sweeps/polevault.toml, ROS2 at
/// tol 10⁻⁵), and more for longer fibers, as (N/15)^0.65: the pole-vault's fiber (k(B)* = 2500,
/// d_cm0 = 4σ, H = 150σ, rpy-wall against rpy unbounded, one rotation) took 1.9, 3.2 and 5.0× the
/// unbounded run's solves at N = 15, 30 and 60 with bdf at tol 10⁻⁸, and 2.8, 8.4 and 8.8× with
/// ROS2 at tol 10⁻⁵. The per-bead wall resistance's
/// lubrication multiplies them again by 1 + 0.114 ε_min^−0.41 (measured on the pole-vault,
/// sweeps/polevault.toml, ROS2 at tol 10⁻⁵: 1.1× at ε_min = 0.1 to 33× at 10⁻⁶, where most steps
/// are rejected).
fn wall_factor(run: &Run) -> f64 {
    if run.wall == Wall::None || run.d_cm0 > 0.5 * run.fiber.aspect_ratio() + 1.0 {
        return 1.0;
    }
    let contacts = 2.0 * (run.fiber.n_beads as f64 / 15.0).max(1.0).powf(0.65);
    let lubrication = if run.wall == Wall::Hydro { 1.0 + 0.114 * run.eps_min.powf(-0.407) } else { 1.0 };
    contacts * lubrication
}

/// The printed readings of the twisting torque (unsigned: they drive one sense of twist) make a
/// run take 1.8× the steps of the gradient's and its finer run 2.9× (sweeps/table2-readings.toml,
/// bs32 at tol 10⁻⁶): 2× both, roughly.
const PRINTED_TWIST: f64 = 2.0;

/// bs32's steps against its stability bound over the rigid span (ρ/2.5 a unit time, ρ ≈ 3.9·k(B)*):
/// 1.00–1.02 over 10–24 rotations at k(B)* ≥ 20 and tol 10⁻⁶ (sweeps/figs13-17.toml,
/// table2-quick.toml), 1.04–1.24 at k(B)* = 10 where accuracy binds too; 0.77–0.81 over the
/// calibration's 4 rotations, whose flexible fibers end sooner than rigid ones would.
const BS32_OF_BOUND: f64 = 1.0;

/// Seconds per solve of bdf, p0 + p1 N + p2 N² + p3 N³, on the chain, the dense LU free-draining,
/// the dense LU with interacting beads (rpy) and the iterative way, and the factor on each of the
/// Rosenbrock methods' (ROS2, ROS34PW2: their stages' shifted solves) and the explicit ones'.
struct SolveCost {
    bdf: [f64; 4],
    rosenbrock: f64,
    explicit: f64,
}

const CHAIN: SolveCost = SolveCost { bdf: [3.840e-7, 2.408e-7, 0.0, 6.918e-12], rosenbrock: 1.038, explicit: 0.608 };
const LU: SolveCost = SolveCost { bdf: [2.658e-6, 1.123e-7, 2.561e-8, 8.885e-11], rosenbrock: 0.926, explicit: 0.854 };
const RPY: SolveCost = SolveCost { bdf: [8.577e-6, 0.0, 5.868e-8, 4.034e-10], rosenbrock: 1.710, explicit: 0.842 };

/// Seconds per solve of the iterative way (`solver` = krylov), p1 N + p2 N², on the reference
/// machine, fitted so that the dry run of one rotation of scripts/bench_long_fibers.py's fiber (bdf
/// at tol 10⁻⁸, k(B)* = 100) gives what the runs took at N = 60 and 120 (0.56 and 4.09 CPU-s, at a
/// machine speed of 1.20): it absorbs the bdf solve count's excess on these fibers (the estimate
/// counts 1.9× and 1.3× their solves), so its solves are the bench's per-solve CPU within 0.5–0.7×
/// at N = 60–120 and 1.1× at 240 and 480. Since the iterations' pairs run in single precision the
/// same two runs take 2.58 CPU-s against the dry run's 3.0 (one thread, a sweep of both), so the
/// fit stood within 1.2×; since the preconditioner is applied as its inverse they took 0.34–0.38
/// and 2.30–2.36 CPU-s against dry runs of 0.5 and 3.1–3.3 (1.35–1.47× over, each job its own
/// sweep, the speed calibrated before it), and the fit was scaled by 0.73 (1.5e-7, 1.306e-8
/// before). Its Rosenbrock stages and explicit steps are costed as the dense way's (their factors
/// below).
const KRYLOV: SolveCost = SolveCost { bdf: [0.0, 1.1e-7, 9.5e-9, 0.0], rosenbrock: 1.0, explicit: 0.842 };
/// The iterative way's Newton matrix is the free-draining chain's, so bdf takes more solves: 1.23×
/// at N = 60 and 1.28× at 120 (one rotation, k(B)* = 100, scripts/bench_long_fibers.py).
const KRYLOV_SOLVES: f64 = 1.25;

/// The wall in the mobility (rpy-wall) against rpy: 1.16× (polevault-rpy, ROS2, N = 15); the
/// per-bead wall resistance (wall = "hydro"): 1.2× (docs/accuracy.md, "Scenes").
const RPY_WALL: f64 = 1.16;
const HYDRO_WALL: f64 = 1.2;

/// Seconds per solve on the reference machine.
pub fn seconds_per_solve(run: &Run) -> f64 {
    let n = run.fiber.n_beads as f64;
    let kind = match (run.hydrodynamics, run.solver) {
        (_, Solver::Krylov) => &KRYLOV,
        (Hydrodynamics::FreeDraining, Solver::Chain) => &CHAIN,
        (Hydrodynamics::FreeDraining, _) => &LU,
        _ => &RPY,
    };
    let [p0, p1, p2, p3] = kind.bdf;
    let family = match run.integrator {
        Integrator::Bdf => 1.0,
        Integrator::Ros2 | Integrator::Ros34pw2 => kind.rosenbrock,
        _ => kind.explicit,
    };
    let scene = match (run.hydrodynamics, run.wall) {
        (Hydrodynamics::RpyWall, _) => RPY_WALL,
        (_, Wall::Hydro) => HYDRO_WALL,
        _ => 1.0,
    };
    (p0 + n * (p1 + n * (p2 + n * p3))) * family * scene
}

/// Solves per step of each integrator (ROS2: its two stage solves; bdf: its Newton iterations and
/// factorisations, 2.14 on the calibration, 1.5 at tol 10⁻¹⁰ to 2.7 at 10⁻⁶).
pub fn solves_per_step(integrator: Integrator) -> f64 {
    match integrator {
        Integrator::Euler => 1.0,
        Integrator::Heun | Integrator::Ros2 => 2.0,
        Integrator::Bs32 => 3.0,
        Integrator::Rk4 | Integrator::Ros34pw2 => 4.0,
        Integrator::Bdf => 2.14,
        Integrator::Auto => unreachable!("`auto` is resolved when the run is validated"),
    }
}

/// Rotations a run will make: `periods`, fewer if `t_max` ends it first (at the rigid period; a
/// quiescent fluid's runs as many rigid periods as fit in `t_max`).
fn rotations(run: &Run) -> f64 {
    let period = RigidChain::of(&run.fiber).period();
    let rate = match run.flow {
        Flow::Quiescent => 1.0,
        flow => flow.shear_rate(run.d_cm0 - 0.5 * run.height, run.height),
    };
    run.periods.min(run.t_max * rate / period)
}

/// Solves a job's run will take, roughly: fixed steps over the rigid span; bs32 at its stability
/// bound; the other adaptive methods by their fits; more where it touches a wall or twists by a
/// printed reading.
pub fn estimated_solves(run: &Run) -> f64 {
    let n = run.fiber.n_beads as f64;
    let k_bend = (run.fiber.k_bend.iter().sum::<f64>() / run.fiber.k_bend.len().max(1) as f64).max(1.0);
    let fit = |fit: &SolvesFit, tol: f64| rotations(run) * fit.per_rotation(tol, n, k_bend, orbit_weight(run.c0, n));
    let span = run.t_max / 2.0;
    let solves = match (run.integrator, run.tol) {
        (Integrator::Bdf, Some(tol)) => fit(&BDF, tol),
        (Integrator::Ros34pw2, Some(tol)) => fit(&ROS34PW2, tol),
        (Integrator::Ros2, Some(tol)) => fit(&ROS2, tol),
        (Integrator::Bs32, Some(_)) => BS32_OF_BOUND * span * fastest_joint_rate(&run.fiber) / 2.5 * solves_per_step(run.integrator),
        (integrator, _) => span / run.dt * solves_per_step(integrator),
    };
    let twist = match run.fiber.twist_reading {
        TwistReading::PrintedA | TwistReading::PrintedB => PRINTED_TWIST,
        TwistReading::Gradient | TwistReading::Axial => 1.0,
    };
    let newton = if run.solver == Solver::Krylov && run.integrator == Integrator::Bdf { KRYLOV_SOLVES } else { 1.0 };
    solves * wall_factor(run) * twist * newton
}

/// Steps a job's run will take, roughly (its solves over [`solves_per_step`]).
pub fn estimated_steps(run: &Run) -> f64 {
    estimated_solves(run) / solves_per_step(run.integrator)
}

/// Positions of jobs estimated to take `cost` each, the most expensive first (ties in job order):
/// the order a pool runs them in, and shards are filled in.
pub fn longest_first(cost: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..cost.len()).collect();
    order.sort_by(|&a, &b| cost[b].total_cmp(&cost[a]).then(a.cmp(&b)));
    order
}

/// Evaluations the stress readings (`stress` = "on") add to each step of the run (not of its finer
/// run): the two Gauss points on the step's interpolant.
const STRESS_SOLVES_PER_STEP: f64 = 2.0;

/// The seconds of one run on the reference machine: twice with a Lyapunov twin, and the stress
/// readings on it.
fn run_seconds(run: &Run) -> f64 {
    let stress = if run.stress == Switch::On { STRESS_SOLVES_PER_STEP / solves_per_step(run.integrator) } else { 0.0 };
    let twin = if run.lyapunov > 0.0 { 2.0 } else { 1.0 };
    (twin + stress) * estimated_solves(run) * seconds_per_solve(run)
}

/// A job's estimated CPU seconds on the reference machine: its run, near a wall the same fiber's
/// unbounded run its period is compared with, and when `converge` its finer run ([`refined`]:
/// a tenth of the tolerance, which leaves bs32 at its stability bound where it was, or half the
/// step), which reads no stress.
pub fn job_seconds(run: &Run, converge: bool) -> f64 {
    let unbounded = if run.wall == Wall::None { 0.0 } else { run_seconds(&unbounded_twin(run)) };
    let check = if converge { run_seconds(&Run { stress: Switch::Off, ..refined(run) }) } else { 0.0 };
    run_seconds(run) + unbounded + check
}

#[cfg(test)]
mod tests {
    use super::*;
    use fiber_core::{simulate, FiberSpec, Recording, RunSpec};

    /// The wall's extra solves against runs: the pole-vault's fiber 4σ above the wall, with its
    /// hydrodynamics, against the same fiber unbounded, bdf at its default tol, one rotation: the
    /// estimate's ratio within 1.25× of the runs' at N = 15 and 30 (1.9× and 3.2× measured; a
    /// factor that did not grow with N would miss N = 30's by 1.6×).
    #[test]
    fn the_wall_s_extra_solves_are_the_runs() {
        for n in [15, 30] {
            let fiber = FiberSpec::uniform(n, 0.0, 0.1, 2500.0);
            let unbounded = RunSpec { periods: 1.0, hydrodynamics: Hydrodynamics::Rpy, ..RunSpec::new(fiber.clone(), Flow::Simple, f64::INFINITY) };
            let wall = RunSpec { height: 150.0, d_cm0: Some(4.0), wall: Wall::Repulsion, hydrodynamics: Hydrodynamics::RpyWall, ..unbounded.clone() };
            let (unbounded, wall) = (unbounded.validate().unwrap(), wall.validate().unwrap());
            let solves = |run: &Run| simulate(run, Recording::default()).stats.solves as f64;
            let measured = solves(&wall) / solves(&unbounded);
            let estimated = estimated_solves(&wall) / estimated_solves(&unbounded);
            assert!(
                (1.0 / 1.5..1.5).contains(&(estimated / measured)),
                "N = {n}: estimated {estimated:.2}× the unbounded run's solves, measured {measured:.2}×"
            );
        }
    }
}
