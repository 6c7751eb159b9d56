//! The drift rule and the convergence check on real runs, against what is known independently:
//! a rigid-like fiber does not drift (the paper: under 0.3° of λxz in 10 periods at k(B)* = 2500),
//! and a flexible one at k(B)* = 10, C0 = 0.1 in simple shear loses about 30° of λxz in 10
//! rotations in converged runs of an independent implementation of this model (the accuracy issue).

use fiber_core::{refined, simulate, Arrow, ConvergenceRule, DriftRule, FiberSpec, Flow, Integrator, Recording, RunSpec};

fn table2_run(k_bend: f64, c0: f64, integrator: Integrator, dt: Option<f64>, tol: Option<f64>) -> fiber_core::Run {
    RunSpec { periods: 10.0, integrator, dt, tol, ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, k_bend), Flow::Simple, c0) }.validate().unwrap()
}

#[test]
fn a_flexible_fiber_at_c0_0_1_drifts_down_and_the_answer_is_converged() {
    let run = table2_run(10.0, 0.1, Integrator::Bs32, None, Some(1e-6));
    let outcome = simulate(&run, Recording::default()).into_result().unwrap();
    let rule = DriftRule::default();
    let drift = outcome.drift(&rule);
    let fall = outcome.lambda_first() - outcome.lambda_last();
    println!(
        "k(B)* = 10, C0 = 0.1: λxz {:.2}° → {:.2}° in 10 rotations, rate {:.3} ± {:.3}°/rotation",
        outcome.lambda_first(),
        outcome.lambda_last(),
        drift.rate,
        drift.rate_stderr
    );
    assert_eq!(drift.arrow, Arrow::Down);
    assert!((25.0..45.0).contains(&fall), "λxz fell {fall}°; an independent implementation finds about 30°");
    let finer = simulate(&refined(&run), Recording::default()).into_result().unwrap();
    let verdict = ConvergenceRule::default().compare(&rule, &outcome, &finer);
    assert!(verdict.converged, "{verdict:?}");
    assert!((verdict.check_lambda_last - outcome.lambda_last()).abs() < 0.01);
}

#[test]
fn a_rigid_like_fiber_shows_no_drift_and_a_coarse_euler_step_is_caught_unconverged() {
    let rule = DriftRule::default();
    let stiff = simulate(&table2_run(2500.0, 0.1, Integrator::Ros2, Some(0.01), None), Recording::default()).into_result().unwrap();
    let drift = stiff.drift(&rule);
    assert_eq!(drift.arrow, Arrow::None, "{drift:?}");
    assert!((stiff.lambda_last() - stiff.lambda_first()).abs() < 0.3);
    // Explicit Euler at k(B)* = 100 near its stability limit (2/ρ ≈ 0.0054) is degrees off after a
    // few rotations (README, "What accuracy costs"); halving the step must expose it.
    let mut coarse = table2_run(100.0, 0.2, Integrator::Euler, Some(0.005), None);
    coarse.periods = 3.0;
    let a = simulate(&coarse, Recording::default()).into_result().unwrap();
    let b = simulate(&refined(&coarse), Recording::default()).into_result().unwrap();
    let verdict = ConvergenceRule::default().compare(&rule, &a, &b);
    println!("Euler dt = 0.005 against 0.0025: λxz {:.3}° against {:.3}°", a.lambda_last(), verdict.check_lambda_last);
    assert!(!verdict.converged, "{verdict:?}");
}
