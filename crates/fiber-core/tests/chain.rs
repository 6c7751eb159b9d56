//! The chain solver (hinge forces, O(N)) solves the same instant as the dense LU of Z: the same ω
//! and rates on random bent configurations, in both flows, with and without excluded volume and
//! near a resisting wall; the same ROS2 step (Z + γhK); the same whole runs.

mod common;

use common::*;
use fiber_core::physics::geometry::state_len;
use fiber_core::Model;
use fiber_core::Stepper;
use fiber_core::{simulate, FiberSpec, Flow, Integrator, Recording, RunSpec, Scene, Solver, Stop, Wall};

const FLOWS: [Flow; 2] = [Flow::Simple, Flow::Parabolic];

/// The largest difference of two vectors relative to the larger of their largest entries.
fn relative_difference(a: &[f64], b: &[f64]) -> f64 {
    let scale = a.iter().chain(b).fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs())) / scale
}

/// Rates and ω of two models of the same fiber and scene, one per solver, at state `y`.
fn both(dense: &mut Model, chain: &mut Model, y: &[f64]) -> (f64, f64) {
    let (mut a, mut b) = (vec![0.0; y.len()], vec![0.0; y.len()]);
    dense.rates(y, &mut a);
    chain.rates(y, &mut b);
    (relative_difference(dense.solution(), chain.solution()), relative_difference(&a, &b))
}

/// ‖Z ω − t‖∞ / (‖Z‖∞ ‖ω‖∞ + ‖t‖∞) of a solution `omega` at state `y`, with the dense model's Z.
fn backward_error(dense: &mut Model, y: &[f64], omega: Vec<f64>) -> f64 {
    dense.assemble(y);
    let system = dense.dense().expect("the dense model");
    let (z, t) = (system.matrix(), system.rhs());
    let dim = omega.len();
    let norm = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let z_norm = (0..dim).map(|r| (0..dim).map(|c| z[(r, c)].abs()).sum::<f64>()).fold(0.0, f64::max);
    let residual: Vec<f64> = (0..dim).map(|r| (0..dim).map(|c| z[(r, c)] * omega[c]).sum::<f64>() - t[r]).collect();
    norm(&residual) / (z_norm * norm(&omega) + norm(t))
}

fn pair(fiber: &fiber_core::Fiber, scene: Scene) -> (Model, Model) {
    (Model::with_solver(fiber.clone(), scene, Solver::Lu), Model::with_solver(fiber.clone(), scene, Solver::Chain))
}

#[test]
fn chain_gives_the_dense_lu_s_omega_on_bent_configurations() {
    let mut rng = rng(11);
    for flow in FLOWS {
        for n in [2, 3, 5, 8, 15, 31, 60] {
            for f0 in [0.0, 1.0] {
                let fiber = FiberSpec { f0, ..FiberSpec::uniform(n, 0.1, 0.15, 30.0) }.validate().unwrap();
                let (mut dense, mut chain) = pair(&fiber, Scene::unbounded(flow, 25.0));
                for _ in 0..3 {
                    let y = random_bent_state(&mut rng, n, 1.0);
                    let (omega, rates) = both(&mut dense, &mut chain, &y);
                    assert!(omega < 1e-12 && rates < 1e-12, "{flow:?}, N = {n}, F0 = {f0}: ω differs by {omega:e}, ẏ by {rates:e}");
                }
            }
        }
    }
}

#[test]
fn chain_gives_the_dense_lu_s_omega_near_a_resisting_wall() {
    let mut rng = rng(12);
    for flow in FLOWS {
        for n in [2, 6, 15, 40] {
            let fiber = FiberSpec::uniform(n, 0.1, 0.15, 30.0).validate().unwrap();
            let (mut dense, mut chain) = pair(&fiber, Scene { wall: Wall::Hydro, d_shift: 0.05, ..Scene::unbounded(flow, 25.0) });
            for gap in [1e-4, 0.01, 0.2, 2.0] {
                let y = random_bent_state(&mut rng, n, 0.9);
                near_the_wall(&mut dense, &y, gap);
                chain.set_height(dense.scene().height);
                let anisotropy = dense.resistances().0.iter().map(|z| z.y / z.x).fold(0.0, f64::max);
                assert!(anisotropy > 1.0, "the wall makes the beads anisotropic");
                let (omega, rates) = both(&mut dense, &mut chain, &y);
                let what = format!("{flow:?}, N = {n}, gap {gap}");
                if gap >= 0.01 {
                    assert!(omega < 1e-12 && rates < 1e-12, "{what}: ω differs by {omega:e}, ẏ by {rates:e}");
                } else {
                    // Lubrication (ζ ∝ 1/gap) makes Z ill-conditioned: measured differences up to
                    // 2.6e-12. The chain's ω still solves Z ω = t to round-off (measured ≤ 8e-15).
                    assert!(omega < 1e-11, "{what}: ω differs by {omega:e}");
                    let residual = backward_error(&mut dense, &y, chain.solution().to_vec());
                    assert!(residual < 1e-13, "{what}: backward error {residual:e} in Z ω = t");
                }
            }
        }
    }
}

/// A Rosenbrock step solves (Z + γhK) ω1 = t and (Z + γhK) x = γhK p besides plain evaluations
/// (ROS2 once, ROS34PW2 three times).
#[test]
fn a_rosenbrock_step_is_the_same_with_either_solver() {
    let mut rng = rng(13);
    let cases = [(2, 10.0, Wall::None), (7, 1e3, Wall::None), (15, 1e5, Wall::None), (30, 10.0, Wall::Hydro)];
    for (n, k_bend, wall) in cases {
        let fiber = FiberSpec::uniform(n, 0.1, 0.1, k_bend).validate().unwrap();
        let y0 = random_bent_state(&mut rng, n, 0.2);
        for integrator in [Integrator::Ros2, Integrator::Ros34pw2] {
            let (mut dense, mut chain) = pair(&fiber, Scene { wall, ..Scene::unbounded(Flow::Simple, 25.0) });
            near_the_wall(&mut dense, &y0, 0.05);
            chain.set_height(dense.scene().height);
            let mut ends = Vec::new();
            for model in [&mut dense, &mut chain] {
                let mut stepper = Stepper::new(integrator, 0.01, Some(1e-3), state_len(n));
                let (mut t, mut y) = (0.0, y0.clone());
                stepper.step(model, &mut t, &mut y).unwrap();
                ends.push(y);
            }
            let change: Vec<f64> = ends[0].iter().zip(&y0).map(|(a, b)| a - b).collect();
            let other: Vec<f64> = ends[1].iter().zip(&y0).map(|(a, b)| a - b).collect();
            let d = relative_difference(&change, &other);
            // ROS34PW2 chains four solves to ROS2's two: near the resisting wall (N = 30) its
            // round-off reaches 2e-11 of the change.
            let bound = if integrator == Integrator::Ros34pw2 { 5e-11 } else { 1e-11 };
            assert!(d < bound, "{}, N = {n}, k(B)* = {k_bend}, {wall:?}: the steps differ by {d:e} of the change", integrator.name());
        }
    }
}

/// The Table II kind of run, flexible enough to drift: the two solvers cross the XZ plane at the
/// same times with the same rock angles.
#[test]
fn a_whole_run_crosses_the_same_way_with_either_solver() {
    let outcome = |solver, integrator| {
        let spec = RunSpec { periods: 3.0, solver, integrator, ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, 10.0), Flow::Simple, 0.2) };
        simulate(&spec.validate().unwrap(), Recording::default())
    };
    for integrator in [Integrator::Euler, Integrator::Ros2, Integrator::Ros34pw2] {
        let (dense, chain) = (outcome(Solver::Lu, integrator), outcome(Solver::Chain, integrator));
        assert_eq!(dense.stop, Stop::Rotations);
        assert_eq!(dense.crossings.len(), chain.crossings.len());
        for (a, b) in dense.crossings.iter().zip(&chain.crossings) {
            assert!((a.lambda_xz - b.lambda_xz).abs() < 1e-9, "{integrator:?}: λxz {} against {}", a.lambda_xz, b.lambda_xz);
            assert!((a.t - b.t).abs() <= 1e-9 * a.t, "{integrator:?}: t {} against {}", a.t, b.t);
        }
    }
}
