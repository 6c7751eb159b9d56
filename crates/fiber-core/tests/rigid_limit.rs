//! Stiff fibers (k(B)* = 2500, k(T)*/k(B)* = 2/3, k1 = k2 = 0.1, Sec. III A) behave as rigid
//! bodies: Jeffery orbits at the equivalent aspect ratio of the measured period, a period
//! independent of C0 and of the flow, the analytic period of a rigid bead chain (see
//! `fiber_core::rigid` for its derivation), and no orbit drift.
//!
//! Explicit Euler at dt = 1.5e-4 (73 % of its stability limit at this stiffness), with the chain
//! solver (the same ω as the dense LU to round-off, `tests/chain.rs`; the file runs in 86 s here
//! against 405 s with the LU). The period's time-step error is second order here: over one orbit of
//! the autonomous rotation the first-order errors cancel (halving dt changes T γ̇ by < 1e-9), so
//! what remains is finite stiffness.

use fiber_core::physics::rigid::{equivalent_aspect_ratio_from_period, jeffery_spins_per_period, jeffery_theta, RigidChain};
use fiber_core::{simulate, FiberSpec, Flow, Integrator, Outcome, Recording, RunSpec, Solver, Stop};

const DT: f64 = 1.5e-4;
const C0S: [f64; 5] = [f64::INFINITY, 2.0, 0.5, 0.1, 0.05];

fn stiff(n: usize, c0: f64, flow: Flow, periods: f64, sample_every: u64) -> (Outcome, f64) {
    let spec = RunSpec {
        periods,
        dt: Some(DT),
        integrator: Integrator::Euler,
        solver: Solver::Chain,
        ..RunSpec::new(FiberSpec::uniform(n, 0.1, 0.1, 2500.0), flow, c0)
    };
    let run = spec.validate().unwrap();
    let analytic = RigidChain::of(&run.fiber).period();
    let out = simulate(&run, Recording { sample_every, ..Recording::default() });
    assert_eq!(out.stop, Stop::Rotations, "N = {n}, C0 = {c0}, {flow:?}: {:?}", out.stop);
    (out, analytic)
}

/// One rotation at each C0 of Table I in one flow: the period, the orbit shape, the Table I
/// ratios and the end-to-end length. Returns the periods.
fn table_one(flow: Flow) -> Vec<f64> {
    let mut periods = Vec::new();
    for c0 in C0S {
        let (out, analytic) = stiff(15, c0, flow, 1.0, 200);
        let period = out.periods[0];
        assert!((period / analytic - 1.0).abs() < 1e-3, "C0 = {c0}: T γ̇ = {period} vs rigid chain {analytic}");
        let ar_e = equivalent_aspect_ratio_from_period(period);

        // Orbit θ(φ) follows Jeffery's Eq. 1 at ar_e.
        let worst = out.samples.iter().map(|s| (s.theta - jeffery_theta(c0, ar_e, s.phi)).abs()).fold(0.0, f64::max).to_degrees();
        assert!(worst < 0.1, "C0 = {c0}: orbit departs from Jeffery's by {worst}°");

        // Table I: simulated / Jeffery for λxz, λyz and spins per period.
        let lambda_xz = (c0 * ar_e).atan().to_degrees();
        for c in &out.crossings {
            assert!((c.lambda_xz / lambda_xz - 1.0).abs() < 0.01, "C0 = {c0}: λxz {} vs {lambda_xz}", c.lambda_xz);
        }
        let lambda_yz = c0.atan().to_degrees();
        assert!((out.lambda_yz_max / lambda_yz - 1.0).abs() < 0.01, "C0 = {c0}: λyz {} vs {lambda_yz}", out.lambda_yz_max);
        let spins = jeffery_spins_per_period(c0, ar_e);
        if c0.is_finite() {
            assert!((out.spins[0] / spins - 1.0).abs() < 0.01, "C0 = {c0}: spins {} vs {spins}", out.spins[0]);
        } else {
            assert!(out.spins[0].abs() < 1e-6, "in the XY plane the fiber does not spin: {}", out.spins[0]);
        }

        // End-to-end length changes by less than 0.2 % in the orbit (the paper's criterion of
        // rigidity). The curvature of the parabolic profile bends the fiber more: a beam estimate
        // (load 3(y² − ⟨y²⟩)/H per bead, centre moment ≈ 52 at H = 25, curvature ≈ 0.017/σ) gives
        // a shortening of order 0.3 %; the paper does not state H for Sec. III A.
        let change = (out.max_length - out.min_length) / out.initial_length;
        let limit = if flow == Flow::Simple { 2e-3 } else { 3e-3 };
        assert!(change < limit, "C0 = {c0}: end-to-end length changed by {change}");
        eprintln!(
            "{flow:?} C0 = {c0}: T γ̇ = {period:.6} ({:+.2e} vs rigid), orbit within {worst:.4}°, λxz ratio {:.5}, λyz ratio {:.5}, spins {:.4} (Jeffery {spins:.4}), length change {:.3} %",
            period / analytic - 1.0,
            out.crossings[1].lambda_xz / lambda_xz,
            out.lambda_yz_max / lambda_yz,
            out.spins[0],
            100.0 * change
        );
        periods.push(period);
    }
    let spread = periods.iter().cloned().fold(f64::MIN, f64::max) / periods.iter().cloned().fold(f64::MAX, f64::min) - 1.0;
    assert!(spread < 1e-3, "{flow:?}: period depends on C0: {periods:?}");
    periods
}

#[test]
fn simple_shear_period_is_rigid_and_orbits_are_jeffery() {
    table_one(Flow::Simple);
}

#[test]
fn parabolic_flow_period_equals_simple_shear() {
    let parabolic = table_one(Flow::Parabolic);
    // Simple shear at the same C0, for comparison: one extra rotation at C0 = ∞ and 0.1.
    for (i, c0) in C0S.into_iter().enumerate().filter(|(_, c)| *c == f64::INFINITY || *c == 0.1) {
        let (simple, _) = stiff(15, c0, Flow::Simple, 1.0, 0);
        let ratio = parabolic[i] / simple.periods[0] - 1.0;
        assert!(ratio.abs() < 1e-3, "C0 = {c0}: parabolic/simple − 1 = {ratio}");
    }
}

/// The straight start carries a one-time phase lag: the fiber bends within ~1/ρ and its
/// end-to-end vector's phase shifts once, so the first rotation differs from the chain's period
/// (−3.2e-4 at N = 15: that shift, not a period error). From the second rotation on, the period is
/// the closed-form chain's. ROS2 and ROS34PW2 at dt = 0.002: their time-step errors are far below
/// 1e-5 here; bdf at its default tolerance likewise.
#[test]
fn periodic_period_is_the_rigid_chain_s() {
    for (n, integrator) in [(10, Integrator::Ros2), (15, Integrator::Ros2), (15, Integrator::Ros34pw2), (15, Integrator::Bdf)] {
        // bdf at its default tolerance.
        let dt = (integrator != Integrator::Bdf).then_some(0.002);
        let spec = RunSpec {
            periods: 3.0,
            dt,
            integrator,
            solver: Solver::Chain,
            ..RunSpec::new(FiberSpec::uniform(n, 0.1, 0.1, 2500.0), Flow::Simple, f64::INFINITY)
        };
        let run = spec.validate().unwrap();
        let analytic = RigidChain::of(&run.fiber).period();
        let out = simulate(&run, Recording::default());
        assert_eq!(out.periods.len(), 3, "N = {n}: {:?}", out.stop);
        for (i, period) in out.periods.iter().enumerate().skip(1) {
            let residual = period / analytic - 1.0;
            let name = integrator.name();
            assert!(residual.abs() < 1e-5, "N = {n}, {name}, rotation {}: T γ̇ = {period} vs {analytic} ({residual:e})", i + 1);
            eprintln!("N = {n}, {name}, rotation {}: T γ̇ = {period:.8}, {residual:+.2e} against the rigid chain", i + 1);
        }
        // The lag shows in the first rotation only, and is far larger than what follows.
        eprintln!("N = {n}, rotation 1: {:+.2e} (the start's lag)", out.periods[0] / analytic - 1.0);
    }
}

#[test]
fn stiff_orbit_does_not_drift_in_ten_periods() {
    let (out, _) = stiff(15, 0.1, Flow::Simple, 10.0, 0);
    let first = out.crossings[0].lambda_xz;
    let drift = out.crossings.iter().map(|c| (c.lambda_xz - first).abs()).fold(0.0, f64::max);
    assert!(drift < 0.3, "λxz drifted by {drift}° in 10 periods");
    assert_eq!(out.periods.len(), 10);
    // The time averages (the start-up cut) are the Jeffery orbit's: its start's λxz and C0 (0.3°
    // of λxz there is 0.001 in C), each with a batch-means error below that.
    let lambda = out.lambda_average();
    assert!((lambda.mean - first).abs() < 0.3 && lambda.stderr < 0.3, "λxz averages {lambda:?}, started at {first}");
    let c = out.orbit_constant_average();
    assert!((c.mean - 0.1).abs() < 0.002 && c.stderr < 0.002, "the orbit constant averages {c:?}, C0 = 0.1");
}
