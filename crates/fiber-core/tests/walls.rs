//! Stiff fibers near a wall (Sec. III B): simple shear, H/σ = 50, N = 15, k(B)* = 2500,
//! k(T)*/k(B)* = 2/3, k1 = 0, k2 = 0.1, F0* = 1, C0 = ∞, the centre of mass starting 4σ from the
//! wall (the rigid orbit reaches l = 8.2σ: it would penetrate the wall). The paper's three
//! treatments: (a) repulsion only; (b) plus wall resistance; (c) plus d_shift = 0.05σ.
//!
//! What the converged model does (ROS2 with the gap error control; tol 1e-5 and 1e-6 agree where
//! stated): (a) pole-vaults to 8.06σ with the unbounded period (ratio 1.0000), as the paper. (b)
//! stays near the wall (d_cm ≈ 3.4–4.1σ over tol 1e-4 … 1e-6, converging toward 4.1 — bs32 at
//! tol 1e-7 gives 4.10) with a longer period, as the paper. (c) with the lubrication capped at
//! ε_min = 1e-6 behaves like (b): d_shift = 0.05σ is not enough against lubrication, which
//! departs from the paper; with the cap at ε_min = 0.03 (a gap of 0.015σ) it pole-vaults and
//! slows down by 6 %, the paper's (c).

use fiber_core::{simulate, Error, FiberSpec, Flow, Integrator, Outcome, Recording, RunSpec, Stop, Wall};

fn sec_3b(wall: Wall, d_shift: f64, eps_min: f64, tol: f64, periods: f64) -> RunSpec {
    RunSpec {
        height: 50.0,
        wall,
        d_shift,
        eps_min,
        d_cm0: Some(4.0),
        periods,
        t_max: Some(750.0 * periods),
        integrator: Integrator::Ros2,
        tol: Some(tol),
        ..RunSpec::new(FiberSpec::uniform(15, 0.0, 0.1, 2500.0), Flow::Simple, f64::INFINITY)
    }
}

fn run(spec: &RunSpec) -> (Outcome, bool, f64) {
    let run = spec.validate().unwrap();
    let out = simulate(&run, Recording::default());
    assert!(!matches!(out.stop, Stop::Failed(_)), "{:?}", out.stop);
    let vaulted = out.pole_vault(&run).expect("a wall acts");
    let ratio = fiber_core::period_ratio(&run, &out);
    eprintln!("{:?} d_shift {} eps_min {}: d_cm {:.3?}, pole-vault {vaulted}, period ratio {ratio:.4}", spec.wall, spec.d_shift, spec.eps_min, out.d_cm);
    (out, vaulted, ratio)
}

#[test]
fn a_repulsion_only_pole_vaults_without_slowing_down() {
    let (out, vaulted, ratio) = run(&sec_3b(Wall::Repulsion, 0.0, 1e-6, 1e-5, 2.0));
    assert!(vaulted);
    assert!(out.d_cm_final() > 7.9 && out.d_cm_final() < 8.2, "to about half a fiber length: {}", out.d_cm_final());
    assert!((ratio - 1.0).abs() < 1e-3, "no slow-down: {ratio}");
    let (finer, _, _) = run(&sec_3b(Wall::Repulsion, 0.0, 1e-6, 1e-6, 2.0));
    assert!((finer.d_cm_final() - out.d_cm_final()).abs() < 0.01, "converged: {} against {}", finer.d_cm_final(), out.d_cm_final());
}

/// (a) with bdf: the same pole-vault, every step checked against the wall.
#[test]
fn a_repulsion_only_pole_vaults_with_bdf_too() {
    let (out, vaulted, ratio) = run(&RunSpec { integrator: Integrator::Bdf, ..sec_3b(Wall::Repulsion, 0.0, 1e-6, 1e-7, 2.0) });
    assert!(vaulted);
    assert!(out.d_cm_final() > 7.9 && out.d_cm_final() < 8.2, "to about half a fiber length: {}", out.d_cm_final());
    assert!((ratio - 1.0).abs() < 1e-3, "no slow-down: {ratio}");
}

/// (b) with bdf: near contact with the lubricating wall, the same answer as ROS2's.
#[test]
fn b_wall_resistance_with_bdf_too() {
    let (out, vaulted, ratio) = run(&RunSpec { integrator: Integrator::Bdf, ..sec_3b(Wall::Hydro, 0.0, 1e-6, 1e-7, 1.0) });
    assert!(!vaulted);
    assert!(out.d_cm.iter().all(|d| *d < 4.5), "never half way to 8.2σ: {:?}", out.d_cm);
    assert!(ratio > 1.1, "lubrication slows the rotation: {ratio}");
}

#[test]
fn b_wall_resistance_keeps_the_fiber_near_the_wall_and_slows_it() {
    let (out, vaulted, ratio) = run(&sec_3b(Wall::Hydro, 0.0, 1e-6, 1e-5, 1.0));
    assert!(!vaulted);
    assert!(out.d_cm.iter().all(|d| *d < 4.5), "never half way to 8.2σ: {:?}", out.d_cm);
    assert!(ratio > 1.1, "lubrication slows the rotation: {ratio}");
}

#[test]
fn c_shifted_repulsion_pole_vaults_only_with_the_lubrication_capped_near_its_range() {
    // With the cap at 1e-6, as (b): the model departs from the paper here.
    let (_, vaulted, ratio) = run(&sec_3b(Wall::Hydro, 0.05, 1e-6, 1e-5, 1.0));
    assert!(!vaulted && ratio > 1.1, "the model's (c) at ε_min = 1e-6: no pole-vault, slow-down {ratio}");
    // With the cap at ε = 0.03: the paper's pole-vault and period slow-down.
    let (out, vaulted, ratio) = run(&sec_3b(Wall::Hydro, 0.05, 0.03, 1e-5, 2.0));
    assert!(vaulted, "{:?}", out.d_cm);
    assert!(ratio > 1.03 && ratio < 1.1, "slow-down: {ratio}");
    let (finer, _, finer_ratio) = run(&sec_3b(Wall::Hydro, 0.05, 0.03, 1e-6, 2.0));
    assert!((finer.d_cm_final() - out.d_cm_final()).abs() < 0.01 && (finer_ratio - ratio).abs() < 1e-3, "converged");
}

#[test]
fn a_bead_started_inside_the_wall_is_a_parameter_error() {
    let spec = RunSpec { d_cm0: Some(0.3), ..sec_3b(Wall::Repulsion, 0.0, 1e-6, 1e-5, 1.0) };
    let err = spec.validate().unwrap_err().to_string();
    assert!(err.contains("`d_cm0` = 0.3") && err.contains("bead radius"), "{err}");
    // Without a wall the same start is only a height.
    assert!(RunSpec { wall: Wall::None, ..spec }.validate().is_ok());
}

/// With the repulsion switched off (F0* = 0) nothing stops the turning fiber at the wall: a fixed
/// step that puts a bead centre beyond it is an error; an adaptive step is retried smaller and
/// never taken.
#[test]
fn no_step_puts_a_bead_through_the_wall() {
    let unstopped = |tol: Option<f64>| {
        let mut spec = RunSpec { tol, dt: Some(0.01), ..sec_3b(Wall::Repulsion, 0.0, 1e-6, 1e-5, 1.0) };
        spec.fiber.f0 = 0.0;
        simulate(&spec.validate().unwrap(), Recording::default())
    };
    let out = unstopped(None);
    match &out.stop {
        Stop::Failed(e @ Error::ThroughWall { bead, step, t, .. }) => {
            assert!(*bead == 0 || *bead == 14, "an end bead: {bead}");
            let text = e.to_string();
            assert!(text.contains(&format!("step {step}")) && text.contains(&format!("t = {t:.6}")) && text.contains("wall"), "{text}");
        }
        other => panic!("expected a through-wall error, got {other:?}"),
    }
    assert!(out.crossings.iter().all(|c| c.lambda_xz.is_finite()), "what was observed before stays finite");
    let adaptive = unstopped(Some(1e-5));
    assert!(matches!(adaptive.stop, Stop::Failed(Error::StepTooSmall { .. })), "{:?}", adaptive.stop);
    assert!(adaptive.stats.rejected > 10);
    let mut spec = RunSpec { integrator: Integrator::Bdf, ..sec_3b(Wall::Repulsion, 0.0, 1e-6, 1e-5, 1.0) };
    spec.fiber.f0 = 0.0;
    let bdf = simulate(&spec.validate().unwrap(), Recording::default());
    assert!(matches!(bdf.stop, Stop::Failed(Error::StepTooSmall { .. })), "bdf: {:?}", bdf.stop);
}

#[test]
fn a_bead_overlapping_the_wall_gets_finite_rates() {
    // A straight fiber along X with its centre line 0.4σ from the wall: every bead overlaps it by
    // 0.1σ (ε = −0.2). The resistance is taken at ε_min, the repulsion on the true gap.
    use fiber_core::math::Vec3;
    use fiber_core::physics::geometry::{state_len, straight_state};
    use fiber_core::Model;
    use fiber_core::Scene;
    let fiber = FiberSpec::uniform(15, 0.0, 0.1, 2500.0).validate().unwrap();
    let mut model = Model::new(fiber, Scene { wall: Wall::Hydro, ..Scene::unbounded(Flow::Simple, 50.0) });
    let y = straight_state(15, Vec3::X, Vec3::new(0.0, -24.6, 0.0));
    let mut dydt = vec![0.0; state_len(15)];
    model.rates(&y, &mut dydt);
    assert!(dydt.iter().all(|r| r.is_finite()), "{dydt:?}");
    assert!(dydt[4 * 15 + 1] > 0.0, "the repulsion pushes the fiber out of the wall");
}
