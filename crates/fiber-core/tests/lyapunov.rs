//! The largest Lyapunov exponent of a fiber's trajectory (`lyapunov` > 0: a twin renormalised every
//! that much time). A stiff fiber's Jeffery orbit is neutrally stable: neighbouring orbits (other
//! orbit constants, phases) separate linearly, not exponentially, so the finite-time exponent
//! falls towards 0 like ln(t)/t as the run lengthens.

use fiber_core::{simulate, FiberSpec, Flow, Integrator, Recording, RunSpec};

fn stiff(periods: f64) -> fiber_core::Lyapunov {
    let spec = RunSpec {
        periods,
        lyapunov: 2.0,
        integrator: Integrator::Ros2,
        dt: Some(0.01),
        solver: fiber_core::Solver::Chain,
        ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, 2500.0), Flow::Simple, 0.5)
    };
    let outcome = simulate(&spec.validate().unwrap(), Recording::default()).into_result().unwrap();
    outcome.lyapunov.expect("the twin followed to the end")
}

#[test]
fn a_stiff_fiber_s_jeffery_orbit_has_an_exponent_that_vanishes_as_the_run_lengthens() {
    let (short, long) = (stiff(2.0), stiff(8.0));
    eprintln!("2 rotations: {:.5} ± {:.5}; 8 rotations: {:.5} ± {:.5}", short.exponent, short.stderr, long.exponent, long.stderr);
    assert!(long.exponent.abs() < 0.6 * short.exponent.abs(), "falls as the run lengthens: {} then {}", short.exponent, long.exponent);
    assert!(long.exponent.abs() < 0.01, "near 0 after 8 rotations (T γ̇ ≈ 80 each): {}", long.exponent);
    // The running value at the end is the exponent, and it was larger early on.
    let (t_end, last) = *long.running.last().unwrap();
    assert_eq!(last, long.exponent);
    assert!(t_end > 8.0 * 70.0);
    // Over the second half, a neutral orbit's separation grows by about ln 2: 2 ln 2/T.
    assert!(long.late.abs() < 3.0 * 2.0 * 2f64.ln() / t_end, "the second half's rate {} against 2 ln 2/T = {}", long.late, 2.0 * 2f64.ln() / t_end);
}

/// `auto` takes ROS34PW2 for a run that measures its exponent, whatever the stiffness: the twin
/// steps exactly as its reference, which a multistep method's history does not allow (and bs32's
/// steps at its stability bound would let the twin grow in the fastest bending mode, docs/chaos.md);
/// bdf with a twin is refused, naming the key.
#[test]
fn auto_measures_exponents_with_an_l_stable_method() {
    let flexible = |lyapunov| RunSpec { lyapunov, ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, 10.0), Flow::Simple, 0.2) }.validate().unwrap().integrator;
    assert_eq!((flexible(0.0), flexible(2.0)), (Integrator::Bdf, Integrator::Ros34pw2));
    let spec = RunSpec { lyapunov: 2.0, integrator: Integrator::Bdf, ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, 10.0), Flow::Simple, 0.2) };
    let err = spec.validate().unwrap_err().to_string();
    assert!(err.contains("`lyapunov`") && err.contains("bdf"), "{err}");
}
