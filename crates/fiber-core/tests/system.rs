//! The angular-velocity system Z ω = t: Z is symmetric positive definite, and its solution agrees
//! with an independent formulation of the same instant in maximal coordinates.

mod common;

use common::*;
use faer::linalg::solvers::Solve;
use faer::Mat;
use fiber_core::math::Vec3;
use fiber_core::physics::resistance::ZETA_R;
use fiber_core::Model;
use fiber_core::{FiberSpec, Flow, Scene, Wall};

const FLOWS: [Flow; 2] = [Flow::Simple, Flow::Parabolic];

#[test]
fn z_is_symmetric_positive_definite_on_bent_configurations() {
    let mut rng = rng(2);
    for n in [2, 5, 15, 31] {
        let fiber = FiberSpec::uniform(n, 0.1, 0.1, 10.0).validate().unwrap();
        let mut model = Model::new(fiber, Scene::unbounded(Flow::Simple, 25.0));
        for _ in 0..4 {
            model.assemble(&random_bent_state(&mut rng, n, 1.0));
            assert_spd(&model, &format!("N = {n}"));
        }
    }
}

/// The assembled Z is symmetric and has no eigenvalue below the isolated bead's ζr: ζr I (or the
/// wall's larger ζr_n) plus a Gram matrix.
fn assert_spd(model: &Model, what: &str) {
    let z = model.dense().expect("a dense model").matrix().to_owned();
    let asym = (&z - z.transpose()).norm_max() / z.norm_max();
    assert!(asym < 1e-14, "{what}: asymmetry {asym}");
    let eig = z.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
    let min = eig.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(min >= ZETA_R * (1.0 - 1e-12), "{what}: smallest eigenvalue {min}");
}

/// Bead velocities v, angular velocities ω and hinge constraint forces f solved together:
/// per bead, force and torque balance; per hinge, the two bodies' hinge points move together.
/// Returns (v, ω).
fn maximal_coordinates(model: &Model) -> (Vec<Vec3>, Vec<Vec3>) {
    let n = model.fiber().n_beads;
    let c = model.config();
    let (half_ball, half_socket) = (0.5 + model.fiber().k1, 0.5 + model.fiber().k2);
    let dim = 9 * n - 3;
    let (vi, wi, fi) = (|k: usize| 3 * k, |k: usize| 3 * n + 3 * k, |a: usize| 6 * n + 3 * a);
    let mut a = Mat::<f64>::zeros(dim, dim);
    let mut b = Mat::<f64>::zeros(dim, 1);
    // Writes M·x into rows r.. for a 3×3 M given as the map x ↦ M x.
    let put = |a: &mut Mat<f64>, row: usize, col: usize, m: &dyn Fn(Vec3) -> Vec3| {
        for (s, unit) in [Vec3::X, Vec3::Y, Vec3::Z].into_iter().enumerate() {
            for (r, v) in m(unit).to_array().into_iter().enumerate() {
                a[(row + r, col + s)] += v;
            }
        }
    };
    for k in 0..n {
        let r = c.position[k];
        let u = model.scene().flow.velocity(r, model.scene().height);
        let omega_flow = model.scene().flow.half_vorticity(r, model.scene().height);
        // The bead's resistance tensors (diagonal in the lab frame; isotropic without a wall).
        let (zt, zr) = (model.resistances().0[k], model.resistances().1[k]);
        // Force balance: ζt (U − v) + F^p + Σ constraint forces = 0.
        put(&mut a, vi(k), vi(k), &|x| x.scaled(zt));
        let rhs_f = u.scaled(zt) + model.forces()[k];
        // Torque balance: ζr (Ω^∞ − ω) + M^p + Σ lever × constraint force = 0.
        put(&mut a, wi(k), wi(k), &|x| x.scaled(zr));
        let rhs_t = omega_flow.scaled(zr) + model.joint_torques()[k];
        for (i, v) in rhs_f.to_array().into_iter().chain(rhs_t.to_array()).enumerate() {
            let row = if i < 3 { vi(k) + i } else { wi(k) + i - 3 };
            b[(row, 0)] = v;
        }
    }
    for h in 0..n - 1 {
        // Hinge h joins bead h (at +half_ball e_h) and bead h+1 (at −half_socket e_{h+1});
        // force +f on bead h, −f on bead h+1.
        let lever_in = half_ball * c.axis[h];
        let lever_out = -half_socket * c.axis[h + 1];
        put(&mut a, vi(h), fi(h), &|x| -x);
        put(&mut a, vi(h + 1), fi(h), &|x| x);
        put(&mut a, wi(h), fi(h), &|x| -lever_in.cross(x));
        put(&mut a, wi(h + 1), fi(h), &|x| lever_out.cross(x));
        // v_h + ω_h × lever_in − v_{h+1} − ω_{h+1} × lever_out = 0.
        put(&mut a, fi(h), vi(h), &|x| x);
        put(&mut a, fi(h), wi(h), &|x| x.cross(lever_in));
        put(&mut a, fi(h), vi(h + 1), &|x| -x);
        put(&mut a, fi(h), wi(h + 1), &|x| -x.cross(lever_out));
    }
    let x = a.partial_piv_lu().solve(&b);
    let get = |i: usize| Vec3::new(x[(i, 0)], x[(i + 1, 0)], x[(i + 2, 0)]);
    ((0..n).map(|k| get(vi(k))).collect(), (0..n).map(|k| get(wi(k))).collect())
}

/// ω and the bead velocities of the model's evaluation at `y` equal the maximal-coordinate solve.
fn assert_matches_maximal_coordinates(model: &mut Model, y: &[f64], what: &str) {
    let n = model.fiber().n_beads;
    let mut dydt = vec![0.0; y.len()];
    model.rates(y, &mut dydt);
    let (v, w) = maximal_coordinates(model);
    let scale = w.iter().map(|x| x.norm()).fold(0.0, f64::max);
    for (k, wk) in w.iter().enumerate() {
        let err = (*wk - model.omega(k)).norm() / scale;
        assert!(err < 1e-10, "{what}, N = {n}, bead {k}: ω differs by {err:e} (relative)");
    }
    let v_cm = Vec3::new(dydt[4 * n], dydt[4 * n + 1], dydt[4 * n + 2]);
    let vscale = v.iter().map(|x| x.norm()).fold(0.0, f64::max);
    for (k, vk) in v.iter().enumerate() {
        let err = (*vk - model.bead_velocity(k, v_cm)).norm() / vscale;
        assert!(err < 1e-10, "{what}, N = {n}, bead {k}: velocity differs by {err:e}");
    }
}

#[test]
fn angular_velocities_match_a_maximal_coordinate_solve() {
    let mut rng = rng(3);
    for flow in FLOWS {
        for n in [2, 6, 15] {
            let fiber = FiberSpec::uniform(n, 0.1, 0.15, 30.0).validate().unwrap();
            let mut model = Model::new(fiber, Scene::unbounded(flow, 25.0));
            for _ in 0..3 {
                let y = random_bent_state(&mut rng, n, 0.9);
                assert_matches_maximal_coordinates(&mut model, &y, &format!("{flow:?}"));
            }
        }
    }
}

#[test]
fn with_wall_resistance_z_stays_spd_and_matches_the_maximal_coordinate_solve() {
    let mut rng = rng(5);
    for flow in FLOWS {
        for n in [2, 6, 15] {
            let fiber = FiberSpec::uniform(n, 0.1, 0.15, 30.0).validate().unwrap();
            let mut model = Model::new(fiber, Scene { wall: Wall::Hydro, d_shift: 0.05, ..Scene::unbounded(flow, 25.0) });
            for gap in [1e-4, 0.01, 0.2, 2.0] {
                let y = random_bent_state(&mut rng, n, 0.9);
                near_the_wall(&mut model, &y, gap);
                model.assemble(&y);
                assert_spd(&model, &format!("N = {n}, gap {gap}"));
                let anisotropy = model.resistances().0.iter().map(|z| z.y / z.x).fold(0.0, f64::max);
                assert!(anisotropy > 1.0, "the wall makes the beads anisotropic");
                assert_matches_maximal_coordinates(&mut model, &y, &format!("{flow:?}, wall gap {gap}"));
            }
        }
    }
}

#[test]
fn a_distant_resisting_wall_gives_the_isotropic_system() {
    let mut rng = rng(6);
    let fiber = FiberSpec::uniform(15, 0.1, 0.1, 10.0).validate().unwrap();
    // A bent fiber relaxing in a quiescent fluid (a shear flow's velocity would grow with H).
    let mut free = Model::new(fiber.clone(), Scene::unbounded(Flow::Quiescent, 1e9));
    let mut walled = Model::new(fiber, Scene { wall: Wall::Hydro, ..Scene::unbounded(Flow::Quiescent, 1e9) });
    let y = random_bent_state(&mut rng, 15, 1.0);
    let (mut a, mut b) = (vec![0.0; y.len()], vec![0.0; y.len()]);
    free.rates(&y, &mut a);
    walled.rates(&y, &mut b);
    let worst = a.iter().zip(&b).map(|(p, q)| (p - q).abs() / (1.0 + p.abs())).fold(0.0, f64::max);
    assert!(worst < 1e-8, "rates differ by {worst:e} with the wall 5e8 σ away");
}

#[test]
fn centre_of_mass_never_moves_across_streamlines() {
    // Σ_k b_hk = 0 and U has no y component, so Eq. 21 gives ẏ_cm = 0 exactly; excluded volume
    // forces are internal (they sum to zero), which leaves only round-off.
    let mut rng = rng(4);
    for flow in FLOWS {
        let fiber = FiberSpec::uniform(15, 0.1, 0.1, 10.0).validate().unwrap();
        let mut model = Model::new(fiber, Scene::unbounded(flow, 25.0));
        for _ in 0..10 {
            let y = random_bent_state(&mut rng, 15, 1.0);
            let mut dydt = vec![0.0; y.len()];
            model.rates(&y, &mut dydt);
            let v_cm_y = dydt[4 * 15 + 1];
            assert!(v_cm_y.abs() < 1e-13, "{flow:?}: ẏ_cm = {v_cm_y:e}");
        }
    }
}
