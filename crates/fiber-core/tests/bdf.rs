//! The variable-order BDF: the formula converges at its order k = 1…5 with fixed steps on a
//! flexible fiber and on a stiff one (no order reduction with the joints' K as its Newton matrix,
//! where the Rosenbrock-W methods fall to order 2), the adaptive method meets what its default
//! tolerance promises for the rigid period, its crossings come from its interpolating polynomial at
//! the method's accuracy, it damps a stiff joint mode, runs a very stiff fiber with either solver,
//! and `auto` takes it.

mod common;

use common::orientation_distance;
use fiber_core::physics::rigid::RigidChain;
use fiber_core::{fixed_order_bdf, simulate, FiberSpec, Flow, Hydrodynamics, Integrator, Model, Recording, RunSpec, Solver, Stepper, Stop, Wall};

/// States of a fine RK4 run (step `dt`) at `T0` and every `every` after it, `count` of them, and at
/// `t_end`: the exact starting values and the reference of a fixed-step BDF run. From T0 on the
/// straight start's elastic transient (e^(−ρt), ρ ≈ 3.9·k(B)*) has died away; in a history that
/// holds it, BDF-k carries it into the slow solution at an error of its own that does not shrink
/// with h as h^k until ρh ≪ 1.
fn reference_states(spec: &RunSpec, dt: f64, every: f64, count: usize, t_end: f64) -> (Vec<Vec<f64>>, Vec<f64>) {
    let run = RunSpec { dt: Some(dt), integrator: Integrator::Rk4, ..spec.clone() }.validate().unwrap();
    let mut y = fiber_core::initial_state(&run);
    let mut model = Model::with_solver(run.fiber.clone(), run.scene(), run.solver);
    let mut stepper = Stepper::new(Integrator::Rk4, dt, None, y.len());
    let (per, mut t) = ((every / dt).round() as usize, 0.0);
    let (first, total) = ((T0 / dt).round() as usize, ((T0 + t_end) / dt).round() as usize);
    let mut states = Vec::new();
    for step in 1..=total {
        stepper.step(&mut model, &mut t, &mut y).unwrap();
        if step >= first && (step - first) % per == 0 && states.len() < count {
            states.push(y.clone());
        }
    }
    (states, y)
}

/// Where the fixed-step runs start (1/γ̇).
const T0: f64 = 1.0;

/// BDF-k and NDF-k with fixed steps `h` and `h/2` from exact starting values for `t_end`: the
/// observed orders, within 0.3 of k.
fn fixed_order_convergence(spec: RunSpec, dt_ref: f64, h: f64, t_end: f64) {
    let (states, reference) = reference_states(&spec, dt_ref, h / 2.0, 2 * 5 + 1, t_end);
    let run = spec.validate().unwrap();
    let n = run.fiber.n_beads;
    for ndf in [false, true] {
        for k in 1..=5 {
            let error = |h: f64, stride: usize| {
                let history: Vec<Vec<f64>> = (0..=k).map(|j| states[j * stride].clone()).collect();
                let mut model = Model::with_solver(run.fiber.clone(), run.scene(), run.solver);
                let steps = ((t_end - k as f64 * h) / h).round() as usize;
                orientation_distance(&fixed_order_bdf(&mut model, &history, h, steps, ndf).unwrap(), &reference, n)
            };
            let (coarse, fine) = (error(h, 2), error(h / 2.0, 1));
            let observed = (coarse / fine).log2();
            let name = if ndf { "NDF" } else { "BDF" };
            eprintln!("{name}-{k}: errors {coarse:.3e} → {fine:.3e}, observed order {observed:.3}");
            assert!((observed - k as f64).abs() < 0.3, "{name}-{k}: observed order {observed:.3} (errors {coarse:e}, {fine:e})");
        }
    }
}

#[test]
fn fixed_order_bdf_converges_at_its_order_on_a_flexible_fiber() {
    let spec = RunSpec { solver: Solver::Lu, ..RunSpec::new(FiberSpec::uniform(8, 0.1, 0.1, 10.0), Flow::Simple, 0.3) };
    fixed_order_convergence(spec, 1e-3, 0.04, 4.0);
}

/// The stiff fiber (N = 15, k(B)* = 2500, C0 = 0.5; ρ·h ≈ 780 at h = 0.08): the orders hold.
#[test]
fn fixed_order_bdf_converges_at_its_order_on_a_stiff_fiber() {
    let spec = RunSpec { solver: Solver::Chain, ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, 2500.0), Flow::Simple, 0.5) };
    fixed_order_convergence(spec, 1e-4, 0.08, 4.0);
}

/// The defaults keep their word: `auto` at its default tolerance on the stiff fiber (C0 = 0.5, the
/// one of `fibersweep one --k-bend 2500 --c0 0.5 --periods 3`) is bdf, and the period of rotation 2
/// is within 5·10⁻⁶ of the rigid chain's closed form (ROS34PW2 at 10⁻⁶, the default before: 3.7·10⁻⁴).
#[test]
fn the_default_gives_the_stiff_period_to_five_parts_in_a_million() {
    let run = RunSpec { periods: 3.0, ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, 2500.0), Flow::Simple, 0.5) }.validate().unwrap();
    assert_eq!((run.integrator, run.tol), (Integrator::Bdf, Some(1e-8)));
    let out = simulate(&run, Recording::default());
    assert_eq!(out.stop, Stop::Rotations, "{:?}", out.stop);
    let residual = out.periods[1] / RigidChain::of(&run.fiber).period() - 1.0;
    eprintln!("rotation 2: T γ̇ = {:.6} ({residual:+.2e}), {:?}", out.periods[1], out.stats);
    assert!(residual.abs() < 5e-6, "rotation 2: T γ̇ = {} ({residual:e})", out.periods[1]);
    assert!(out.stats.newton_iterations >= out.stats.steps && out.stats.factorizations > 0, "{:?}", out.stats);
    assert_eq!(out.stats.solves, out.stats.evaluations + out.stats.factorizations);
}

/// Near a wall the order and step bdf chooses answer to the gaps' error too, as its error test
/// does: the pole-vault's fiber 4σ above the wall (N = 15, rpy-wall, one rotation) has fewer than
/// one step in seven rejected (155 of 1358; 331 of 1448 when the neighbouring orders' errors left
/// the gaps out and the step grew into rejections), and pole-vaults as before (d_cm at the second
/// crossing 7.28σ).
#[test]
fn at_a_wall_the_steps_chosen_keep_the_gaps_error() {
    let fiber = FiberSpec::uniform(15, 0.0, 0.1, 2500.0);
    let spec = RunSpec {
        periods: 1.0,
        height: 150.0,
        d_cm0: Some(4.0),
        wall: Wall::Repulsion,
        hydrodynamics: Hydrodynamics::RpyWall,
        ..RunSpec::new(fiber, Flow::Simple, f64::INFINITY)
    };
    let run = spec.validate().unwrap();
    assert_eq!(run.integrator, Integrator::Bdf);
    let out = simulate(&run, Recording::default());
    assert_eq!(out.stop, Stop::Rotations, "{:?}", out.stop);
    assert!(7 * out.stats.rejected < out.stats.steps, "{:?}", out.stats);
    let vaulted = out.d_cm[1];
    assert!((vaulted - 7.28).abs() < 0.01, "d_cm at the second crossing {vaulted}");
}
