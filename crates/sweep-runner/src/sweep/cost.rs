//! What a job will cost, from its parameters alone: the dry run's estimate, the order in which a
//! sweep's jobs start (longest first) and the balance of its shards. No timing enters, so every
//! shard of a sweep computes the same estimate, on any machine.

use fiber_core::{fastest_joint_rate, ros34pw2_step, Hydrodynamics, Integrator, Run, Solver, Switch, Wall};

/// Seconds per evaluation of the rates (one solve), calibrated on this project's 2-core machine
/// (`examples/solver_cost.rs`, docs/solver_cost.csv; within 25 % there from N = 15 to 1000):
/// the dense LU 1.3·10⁻⁷ N + 2·10⁻⁸ N² + 3.2·10⁻¹⁰ N³, the chain 1.5·10⁻⁷ N; the wall's
/// resistance adds a fifth (docs/accuracy.md, "Scenes"). Interacting beads cost 2.5× the dense
/// LU (rpy) and 3.5× (rpy-wall), and ROS2's stages with Z + γhK 2.2× that
/// (`examples/hydrodynamics_cost.rs`, docs/hydrodynamics_cost.csv: 2.4–2.8× and 2.7–4.1× from
/// N = 15 to 120, the stages 5.3–6.6× the free-draining ones).
pub fn seconds_per_solve(run: &Run) -> f64 {
    let n = run.fiber.n_beads as f64;
    let dense = 1.3e-7 * n + 2e-8 * n * n + 3.2e-10 * n * n * n;
    let interactions = match run.hydrodynamics {
        Hydrodynamics::FreeDraining => None,
        Hydrodynamics::Rpy => Some(2.5),
        Hydrodynamics::RpyWall => Some(3.5),
    };
    if let Some(factor) = interactions {
        return dense * factor * if run.integrator.is_stiffness_aware() { 2.2 } else { 1.0 };
    }
    let solve = match run.solver {
        Solver::Lu => dense,
        Solver::Chain => 1.5e-7 * n,
    };
    // ROS34PW2's stages add a correction with Z + γhK to each solve: 1.5× (N = 15, the chain);
    // bdf's Newton iterations likewise, with its history's arithmetic: 2.2× (Table II, the chain:
    // 7.0 µs a solve against bs32's 3.2 back to back).
    let stages = match run.integrator {
        Integrator::Ros34pw2 => 1.5,
        Integrator::Bdf => 2.2,
        _ => 1.0,
    };
    solve * stages * if run.wall == Wall::Hydro { 1.2 } else { 1.0 }
}

/// bdf's solves per step (Newton iterations and the factorisations amortised over the steps),
/// its mean step at `tol`, and the cost of its refinement to a tenth of the tolerance, measured on
/// the Table II main job at tol 10⁻⁸ (84 jobs, N = 15: 1.86 solves a step, a mean step of 0.127,
/// 0.10 at k(B)* = 10 to 0.15 at 100; the check at 10⁻⁹ took 1.38× the time) and as tol^0.17
/// between 10⁻⁶ and 10⁻⁸ (the stiff fiber's 0.29 and 0.14).
const BDF_SOLVES_PER_STEP: f64 = 1.86;
const BDF_REFINEMENT: f64 = 1.38;
fn bdf_step(tol: f64) -> f64 {
    0.127 * (tol / 1e-8).powf(0.17)
}

/// Solves per step of each integrator (ROS2: its two stage solves).
pub fn solves_per_step(integrator: Integrator) -> f64 {
    match integrator {
        Integrator::Euler => 1.0,
        Integrator::Heun | Integrator::Ros2 => 2.0,
        Integrator::Bs32 => 3.0,
        Integrator::Rk4 | Integrator::Ros34pw2 => 4.0,
        Integrator::Bdf => BDF_SOLVES_PER_STEP,
        Integrator::Auto => unreachable!("`auto` is resolved when the run is validated"),
    }
}

/// Steps a job will take, roughly: fixed steps exactly over the expected run time (`periods`
/// rigid periods); adaptive explicit steps at their stability bound (ρ ≈ 3.9·k(B)*, BS32 stable to
/// about 2.5/ρ), which is what bs32 takes at tol ≤ 1e-6 for k(B)* ≥ 10 (measured: 156 steps per
/// unit time at k(B)* = 100, 17 at 10); adaptive ROS34PW2 at its accuracy-bound step
/// ([`ros34pw2_step`]); adaptive ROS2 as if at its first step.
pub fn estimated_steps(run: &Run) -> f64 {
    let span = run.t_max / 2.0;
    match (run.integrator, run.tol) {
        (Integrator::Bs32, Some(_)) => span * fastest_joint_rate(&run.fiber) / 2.5,
        (Integrator::Ros34pw2, Some(tol)) => span / ros34pw2_step(tol),
        (Integrator::Bdf, Some(tol)) => span / bdf_step(tol),
        _ => span / run.dt,
    }
}

/// Cost of a converged outcome's finer run relative to the run: half the step doubles it; a tenth
/// of the tolerance leaves a stability-bound explicit run where it was (measured: the Table II
/// checks cost 0.99× their runs) and costs a third-order method 10^(1/3) ≈ 2.2× when accuracy binds.
fn refinement_cost(run: &Run) -> f64 {
    match (run.integrator, run.tol) {
        (_, None) => 2.0,
        (Integrator::Ros34pw2, Some(_)) => 10f64.cbrt(),
        (Integrator::Bdf, Some(_)) => BDF_REFINEMENT,
        (_, Some(_)) => 1.0,
    }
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

/// A job's estimated CPU seconds (with its finer run when `converge`; twice that with a Lyapunov
/// twin; the stress readings on the run itself).
pub fn job_seconds(run: &Run, converge: bool) -> f64 {
    let per_step = solves_per_step(run.integrator);
    let stress = if run.stress == Switch::On { STRESS_SOLVES_PER_STEP / per_step } else { 0.0 };
    let runs = 1.0 + stress + if converge { refinement_cost(run) } else { 0.0 };
    let twin = if run.lyapunov > 0.0 { 2.0 } else { 1.0 };
    twin * runs * estimated_steps(run) * per_step * seconds_per_solve(run)
}
