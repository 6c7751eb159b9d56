//! The configurational classes of Figs. 13–17 (Sec. III C 3) on converged runs of the paper's
//! fiber (N = 15, k1 = k2 = 0.1, H/σ = 25; BS3(2) at tolerance 10⁻⁶, the Table II sweep's setting),
//! and the symmetry that explains where this model differs from the paper.
//!
//! The paper names 3C1 (S-loopturn) for k(B)* = 10 and 3B (U-turn) for k(B)* = 50 drifting up in
//! simple shear. Here, both end in pure S-turns (3C2): simple shear about the centre of mass is
//! odd (u(−r) = −u(r)) and the chain is symmetric end to end, so a fiber started straight keeps the
//! point symmetry r_k = −r_{N−1−k} about its centre; every bend is an S (parity +1), and a U or J
//! never forms. The k(B)* = 10 fiber drifts all the way into the XY plane, where the paper's own
//! parabolic run ends too. In parabolic flow the velocity's curvature breaks the symmetry, and
//! k(B)* = 50 then ends in U-turns.

use fiber_core::{simulate, Class, ClassRule, FiberSpec, Flow, Integrator, Outcome, Recording, RunSpec, Snapshots, Solver};

fn run(k_bend: f64, c0: f64, flow: Flow, periods: f64, snapshots: Snapshots) -> Outcome {
    run_with(Integrator::Bs32, k_bend, c0, flow, periods, snapshots)
}

fn run_with(integrator: Integrator, k_bend: f64, c0: f64, flow: Flow, periods: f64, snapshots: Snapshots) -> Outcome {
    let spec = RunSpec { periods, integrator, tol: Some(1e-6), solver: Solver::Chain, ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, k_bend), flow, c0) };
    let out = simulate(&spec.validate().unwrap(), Recording { snapshots, ..Recording::default() }).into_result().unwrap();
    assert_eq!(out.half_rotations.len(), out.crossings.len() - 1, "one half rotation between successive crossings");
    out
}

fn classes(out: &Outcome) -> Vec<&'static str> {
    out.classes(&ClassRule::default()).into_iter().map(Class::label).collect()
}

/// The classes of the last `n` half rotations.
fn last(out: &Outcome, n: usize) -> Vec<&'static str> {
    let all = classes(out);
    all[all.len() - n..].to_vec()
}

#[test]
fn a_stiff_fiber_in_the_flow_gradient_plane_rotates_springily_and_a_flexible_one_in_pure_s_turns() {
    // Figs. 13 and 14: C = ∞ orbits, the fiber in the XY plane throughout.
    let stiff = run(70.0, f64::INFINITY, Flow::Simple, 10.0, Snapshots::None);
    assert!(classes(&stiff).iter().all(|c| *c == "3A"), "k(B)* = 70: {:?}", classes(&stiff));
    let flexible = run(20.0, f64::INFINITY, Flow::Simple, 10.0, Snapshots::None);
    assert!(classes(&flexible).iter().all(|c| *c == "3C2"), "k(B)* = 20: {:?}", classes(&flexible));
    // The paper: the same in parabolic flow; here too for k(B)* = 20 (the S is no longer exact).
    let parabolic = run(20.0, f64::INFINITY, Flow::Parabolic, 10.0, Snapshots::None);
    assert!(classes(&parabolic).iter().all(|c| *c == "3C2"), "k(B)* = 20 parabolic: {:?}", classes(&parabolic));
    // What separates them is how far the ends turn back: the hook against the default 150°.
    let hook = |o: &Outcome| o.half_rotations.iter().map(|h| h.hook).fold(0.0, f64::max);
    assert!((130.0..145.0).contains(&hook(&stiff)) && hook(&flexible) > 175.0, "hooks {} {}", hook(&stiff), hook(&flexible));
    assert!(flexible.half_rotations.iter().all(|h| h.spin.abs() < 1e-6 && h.xz_loop == 0.0));
}

#[test]
fn a_very_flexible_fiber_drifting_up_in_simple_shear_ends_in_pure_s_turns_keeping_its_point_symmetry() {
    // Fig. 15's case (the paper: S-loopturns, 3C1).
    let out = run(10.0, 0.5, Flow::Simple, 24.0, Snapshots::LastRotation);
    assert!(last(&out, 20).iter().all(|c| *c == "3C2"), "{:?}", classes(&out));
    assert!(out.lambda_last() > 89.99, "drifted into the XY plane: λxz = {}", out.lambda_last());
    assert!(out.half_rotations.iter().all(|h| h.xz_loop < 0.01), "no half rotation loops visibly in the XZ view");
    // The first half rotation, out of the XY plane, still spins with the orbit: Group 2.
    assert_eq!(classes(&out)[0], "2");
    // The point symmetry, every half rotation and every snapshot of the last rotation.
    assert!(out.half_rotations.iter().all(|h| (h.parity - 1.0).abs() < 1e-6), "an exact S throughout");
    let (from, to) = (out.crossings[out.crossings.len() - 3].t, out.crossings.last().unwrap().t);
    assert!(out.snapshots.len() > 100 && out.snapshots.iter().all(|s| (from..=to).contains(&s.t)), "{} snapshots", out.snapshots.len());
    for s in &out.snapshots {
        let n = s.beads.len();
        let centre: Vec<f64> = (0..3).map(|i| s.beads.iter().map(|b| b[i]).sum::<f64>() / n as f64).collect();
        for k in 0..n {
            for (i, c) in centre.iter().enumerate() {
                let asymmetry = (s.beads[k][i] - c) + (s.beads[n - 1 - k][i] - c);
                assert!(asymmetry.abs() < 1e-8, "t = {}: bead {k} is not the mirror of bead {} through the centre ({asymmetry})", s.t, n - 1 - k);
            }
        }
    }
}

#[test]
fn an_intermediate_fiber_drifting_up_turns_from_spin_rotation_to_s_turns_and_u_turns_need_parabolic_flow() {
    // Fig. 16's case (the paper: U-turns, 3B). Drifting slowly up, it spins with its orbit at first.
    let simple = run(50.0, 0.5, Flow::Simple, 40.0, Snapshots::None);
    assert!(classes(&simple)[..10].iter().all(|c| *c == "2"), "{:?}", classes(&simple));
    assert!(last(&simple, 10).iter().all(|c| *c == "3C2"), "{:?}", classes(&simple));
    assert!(simple.half_rotations.iter().all(|h| (h.parity - 1.0).abs() < 1e-6));
    // In parabolic flow one end bends first and further: a J, the U-turn's travelling bend.
    let parabolic = run(50.0, 0.5, Flow::Parabolic, 40.0, Snapshots::None);
    assert!(last(&parabolic, 10).iter().all(|c| *c == "3B"), "{:?}", classes(&parabolic));
    assert!(parabolic.half_rotations.iter().rev().take(10).all(|h| h.parity.abs() < 0.3));
}

#[test]
fn a_stiff_fiber_in_an_intermediate_orbit_is_a_flexible_spin_rotation() {
    // Fig. 17's case: it settles near λxz = 81° and spins about a turn per half rotation, its bend
    // carried round with it.
    let out = run(70.0, 0.5, Flow::Simple, 24.0, Snapshots::None);
    assert!(classes(&out).iter().all(|c| *c == "2"), "{:?}", classes(&out));
    assert!(out.half_rotations.iter().all(|h| (0.9..1.1).contains(&h.spin.abs()) && (40.0..50.0).contains(&h.hook)));
}

#[test]
fn a_rigid_fiber_rotates_rigidly_in_every_orbit() {
    // Stiff: the L-stable Rosenbrock scheme at the same tolerance (an explicit one is held to
    // steps of the bending relaxation time).
    for c0 in [f64::INFINITY, 0.5, 0.1] {
        let out = run_with(Integrator::Ros2, 2500.0, c0, Flow::Simple, 6.0, Snapshots::None);
        assert!(classes(&out).iter().all(|c| *c == "rigid"), "C0 = {c0}: {:?}", classes(&out));
        assert!(out.half_rotations.iter().all(|h| h.hook < 0.5), "C0 = {c0}: bent by under half a degree");
    }
}
