//! The fiber the benchmarks price (shared by `benches/step.rs` and `examples/solver_cost.rs`; a
//! directory, so that cargo does not take it for a benchmark of its own).

use fiber_core::physics::geometry::state_len;
use fiber_core::Model;
use fiber_core::Stepper;
use fiber_core::{FiberSpec, Flow, Integrator, RunSpec, Scene, Solver};

/// N beads, k1 = k2 = 0.1, k(B)* = 10, F0* = 1, simple shear, bent by 200 explicit-Euler steps
/// from a straight start at C0 = 0.5, so Z is at no special configuration.
pub fn warmed_up(n: usize, solver: Solver) -> (Model, Vec<f64>) {
    let run = RunSpec { periods: 0.2, dt: Some(0.002), solver, ..RunSpec::new(FiberSpec::uniform(n, 0.1, 0.1, 10.0), Flow::Simple, 0.5) }.validate().unwrap();
    let mut model = Model::with_solver(run.fiber.clone(), Scene::unbounded(run.flow, run.height), solver);
    let mut y = fiber_core::initial_state(&run);
    let mut stepper = Stepper::new(Integrator::Euler, run.dt, None, state_len(n));
    let mut t = 0.0;
    for _ in 0..200 {
        stepper.step(&mut model, &mut t, &mut y).unwrap();
    }
    (model, y)
}
