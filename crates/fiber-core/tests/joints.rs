//! Elastic joints: the torques are the negative gradient of the elastic energy (checked against
//! finite differences, which fixes their signs independently of the paper's printed Eq. 24), and
//! in a quiescent fluid a bent, twisted fiber relaxes to straight and untwisted while its energy
//! falls monotonically.

mod common;

use common::*;
use fiber_core::math::{Quat, Vec3};
use fiber_core::physics::geometry::Configuration;
use fiber_core::physics::{excluded_volume, joints};
use fiber_core::Model;
use fiber_core::{FiberSpec, Flow, PerJoint};

#[test]
fn joint_torques_are_minus_the_energy_gradient() {
    let mut rng = rng(11);
    let n = 7;
    let mut spec = FiberSpec::uniform(n, 0.1, 0.2, 10.0);
    spec.k_bend = PerJoint::List((0..n - 1).map(|a| 5.0 + a as f64).collect());
    spec.k_twist = Some(PerJoint::Uniform(4.0));
    spec.theta_eq = PerJoint::List(vec![0.0, 0.3, 0.0, 0.1, 0.5, 0.0]);
    spec.phi_eq = PerJoint::List(vec![0.0, -0.2, 0.4, 0.0, 0.0, 1.0]);
    let fiber = spec.validate().unwrap();
    let mut model = Model::new(fiber.clone(), fiber_core::Scene::unbounded(Flow::Quiescent, 25.0));
    for _ in 0..5 {
        let y = random_bent_state(&mut rng, n, 1.2);
        model.assemble(&y);
        let abs = absolute_orientations(&y, n);
        let energy = |yy: &[f64]| {
            let mut c = Configuration::new(n);
            c.update(model.topology(), yy);
            joints::elastic_energy(&fiber, &c, yy)
        };
        let h = 1e-6;
        for b in 0..n {
            for axis in [Vec3::X, Vec3::Y, Vec3::Z] {
                let turned = |sign: f64| {
                    let mut a = abs.clone();
                    a[b] = Quat::from_axis_angle(axis, sign * h) * a[b];
                    energy(&state_from_absolute(&a, &y))
                };
                let gradient = (turned(1.0) - turned(-1.0)) / (2.0 * h);
                let torque = model.joint_torques()[b].dot(axis);
                assert!((torque + gradient).abs() < 1e-6 * (1.0 + gradient.abs()), "bead {b}: torque {torque} vs −∂E/∂φ {}", -gradient);
            }
        }
    }
}

#[test]
fn straight_fiber_has_zero_finite_torque() {
    let fiber = FiberSpec::uniform(5, 0.1, 0.1, 100.0).validate().unwrap();
    let mut model = Model::new(fiber, fiber_core::Scene::unbounded(Flow::Quiescent, 25.0));
    let y = fiber_core::physics::geometry::straight_state(5, Vec3::new(0.0, 0.6, 0.8), Vec3::ZERO);
    model.assemble(&y);
    for t in model.joint_torques() {
        assert!(t.is_finite() && t.norm() == 0.0, "{t:?}");
    }
}

#[test]
fn twist_angle_carries_its_sign() {
    let (e, q) = (Vec3::X, Quat::from_axis_angle(Vec3::X, 0.3));
    assert!((joints::joint_angles(q, e, e).phi - 0.3).abs() < 1e-15);
    let q = Quat::from_axis_angle(Vec3::X, -0.3);
    assert!((joints::joint_angles(q, e, e).phi + 0.3).abs() < 1e-15);
    // A tiny bend is resolved (acos would return 0 below about 1e-8).
    let w = Quat::from_axis_angle(Vec3::Z, 1e-10).rotate(Vec3::X);
    assert!((joints::joint_angles(Quat::IDENTITY, Vec3::X, w).theta - 1e-10).abs() < 1e-22);
}

/// Relax a bent and twisted fiber in a quiescent fluid; return the energy after every step.
fn relax(f0: f64) -> (Vec<f64>, Vec<joints::JointAngles>) {
    let n = 6;
    let mut spec = FiberSpec::uniform(n, 0.1, 0.1, 20.0);
    spec.f0 = f0;
    let fiber = spec.validate().unwrap();
    let mut model = Model::new(fiber.clone(), fiber_core::Scene::unbounded(Flow::Quiescent, 25.0));
    let mut y = random_bent_state(&mut rng(5), n, 0.8);
    let dt = 0.2 / (3.9 * 20.0);
    let mut stepper = fiber_core::Stepper::new(fiber_core::Integrator::Euler, dt, None, y.len());
    let mut t = 0.0;
    let mut energies = Vec::new();
    let mut c = Configuration::new(n);
    while t < 60.0 {
        c.update(model.topology(), &y);
        energies.push(joints::elastic_energy(&fiber, &c, &y) + excluded_volume::energy(&fiber, &c.position));
        stepper.step(&mut model, &mut t, &mut y).unwrap();
    }
    c.update(model.topology(), &y);
    (energies, joints::angles(&c, &y).collect())
}

#[test]
fn quiescent_fiber_relaxes_to_straight_and_untwisted_with_falling_energy() {
    for f0 in [0.0, 1.0] {
        let (energies, angles) = relax(f0);
        assert!(energies[0] > 1.0, "the start is deformed: E = {}", energies[0]);
        // Monotone down to round-off of the starting energy (angles of 1e-13 rad are round-off).
        for (i, w) in energies.windows(2).enumerate() {
            assert!(w[1] <= w[0] + 1e-15 * energies[0], "F0 = {f0}: energy rose at step {i}: {} → {}", w[0], w[1]);
        }
        for a in angles {
            assert!(a.theta < 1e-6 && a.phi.abs() < 1e-6, "F0 = {f0}: not relaxed: {a:?}");
        }
    }
}
