//! `solver = "krylov"`: the interacting instant by conjugate gradients with the mobility applied,
//! against the dense hinge-force solve (`solver = "lu"`, the reference): the same ω to the
//! iteration's tolerance on bent fibers in free space and near the wall, the same orbits, the same
//! numbers on any thread count, and a solve that cannot converge failing its run with the reason.

mod common;

use common::{near_the_wall, random_bent_state, rng};
use fiber_core::math::Vec3;
use fiber_core::params::Hydrodynamics;
use fiber_core::physics::geometry::state_len;
use fiber_core::physics::mobility;
use fiber_core::physics::summation::{self, Components, Precision};
use fiber_core::{initial_state, simulate, Error, FiberSpec, Flow, Integrator, Model, Recording, RunSpec, Scene, Solver, Stepper, Stop, Wall};

/// The largest difference, NaN if any is (a failed solve's ω).
fn largest(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, |m, d| if d.is_nan() { f64::NAN } else { m.max(d) })
}

fn size(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The product by direct summation is the dense grand mobility's, unbounded and above the wall
/// (the vectorised loops, overlapping beads and a bead through the wall's plane included).
#[test]
fn the_summed_product_is_the_grand_mobility_s() {
    let mut rng = rng(41);
    for n in [3, 13, 50] {
        // Gaps of 0.3σ, and −0.2σ: the lowest bead through the wall's plane, raised and damped.
        for (bond, gap) in [(1.2, 0.3), (0.7, 0.3), (1.2, -0.2)] {
            let fiber = FiberSpec::uniform(n, 0.1, 0.1, 10.0).validate().unwrap();
            let mut model = Model::new(fiber, Scene::unbounded(Flow::Simple, 25.0));
            let y = random_bent_state(&mut rng, n, 1.3);
            near_the_wall(&mut model, &y, gap);
            let height = model.scene().height;
            // Positions squeezed by `bond`/1.2 about the lowest bead: neighbours overlap (r < 2a) at 0.7.
            let lowest = *model.config().position.iter().min_by(|a, b| a.y.total_cmp(&b.y)).unwrap();
            let position: Vec<Vec3> = model.config().position.iter().map(|p| lowest + (bond / 1.2) * (*p - lowest)).collect();
            let x: Vec<f64> = (0..6 * n).map(|k| ((k * 7 + 3) as f64).sin()).collect();
            for hydrodynamics in [Hydrodynamics::Rpy, Hydrodynamics::RpyWall] {
                let mut components = Components::new(n);
                components.set_positions(&position, (hydrodynamics == Hydrodynamics::RpyWall).then_some(height));
                let dim = 6 * n;
                let mut m = vec![0.0; dim * dim];
                mobility::grand(&position, hydrodynamics, height, &mut m);
                let dense: Vec<f64> = (0..dim).map(|r| (0..dim).map(|c| m[c * dim + r] * x[c]).sum()).collect();
                let mut summed = vec![0.0; dim];
                summation::apply(&mut components, hydrodynamics, Precision::Double, &x, &mut summed);
                let error = largest(&summed, &dense);
                assert!(error < 1e-13 * size(&dense), "N = {n}, bond {bond}, gap {gap}, {hydrodynamics:?}: differs by {error:e} of {}", size(&dense));
            }
        }
    }
}

/// The same ω as the dense solve to the iteration's tolerance, and the same centre velocity, on
/// bent fibers of 15 to 120 beads, unbounded and with the wall in the mobility 0.2σ below them;
/// and so at a state nearby, whose solve starts from the last and sums in single precision.
#[test]
fn krylov_gives_the_dense_instant_to_its_tolerance() {
    let mut rng = rng(42);
    let mut singles = Vec::new();
    for n in [15, 60, 120] {
        for hydrodynamics in [Hydrodynamics::Rpy, Hydrodynamics::RpyWall] {
            let fiber = FiberSpec::uniform(n, 0.1, 0.1, 30.0).validate().unwrap();
            let scene = Scene {
                hydrodynamics,
                wall: if hydrodynamics == Hydrodynamics::RpyWall { Wall::Repulsion } else { Wall::None },
                ..Scene::unbounded(Flow::Simple, 25.0)
            };
            for tolerance in [1e-6, 1e-10] {
                // A model of its own for each shape: a preconditioner from another would need more
                // iterations at 10⁻¹⁰ than a solve is allowed.
                let (mut dense, mut krylov) = (Model::with_solver(fiber.clone(), scene, Solver::Lu), Model::with_solver(fiber.clone(), scene, Solver::Krylov));
                krylov.set_solve_limits(tolerance, 200);
                let y = random_bent_state(&mut rng, n, 0.5);
                near_the_wall(&mut dense, &y, 0.2);
                near_the_wall(&mut krylov, &y, 0.2);
                // Then a state 10⁻⁸ away, as a Newton iterate's: its solve starts from the last and
                // iterates in single precision.
                let nearby: Vec<f64> = y.iter().enumerate().map(|(k, x)| x + 1e-8 * (k as f64).sin()).collect();
                for y in [y, nearby] {
                    let (mut exact, mut iterated) = (vec![0.0; state_len(n)], vec![0.0; state_len(n)]);
                    dense.rates(&y, &mut exact);
                    let before = krylov.krylov_work();
                    krylov.rates(&y, &mut iterated);
                    let work = krylov.krylov_work();
                    assert_eq!(krylov.solve_failure(), None, "N = {n}, {hydrodynamics:?}, tolerance {tolerance:e}");
                    let error = largest(krylov.solution(), dense.solution()) / size(dense.solution());
                    eprintln!("N = {n}, {hydrodynamics:?}, tolerance {tolerance:e}: ω within {error:.1e} (relative), {work:?}");
                    assert!(error < 10.0 * tolerance, "N = {n}, {hydrodynamics:?}: ω differs by {error:e} at tolerance {tolerance:e}");
                    assert!(largest(&iterated[4 * n..], &exact[4 * n..]) < 10.0 * tolerance * size(&exact[4 * n..]).max(1.0));
                    singles.push(work.single - before.single);
                }
            }
        }
    }
    // At tolerance 10⁻¹⁰ the nearby state's solve iterated in single precision (the first, from
    // nothing, may not have).
    assert!(singles.chunks(4).all(|solves| solves[3] > 0), "{singles:?}");
}

/// Free-draining, the iteration's shifted system, (Z̃ + γhK)⁻¹ applied to this instant's ω, is
/// the dense (Z + γhK)⁻¹ t exactly: its approximation is only the interactions' absence from it.
#[test]
fn the_shifted_instant_is_exact_without_interactions() {
    let mut rng = rng(43);
    let n = 20;
    let fiber = FiberSpec::uniform(n, 0.1, 0.1, 30.0).validate().unwrap();
    let scene = Scene::unbounded(Flow::Simple, 25.0);
    let (mut dense, mut krylov) = (Model::with_solver(fiber.clone(), scene, Solver::Lu), Model::with_solver(fiber, scene, Solver::Krylov));
    krylov.set_solve_limits(1e-13, 200);
    let y = random_bent_state(&mut rng, n, 0.6);
    let (mut exact, mut iterated) = (vec![0.0; state_len(n)], vec![0.0; state_len(n)]);
    dense.shifted_rates(&y, 0.05, &mut exact);
    krylov.shifted_rates(&y, 0.05, &mut iterated);
    assert!(
        largest(&iterated, &exact) < 1e-11 * size(&exact),
        "{} of {}: {:?} against {:?}",
        largest(&iterated, &exact),
        size(&exact),
        &iterated[..8],
        &exact[..8]
    );
    let mut r: Vec<f64> = (0..state_len(n)).map(|k| (k as f64 * 0.3).cos()).collect();
    let mut s = r.clone();
    dense.shifted_correction(&y, &mut r);
    krylov.shifted_correction(&y, &mut s);
    assert!(largest(&r, &s) < 1e-11 * size(&r));
}

fn run_of(n: usize, k_bend: f64, hydrodynamics: Hydrodynamics, solver: Solver, integrator: Integrator, dt: Option<f64>, periods: f64) -> RunSpec {
    RunSpec { periods, dt, integrator, solver, hydrodynamics, ..RunSpec::new(FiberSpec::uniform(n, 0.1, 0.1, k_bend), Flow::Simple, f64::INFINITY) }
}

/// Fixed steps of an explicit method (the same steps either way): the crossings within 10⁻⁸
/// relative and λxz within 10⁻⁶°, the fiber bending (k(B)* = 100, N = 15) in one rotation.
#[test]
fn krylov_follows_the_dense_orbit_step_for_step() {
    let spec = |solver| run_of(15, 100.0, Hydrodynamics::Rpy, solver, Integrator::Rk4, Some(0.002), 1.0);
    let recording = Recording { sample_every: 20, ..Recording::default() };
    let (dense, krylov) = (
        simulate(&spec(Solver::Lu).validate().unwrap(), recording),
        simulate(&spec(Solver::Krylov).validate().unwrap(), Recording { sample_every: 20, ..Recording::default() }),
    );
    assert_eq!((dense.stop, krylov.stop), (Stop::Rotations, Stop::Rotations));
    assert_eq!(dense.crossings.len(), krylov.crossings.len());
    for (d, k) in dense.crossings.iter().zip(&krylov.crossings).skip(1) {
        assert!((k.t / d.t - 1.0).abs() < 1e-8, "crossing at {} against {}", k.t, d.t);
        assert!((k.lambda_xz - d.lambda_xz).abs() < 1e-6, "λxz {} against {}", k.lambda_xz, d.lambda_xz);
    }
    let run = spec(Solver::Krylov).validate().unwrap();
    let least = krylov.samples.iter().map(|s| Vec3::new(s.end_to_end[0], s.end_to_end[1], s.end_to_end[2]).norm()).fold(f64::INFINITY, f64::min);
    assert!(least < 0.99 * run.fiber.n_beads as f64 * run.fiber.bond_length(), "the case bends: {least}");
}

/// bdf at its default tolerance, N = 60, one rotation: the Newton matrix is the free-draining
/// chain's, so the steps differ, and the crossings agree to the integrator's own error (the dense
/// solve's crossings at tol 10⁻⁸ and 10⁻¹⁰ differ by 3·10⁻⁷ relative here).
#[test]
fn krylov_follows_the_dense_orbit_with_bdf() {
    let spec = |solver| run_of(60, 100.0, Hydrodynamics::Rpy, solver, Integrator::Auto, None, 1.0);
    let (dense, krylov) =
        (simulate(&spec(Solver::Lu).validate().unwrap(), Recording::default()), simulate(&spec(Solver::Auto).validate().unwrap(), Recording::default()));
    assert_eq!((dense.stop, krylov.stop), (Stop::Rotations, Stop::Rotations));
    assert!(krylov.stats.krylov_iterations > 0 && dense.stats.krylov_iterations == 0, "auto takes krylov at N = 60");
    // The dense way's factorisations each come with a solve; bdf factors the free-draining chain's
    // Newton matrix without one.
    assert_eq!(dense.stats.solves, dense.stats.evaluations + dense.stats.factorizations);
    assert!(krylov.stats.solves == krylov.stats.evaluations && krylov.stats.factorizations > 0, "{:?}", krylov.stats);
    for (d, k) in dense.crossings.iter().zip(&krylov.crossings).skip(1) {
        assert!((k.t / d.t - 1.0).abs() < 3e-6, "crossing at {} against {}", k.t, d.t);
    }
    eprintln!("dense {:?}\nkrylov {:?}", dense.stats, krylov.stats);
}

/// The two ways converge to the same orbit: bdf asked for tol 10⁻¹¹ (N = 60, one rotation), the
/// crossings within 10⁻⁸ relative and λxz within 10⁻⁶°, the measure (measured 6·10⁻¹⁰ and
/// 3·10⁻¹²°; at the default tol 10⁻⁸ the steps' own error, 3·10⁻⁷ for the dense way, is above it).
#[test]
fn krylov_meets_the_dense_orbit_where_the_integrator_is_asked_to() {
    let spec = |solver| RunSpec { tol: Some(1e-11), ..run_of(60, 100.0, Hydrodynamics::Rpy, solver, Integrator::Auto, None, 1.0) };
    let (dense, krylov) =
        (simulate(&spec(Solver::Lu).validate().unwrap(), Recording::default()), simulate(&spec(Solver::Krylov).validate().unwrap(), Recording::default()));
    assert_eq!((dense.stop, krylov.stop), (Stop::Rotations, Stop::Rotations));
    assert_eq!(dense.crossings.len(), krylov.crossings.len());
    assert!(dense.crossings.len() > 2, "a rotation's crossings");
    for (d, k) in dense.crossings.iter().zip(&krylov.crossings).skip(1) {
        assert!((k.t / d.t - 1.0).abs() < 1e-8, "crossing at {} against {}", k.t, d.t);
        assert!((k.lambda_xz - d.lambda_xz).abs() < 1e-6, "λxz {} against {}", k.lambda_xz, d.lambda_xz);
    }
}

/// A stiff fiber (N = 40 at the chain's μ̄ = 1500, below krylov::DENSE_NEWTON_MU_BAR) takes the
/// interacting chain's Newton matrix, so bdf steps as on the dense way: about its steps (the
/// free-draining chain's matrix took 3.3× them, 4 356 against 1 316 with 570 rejected), and its
/// crossings to the integrator's error. A refactorisation for a new step alone keeps the mobility
/// it was formed from (each formed one costs a solve; 36 of 88 refactorisations here).
#[test]
fn a_stiff_fiber_on_krylov_steps_as_the_dense_way_does() {
    let k_bend = 3.0 * 40f64.powi(4) * 1.2f64.powi(2) / 1500.0;
    let spec = |solver| run_of(40, k_bend, Hydrodynamics::Rpy, solver, Integrator::Auto, None, 1.0);
    let (dense, krylov) =
        (simulate(&spec(Solver::Lu).validate().unwrap(), Recording::default()), simulate(&spec(Solver::Krylov).validate().unwrap(), Recording::default()));
    assert_eq!((dense.stop, krylov.stop), (Stop::Rotations, Stop::Rotations));
    let ratio = krylov.stats.steps as f64 / dense.stats.steps as f64;
    assert!((0.8..1.25).contains(&ratio) && krylov.stats.rejected < 3 * dense.stats.rejected.max(10), "{:?} against {:?}", krylov.stats, dense.stats);
    let formed = krylov.stats.solves - krylov.stats.evaluations;
    assert!(formed > 0 && 2 * formed < krylov.stats.factorizations, "{:?}", krylov.stats);
    for (d, k) in dense.crossings.iter().zip(&krylov.crossings).skip(1) {
        assert!((k.t / d.t - 1.0).abs() < 1e-5, "crossing at {} against {}", k.t, d.t);
    }
}

/// One and two threads give the same numbers (the products' sums are split by bead, never
/// within one; the preconditioner's G by column, its factorisation faer's): N = 120, where the
/// product, G and the factorisation run on the pool, over the first 20 time units.
#[test]
fn threads_do_not_change_the_numbers() {
    let run = RunSpec { t_max: Some(20.0), ..run_of(120, 100.0, Hydrodynamics::Rpy, Solver::Krylov, Integrator::Auto, None, 1.0) }.validate().unwrap();
    let on = |threads| rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| simulate(&run, Recording::default()));
    let (one, two) = (on(1), on(2));
    assert_eq!(one.final_state, two.final_state);
    assert_eq!(one.stats, two.stats);
    assert!(one.stats.preconditioner_factorizations > 1, "{:?}", one.stats);
    assert_eq!(one.crossings.len(), two.crossings.len());
}

/// A solve that cannot reach its tolerance in the iterations allowed (none here) fails the step
/// with that reason, not a NaN's, whatever the method does with the NaN (bdf and ros34pw2 retry
/// smaller steps first); a run that recovers (a trial state the preconditioner could not take)
/// owes none: the pole-vault's run at the wall below.
#[test]
fn an_unconverged_solve_fails_the_run_with_its_reason() {
    let run = run_of(30, 100.0, Hydrodynamics::Rpy, Solver::Krylov, Integrator::Bdf, None, 1.0).validate().unwrap();
    for integrator in [Integrator::Bdf, Integrator::Ros34pw2, Integrator::Rk4] {
        let mut model = Model::with_solver(run.fiber.clone(), run.scene(), run.solver);
        model.set_solve_limits(1e-12, 0);
        let mut y = initial_state(&run);
        let mut stepper = Stepper::new(integrator, 1e-3, (integrator != Integrator::Rk4).then_some(1e-8), y.len());
        let mut t = 0.0;
        let error = stepper.step(&mut model, &mut t, &mut y).expect_err("the step fails");
        assert!(matches!(error, Error::Unconverged { iterations: 0, residual, .. } if residual == 1.0), "{integrator:?}: {error:?}");
        let message = error.to_string();
        assert!(message.contains("conjugate gradients") && message.contains("after 0 iterations"), "{message}");
    }
}

/// `auto` takes krylov for beads interacting in an unbounded fluid from 20 on, lu below and above
/// the wall, the chain free-draining; krylov is refused without interactions.
#[test]
fn auto_chooses_by_the_beads() {
    let chosen =
        |n, hydrodynamics, wall| RunSpec { wall, ..run_of(n, 100.0, hydrodynamics, Solver::Auto, Integrator::Auto, None, 1.0) }.validate().unwrap().solver;
    assert_eq!(chosen(24, Hydrodynamics::Rpy, Wall::None), Solver::Lu);
    assert_eq!(chosen(25, Hydrodynamics::Rpy, Wall::None), Solver::Krylov);
    assert_eq!(chosen(24, Hydrodynamics::RpyWall, Wall::Repulsion), Solver::Lu);
    assert_eq!(chosen(25, Hydrodynamics::RpyWall, Wall::Repulsion), Solver::Krylov);
    assert_eq!(chosen(200, Hydrodynamics::FreeDraining, Wall::None), Solver::Chain);
    assert_eq!(chosen(5, Hydrodynamics::FreeDraining, Wall::Hydro), Solver::Chain);
    let refused = run_of(60, 100.0, Hydrodynamics::FreeDraining, Solver::Krylov, Integrator::Auto, None, 1.0).validate().unwrap_err();
    assert!(refused.to_string().contains("`solver` = \"chain\""), "{refused}");
}
