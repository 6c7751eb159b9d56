//! What a run takes in memory against what the memory check counts before it starts. A test
//! binary of its own: a child's peak as the kernel reports it includes the spawning process's
//! (`common::peak_memory`), and this one's stays small.

mod common;
use common::*;

/// The memory check's estimate for the iterative way is what a run takes: an N = 480 fiber's peak
/// resident memory above an N = 30 one's (the binary, its libraries, the pool) is within 10 % of
/// its estimate (the preconditioner's G, factor and inverse and the factor's inverse, the
/// product's tiles; the O(N) rest left out): measured 0.96–1.0 of it.
#[test]
fn the_iterative_way_takes_the_memory_its_check_counts() {
    use fiber_core::{FiberSpec, Flow, Hydrodynamics, RunSpec, Solver};
    let peak = |n: usize| {
        let n = n.to_string();
        let args =
            ["one", "--n-beads", &n, "--k-bend", "100", "--c0", "inf", "--hydrodynamics", "rpy", "--solver", "krylov", "--t-max", "0.02", "--threads", "1"];
        let (peak, code, stderr) = peak_memory(&args);
        assert_eq!(code, Some(0), "{stderr}");
        peak as f64
    };
    let spec = RunSpec {
        solver: Solver::Krylov,
        hydrodynamics: Hydrodynamics::Rpy,
        ..RunSpec::new(FiberSpec::uniform(480, 0.1, 0.1, 100.0), Flow::Simple, f64::INFINITY)
    };
    let estimate = spec.validate().unwrap().memory_bytes();
    let taken = peak(480) - peak(30);
    assert!((0.9..1.1).contains(&(taken / estimate)), "{:.1} MB taken, {:.1} MB estimated", taken / 1e6, estimate / 1e6);
}
