//! The readings of the twisting torque (Eq. 25, `twist_reading`): where they agree, where they
//! differ and how, and that the unsigned printed readings restore one sense of twist and drive the
//! other.

mod common;

use common::*;
use fiber_core::math::{Quat, Vec3};
use fiber_core::physics::geometry::{straight_state, Configuration};
use fiber_core::physics::joints;
use fiber_core::Model;
use fiber_core::{simulate, FiberSpec, Flow, Integrator, Recording, RunSpec, Scene, Solver, Stop, TwistReading};

fn fiber(n: usize, k_bend: f64, k_twist: f64, reading: TwistReading) -> fiber_core::Fiber {
    let mut spec = FiberSpec::uniform(n, 0.1, 0.1, k_bend);
    spec.k_twist = Some(fiber_core::PerJoint::Uniform(k_twist));
    spec.twist_reading = reading;
    spec.f0 = 0.0;
    spec.validate().unwrap()
}

/// The joint torques of `y` under `reading`.
fn torques(n: usize, reading: TwistReading, y: &[f64]) -> Vec<Vec3> {
    let mut model = Model::new(fiber(n, 10.0, 4.0, reading), Scene::unbounded(Flow::Quiescent, 25.0));
    model.assemble(y);
    model.joint_torques().to_vec()
}

/// A straight fiber along `axis` with joint 1 (beads 1 → 2) twisted by `phi` about the axis.
fn twisted_straight(axis: Vec3, phi: f64) -> Vec<f64> {
    let mut y = straight_state(4, axis, Vec3::ZERO);
    y[8..12].copy_from_slice(&Quat::from_axis_angle(Vec3::X, phi).to_array());
    y
}

fn close(a: &[Vec3], b: &[Vec3], sign: f64) -> bool {
    let scale = a.iter().map(|v| v.norm()).fold(0.0, f64::max);
    a.iter().zip(b).all(|(x, y)| (*x - sign * *y).norm() <= 1e-12 * scale)
}

#[test]
fn on_a_straight_twisted_joint_the_readings_agree_up_to_the_sense_of_twist() {
    let axis = Vec3::new(0.3, 0.5, 0.8).normalized();
    for phi in [0.3, -0.3, 1.2, -1.2] {
        let y = twisted_straight(axis, phi);
        let gradient = torques(4, TwistReading::Gradient, &y);
        assert!(gradient[2].norm() > 1.0, "the twist acts: {:?}", gradient[2]);
        assert!(gradient[2].cross(axis).norm() < 1e-12 * gradient[2].norm(), "along the fiber's axis");
        // Restoring: the outboard bead is turned back against +phi about the axis.
        assert!(gradient[2].dot(axis) * phi < 0.0);
        assert!(close(&torques(4, TwistReading::Axial, &y), &gradient, 1.0), "axial = gradient at φ = {phi}");
        // printed-a restores positive twist, drives negative; printed-b the reverse.
        let sense = phi.signum();
        assert!(close(&torques(4, TwistReading::PrintedA, &y), &gradient, sense), "printed-a at φ = {phi}");
        assert!(close(&torques(4, TwistReading::PrintedB, &y), &gradient, -sense), "printed-b at φ = {phi}");
    }
}

#[test]
fn on_a_bent_twisted_joint_axial_is_along_the_inboard_axis_and_gradient_is_not() {
    let mut rng = rng(21);
    for _ in 0..5 {
        let y = random_bent_state(&mut rng, 5, 0.9);
        let fiber = fiber(5, 0.0, 4.0, TwistReading::Axial); // twist only
        let mut model = Model::new(fiber, Scene::unbounded(Flow::Quiescent, 25.0));
        model.assemble(&y);
        let axis = &model.config().axis;
        // With one twisting joint per bead pair, the tip bead's torque is its last joint's.
        let tip = model.joint_torques()[4];
        assert!(tip.norm() > 1e-3 && tip.cross(axis[3]).norm() < 1e-12 * tip.norm(), "axial: along the inboard axis");
        let mut gradient = Model::new(self::fiber(5, 0.0, 4.0, TwistReading::Gradient), Scene::unbounded(Flow::Quiescent, 25.0));
        gradient.assemble(&y);
        let g = gradient.joint_torques()[4];
        assert!(g.cross(axis[3]).norm() > 1e-6 * g.norm(), "gradient: an off-axis part on a bent joint, {g:?}");
    }
}

#[test]
fn without_twisting_stiffness_every_reading_runs_the_same() {
    let run = |reading| {
        let mut spec = RunSpec {
            periods: 1.0,
            integrator: Integrator::Rk4,
            dt: Some(0.02),
            solver: Solver::Chain,
            ..RunSpec::new(FiberSpec::uniform(10, 0.1, 0.1, 10.0), Flow::Simple, 0.2)
        };
        spec.fiber.k_twist = Some(fiber_core::PerJoint::Uniform(0.0));
        spec.fiber.twist_reading = reading;
        simulate(&spec.validate().unwrap(), Recording::default()).final_state
    };
    let reference = run(TwistReading::Gradient);
    for reading in [TwistReading::Axial, TwistReading::PrintedA, TwistReading::PrintedB] {
        assert_eq!(run(reading), reference, "{reading:?}");
    }
}

/// Joint 1's twist after 5 time units in a quiescent fluid (its relaxation time is about 0.1),
/// from a straight fiber twisted by `phi0` there, and the largest |twist| on the way; a twist
/// beyond 3 rad ends the run. (Under a printed reading every joint is driven in one sense, so
/// round-off twists of the others would run away too, given long enough.)
fn relaxed_twist(reading: TwistReading, phi0: f64) -> (f64, f64) {
    let fiber = fiber(4, 20.0, 5.0, reading);
    let mut model = Model::new(fiber, Scene::unbounded(Flow::Quiescent, 25.0));
    let mut y = twisted_straight(Vec3::new(0.0, 0.6, 0.8), phi0);
    let mut stepper = fiber_core::Stepper::new(Integrator::Rk4, 0.01, None, y.len());
    let (mut t, mut largest) = (0.0, 0.0f64);
    let (topology, mut c) = (model.topology().clone(), Configuration::new(4));
    let mut twist = |y: &[f64]| {
        c.update(&topology, y);
        let phi = joints::angles(&c, y).nth(1).unwrap().phi;
        phi
    };
    let mut phi = phi0;
    while t < 5.0 && largest <= 3.0 {
        stepper.step(&mut model, &mut t, &mut y).unwrap();
        phi = twist(&y);
        largest = largest.max(phi.abs());
    }
    (phi, largest)
}

#[test]
fn a_printed_reading_relaxes_one_sense_of_twist_and_drives_the_other() {
    for reading in [TwistReading::Gradient, TwistReading::Axial] {
        for phi0 in [0.4, -0.4] {
            let (phi, largest) = relaxed_twist(reading, phi0);
            assert!(phi.abs() < 1e-6 && largest <= 0.4 + 1e-12, "{reading:?} from {phi0}: relaxes, ends at {phi}");
        }
    }
    // printed-a restores positive twist and drives negative; printed-b the reverse. Driven, the
    // twist runs away from zero, the long way round toward ±π.
    for (reading, restored) in [(TwistReading::PrintedA, 0.4), (TwistReading::PrintedB, -0.4)] {
        let (phi, largest) = relaxed_twist(reading, restored);
        assert!(phi.abs() < 1e-6 && largest <= 0.4 + 1e-12, "{reading:?} restores {restored}: ends at {phi}, largest {largest}");
        let (_, largest) = relaxed_twist(reading, -restored);
        assert!(largest > 3.0, "{reading:?} drives {}: the twist should run toward ±π, reached only {largest}", -restored);
    }
}

#[test]
fn a_long_run_under_a_printed_reading_stays_finite_with_unit_quaternions() {
    for reading in [TwistReading::PrintedA, TwistReading::PrintedB] {
        let mut spec = RunSpec {
            periods: 24.0,
            integrator: Integrator::Bs32,
            tol: Some(1e-6),
            solver: Solver::Chain,
            ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, 10.0), Flow::Simple, 0.2)
        };
        spec.fiber.twist_reading = reading;
        let out = simulate(&spec.validate().unwrap(), Recording::default());
        assert_eq!(out.stop, Stop::Rotations, "{reading:?}: {:?}", out.stop);
        assert!(out.final_state.iter().all(|v| v.is_finite()));
        for q in out.final_state[..60].chunks_exact(4) {
            assert!((q.iter().map(|c| c * c).sum::<f64>().sqrt() - 1.0).abs() < 1e-12, "{reading:?}");
        }
    }
}
