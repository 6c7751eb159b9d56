//! Integrators: each fixed-step method converges at its order on a smooth problem, the adaptive
//! pair meets its tolerance on the rigid-period problem, and the stiffness-aware ROS2 runs a
//! fiber of k(B)* = 10⁵ at steps 10³× above explicit Euler's limit with its invariants intact,
//! with either solver of Z + γhK (dense LU, or the chain's hinge forces).

use fiber_core::physics::geometry::state_len;
use fiber_core::physics::rigid::RigidChain;
use fiber_core::Model;
use fiber_core::Stepper;
use fiber_core::{simulate, FiberSpec, Flow, Integrator, Recording, RunSpec, Solver, Stop};

/// A flexible fiber (N = 8, k(B)* = 10) bending in simple shear from its straight start: the state at t = 4.
fn smooth_end_state(integrator: Integrator, solver: Solver, dt: f64) -> Vec<f64> {
    let run = RunSpec { dt: Some(dt), ..RunSpec::new(FiberSpec::uniform(8, 0.1, 0.1, 10.0), Flow::Simple, 0.3) }.validate().unwrap();
    let mut y = fiber_core::initial_state(&run);
    let mut model = Model::with_solver(run.fiber.clone(), fiber_core::Scene::unbounded(run.flow, run.height), solver);
    let mut stepper = Stepper::new(integrator, dt, None, state_len(8));
    let mut t = 0.0;
    for _ in 0..(4.0 / dt).round() as usize {
        stepper.step(&mut model, &mut t, &mut y).unwrap();
    }
    y
}

/// Orientation error in radians (largest over beads) between two states.
fn distance(a: &[f64], b: &[f64]) -> f64 {
    a[..32]
        .chunks_exact(4)
        .zip(b[..32].chunks_exact(4))
        .map(|(p, q)| {
            let d = p.iter().zip(q).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
            let s = p.iter().zip(q).map(|(x, y)| (x + y).powi(2)).sum::<f64>().sqrt();
            2.0 * d.min(s)
        })
        .fold(0.0, f64::max)
}

#[test]
fn fixed_step_methods_converge_at_their_order() {
    let reference = smooth_end_state(Integrator::Rk4, Solver::Lu, 0.0025);
    let methods = [(Integrator::Euler, 0.01), (Integrator::Heun, 0.04), (Integrator::Rk4, 0.04), (Integrator::Ros2, 0.0025)];
    for ((method, dt), solver) in methods.into_iter().map(|m| (m, Solver::Lu)).chain([((Integrator::Ros2, 0.0025), Solver::Chain)]) {
        let e1 = distance(&smooth_end_state(method, solver, dt), &reference);
        let e2 = distance(&smooth_end_state(method, solver, dt / 2.0), &reference);
        let observed = (e1 / e2).log2();
        let p = method.order() as f64;
        let name = format!("{} ({})", method.name(), solver.name());
        eprintln!("{name}: errors {e1:.3e} → {e2:.3e}, observed order {observed:.3}");
        assert!((observed - p).abs() < 0.25, "{name}: observed order {observed:.3} (errors {e1:e}, {e2:e}), expected {p}");
    }
}

#[test]
fn adaptive_bs32_meets_its_tolerance_on_the_rigid_period() {
    // k(B)* = 100 keeps the explicit pair's stability-bounded step affordable; the rigid-period
    // reference is a tight ROS2 run of the same fiber (its finite-stiffness period differs from
    // the analytic rigid one by about 10⁻²).
    let spec = |integrator, tol, dt| RunSpec {
        periods: 1.0,
        tol,
        dt,
        integrator,
        ..RunSpec::new(FiberSpec::uniform(10, 0.1, 0.1, 100.0), Flow::Simple, f64::INFINITY)
    };
    let reference = simulate(&spec(Integrator::Rk4, None, Some(5e-4)).validate().unwrap(), Recording::default());
    let t_ref = reference.periods[0];
    for tol in [1e-5, 1e-7] {
        let out = simulate(&spec(Integrator::Bs32, Some(tol), None).validate().unwrap(), Recording::default());
        assert_eq!(out.stop, Stop::Rotations);
        let err = (out.periods[0] - t_ref).abs() / t_ref;
        // Global error of a period-long run stays within a small multiple of the local tolerance.
        assert!(err < 10.0 * tol, "tol {tol}: period error {err:e}");
        assert!(out.stats.rejected < out.stats.steps / 10, "{:?}", out.stats);
    }
}

#[test]
fn ros2_runs_a_very_stiff_fiber_far_above_the_explicit_limit() {
    for solver in Solver::ALL {
        ros2_runs_a_very_stiff_fiber(*solver);
    }
}

fn ros2_runs_a_very_stiff_fiber(solver: Solver) {
    // k(B)* = 10⁵: explicit Euler needs dt < 5e-6; ROS2 takes dt = 5e-3.
    let spec = RunSpec {
        periods: 1.0,
        dt: Some(5e-3),
        integrator: Integrator::Ros2,
        solver,
        ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, 1e5), Flow::Simple, 0.5)
    };
    let run = spec.validate().unwrap();
    let out = simulate(&run, Recording::default());
    assert_eq!(out.stop, Stop::Rotations, "{:?}", out.stop);
    assert!(out.final_state.iter().all(|v| v.is_finite()));
    // Rigid: the analytic period to 10⁻⁴ (finite-stiffness residual ∝ 1/k(B)* ≈ 8e-6 here), no
    // length change, no drift of λxz.
    let analytic = RigidChain::of(&run.fiber).period();
    assert!((out.periods[0] / analytic - 1.0).abs() < 1e-4, "{} vs {analytic}", out.periods[0]);
    assert!((out.max_length - out.min_length) / out.initial_length < 1e-6);
    let first = out.crossings[0].lambda_xz;
    assert!(out.crossings.iter().all(|c| (c.lambda_xz - first).abs() < 0.01), "{:?}", out.crossings);
    for q in out.final_state[..60].chunks_exact(4) {
        assert!((q.iter().map(|c| c * c).sum::<f64>().sqrt() - 1.0).abs() < 1e-12);
    }
}
