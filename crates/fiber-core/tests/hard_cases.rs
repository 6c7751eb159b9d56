//! Hard cases stay finite and invariants hold: the exactly straight start, a fiber exactly along
//! the vorticity axis (C0 = 0) and exactly in the flow-gradient plane (C0 = ∞), unit Euler
//! parameters over 10⁶ steps, the centre of mass on its streamline over a run, and a step above
//! explicit Euler's stability limit reported as an error naming the step and time. Explicit Euler
//! (the paper's method) unless a test says otherwise; the fiber along Z also with the default
//! integrator, `auto`.

use fiber_core::physics::geometry::state_len;
use fiber_core::Model;
use fiber_core::Stepper;
use fiber_core::{simulate, Error, FiberSpec, Flow, Integrator, Recording, RunSpec, Stop};

fn spec(k_bend: f64, flow: Flow, c0: f64, periods: f64, dt: f64) -> RunSpec {
    RunSpec { periods, dt: Some(dt), integrator: Integrator::Euler, ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, k_bend), flow, c0) }
}

fn assert_finite(y: &[f64], what: &str) {
    assert!(y.iter().all(|v| v.is_finite()), "{what}: state not finite");
}

#[test]
fn fiber_along_the_vorticity_axis_stays_finite_and_spins_in_place() {
    let default = |flow| RunSpec { periods: 5.0, ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, 10.0), flow, 0.0) };
    for (flow, spec) in [Flow::Simple, Flow::Parabolic].into_iter().flat_map(|flow| [(flow, spec(10.0, flow, 0.0, 5.0, 0.01)), (flow, default(flow))]) {
        // C0 = 0: the end-to-end vector never crosses the XZ plane; the run ends at t_max. An
        // adaptive method bends it by about its tolerance: no crossing, and a bend within it.
        let run = spec.validate().unwrap();
        let flow = (flow, run.integrator);
        let out = simulate(&run, Recording::default());
        assert_eq!(out.stop, Stop::TimeLimit, "{flow:?}");
        assert_finite(&out.final_state, "C0 = 0");
        assert_eq!(out.crossings.len(), 1, "only the start lies in the XZ plane");
        // It stays along Z and straight: λxz stays 0 and its length is unchanged.
        assert!((out.max_length - out.min_length) / out.initial_length < 1e-12);
        // Explicit Euler: round-off; adaptive: each joint bent by at most twice the tolerance.
        let bend_allowed = run.tol.map_or(1e-20, |tol| 14.0 * 0.5 * run.fiber.k_bend[0] * (2.0 * tol).powi(2));
        assert!(out.final_energy < bend_allowed, "{flow:?}: bent by {}", out.final_energy);
    }
}

#[test]
fn fiber_in_the_flow_gradient_plane_rotates_for_five_periods() {
    for flow in [Flow::Simple, Flow::Parabolic] {
        let run = spec(10.0, flow, f64::INFINITY, 5.0, 0.005).validate().unwrap();
        let out = simulate(&run, Recording::default());
        assert_eq!(out.stop, Stop::Rotations, "{flow:?}");
        assert_finite(&out.final_state, "C0 = ∞");
        assert_eq!(out.periods.len(), 5);
        // It never leaves the XY plane: λxz = 90° at every crossing.
        for c in &out.crossings {
            assert!((c.lambda_xz - 90.0).abs() < 1e-9, "{flow:?}: λxz = {}", c.lambda_xz);
        }
        // And its centre of mass keeps y = 0 exactly up to round-off.
        assert!(out.final_centre_of_mass[1].abs() < 1e-10, "{flow:?}: y_cm = {}", out.final_centre_of_mass[1]);
    }
}

#[test]
fn centre_of_mass_stays_on_its_streamline_over_a_flexible_run() {
    for flow in [Flow::Simple, Flow::Parabolic] {
        let run = spec(10.0, flow, 0.2, 2.0, 0.005).validate().unwrap();
        let out = simulate(&run, Recording::default());
        assert_eq!(out.stop, Stop::Rotations);
        assert!(out.final_energy > 1e-3, "the fiber did bend");
        assert!(out.final_centre_of_mass[1].abs() < 1e-11, "{flow:?}: y_cm = {:e}", out.final_centre_of_mass[1]);
    }
}

#[test]
fn euler_parameters_stay_unit_over_a_million_steps() {
    let fiber = FiberSpec::uniform(4, 0.1, 0.1, 20.0).validate().unwrap();
    let run = RunSpec { dt: Some(0.004), ..RunSpec::new(FiberSpec::uniform(4, 0.1, 0.1, 20.0), Flow::Simple, 0.3) }.validate().unwrap();
    let mut y = fiber_core::initial_state(&run);
    let mut model = Model::new(fiber, fiber_core::Scene::unbounded(Flow::Simple, 25.0));
    let mut stepper = Stepper::new(Integrator::Euler, 0.004, None, state_len(4));
    let mut t = 0.0;
    let mut worst: f64 = 0.0;
    for _ in 0..1_000_000 {
        stepper.step(&mut model, &mut t, &mut y).unwrap();
        for q in y[..16].chunks_exact(4) {
            worst = worst.max((q.iter().map(|c| c * c).sum::<f64>().sqrt() - 1.0).abs());
        }
    }
    assert!(worst < 1e-12, "|q| − 1 reached {worst:e}");
    assert_eq!(stepper.stats.steps, 1_000_000);
}

#[test]
fn unstable_step_is_an_error_naming_step_and_time() {
    // k(B)* = 10⁵: explicit Euler needs dt < 2/(3.9·10⁵) ≈ 5e-6; dt = 1e-2 is 2000× too large.
    let run = spec(1e5, Flow::Simple, 0.5, 1.0, 1e-2).validate().unwrap();
    let out = simulate(&run, Recording::default());
    match &out.stop {
        Stop::Failed(e @ Error::Unstable { step, t, .. }) => {
            assert!(*step >= 1 && *t >= 0.0);
            let msg = e.to_string();
            assert!(msg.contains(&format!("step {step}")) && msg.contains("t = "), "{msg}");
        }
        other => panic!("expected an instability error, got {other:?}"),
    }
    assert_finite(&out.final_state, "the state at the failure");
    // Just above the limit, too (measured here: stable at dt = 2.1e-4, unstable from 2.2e-4 at
    // k(B)* = 2500, so ρ ≈ 3.7·k(B)*): growth by only about 1.1× per step still ends in the error,
    // and never in a run that reports rotations made of round-off.
    let run = spec(2500.0, Flow::Simple, 0.5, 1.0, 2.3e-4).validate().unwrap();
    let out = simulate(&run, Recording::default());
    assert!(matches!(out.stop, Stop::Failed(Error::Unstable { .. })), "{:?}", out.stop);
    assert_eq!(out.crossings.len(), 1, "spurious crossings: {:?}", out.crossings);
    // And just below it, the same fiber runs (a tenth of a rotation suffices to show stability).
    let mut below = spec(2500.0, Flow::Simple, 0.5, 1.0, 2.0e-4);
    below.t_max = Some(8.0);
    assert_eq!(simulate(&below.validate().unwrap(), Recording::default()).stop, Stop::TimeLimit);
}
