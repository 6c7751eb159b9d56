//! The two speed targets of the accuracy work, measured head-on (N = 15, k1 = k2 = 0.1, simple shear):
//!
//! 1. Steps per rotation to reach a given accuracy of λxz after 5 rotations (C0 = 0.2), for a stiff
//!    fiber (k(B)* = 2500) and a flexible one (k(B)* = 10), each with its cheapest integrator
//!    setting. Goal: the stiff one within 3× of the flexible one.
//! 2. The Table II job (20 rotations, k(B)* = 10, C0 = 0.2 and 0.1): wall time of settings whose
//!    final λxz is within 0.1° of the reference. Goal: ≤ 2 s.
//!
//! Run: `cargo run --release -p fiber-core --example accuracy_targets` (about 3 min here).

use fiber_core::{simulate, FiberSpec, Flow, Integrator, Outcome, Recording, RunSpec};
use std::time::Instant;

fn run(k_bend: f64, c0: f64, periods: f64, integrator: Integrator, dt: Option<f64>, tol: Option<f64>) -> (Outcome, f64) {
    let spec = RunSpec { periods, dt, tol, integrator, ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, k_bend), Flow::Simple, c0) };
    let run = spec.validate().expect("valid run");
    let start = Instant::now();
    let out = simulate(&run, Recording::default());
    (out, start.elapsed().as_secs_f64())
}

fn lambda_last(o: &Outcome) -> f64 {
    o.crossings.last().map_or(f64::NAN, |c| c.lambda_xz)
}

fn label(integrator: Integrator, dt: Option<f64>, tol: Option<f64>) -> String {
    match (dt, tol) {
        (_, Some(t)) => format!("{} tol={t:e}", integrator.name()),
        (Some(d), None) => format!("{} dt={d}", integrator.name()),
        (None, None) => integrator.name().to_string(),
    }
}

type Setting = (Integrator, Option<f64>, Option<f64>);

/// (setting, error in degrees, steps per rotation) of each setting against `exact`.
fn errors(k_bend: f64, exact: f64, settings: &[Setting]) -> Vec<(String, f64, f64)> {
    settings
        .iter()
        .map(|&(m, dt, tol)| {
            let (o, _) = run(k_bend, 0.2, 5.0, m, dt, tol);
            (label(m, dt, tol), (lambda_last(&o) - exact).abs(), o.stats.steps as f64 / 5.0)
        })
        .collect()
}

fn main() {
    println!("## Target 1: steps per rotation at equal accuracy (λxz after 5 rotations, C0 = 0.2)");
    // References. k(B)* = 10: RK4 at dt = 0.0025 (halving changes λxz by < 1e-9°). k(B)* = 2500:
    // explicit RK4 would need 3·10⁵ steps per rotation, so ROS2 at two small steps, Richardson-
    // extrapolated (second order), with the extrapolation's size as its own error bar.
    let (r10, _) = run(10.0, 0.2, 5.0, Integrator::Rk4, Some(0.0025), None);
    let exact10 = lambda_last(&r10);
    let (coarse, _) = run(2500.0, 0.2, 5.0, Integrator::Ros2, Some(0.00125), None);
    let (fine, _) = run(2500.0, 0.2, 5.0, Integrator::Ros2, Some(0.000625), None);
    let (lc, lf) = (lambda_last(&coarse), lambda_last(&fine));
    let exact2500 = (4.0 * lf - lc) / 3.0;
    println!("reference λxz: k(B)* = 10: {exact10:.9}°; k(B)* = 2500: {exact2500:.9}° (extrapolation moved it {:.1e}°)", (exact2500 - lf).abs());
    let flexible: Vec<Setting> = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8]
        .map(|t| (Integrator::Bs32, None, Some(t)))
        .into_iter()
        .chain([0.02, 0.01].map(|d| (Integrator::Rk4, Some(d), None)))
        .collect();
    let stiff: Vec<Setting> = [0.04, 0.02, 0.01, 0.005, 0.0025]
        .map(|d| (Integrator::Ros2, Some(d), None))
        .into_iter()
        .chain([1e-4, 1e-5, 1e-6].map(|t| (Integrator::Ros2, None, Some(t))))
        .collect();
    let e10 = errors(10.0, exact10, &flexible);
    let e2500 = errors(2500.0, exact2500, &stiff);
    println!("| k(B)* | setting | λxz error (°) | steps per rotation |");
    println!("|---|---|---|---|");
    for (k, rows) in [(10, &e10), (2500, &e2500)] {
        for (s, e, n) in rows.iter() {
            println!("| {k} | {s} | {e:.2e} | {n:.0} |");
        }
    }
    println!("| accuracy (°) | k(B)* = 10: fewest steps/rotation | k(B)* = 2500: fewest steps/rotation | ratio |");
    println!("|---|---|---|---|");
    for eps in [1e-2, 1e-3, 1e-4] {
        let best = |rows: &[(String, f64, f64)]| rows.iter().filter(|(_, e, _)| *e <= eps).min_by(|a, b| a.2.total_cmp(&b.2)).map(|(s, _, n)| (s.clone(), *n));
        match (best(&e10), best(&e2500)) {
            (Some((s10, n10)), Some((s25, n25))) => println!("| {eps:e} | {n10:.0} ({s10}) | {n25:.0} ({s25}) | {:.2} |", n25 / n10),
            _ => println!("| {eps:e} | not reached by the settings tried | | |"),
        }
    }

    println!();
    println!("## Target 2: the Table II job, k(B)* = 10, 20 rotations, λxz within 0.1° of the reference");
    println!("| C0 | setting | final λxz (°) | error (°) | steps | wall (s) |");
    println!("|---|---|---|---|---|---|");
    for c0 in [0.2, 0.1] {
        let (reference, _) = run(10.0, c0, 20.0, Integrator::Rk4, Some(0.005), None);
        let exact = lambda_last(&reference);
        println!("| {c0} | reference rk4 dt=0.005 | {exact:.6} | | {} | |", reference.stats.steps);
        let settings: [Setting; 6] = [
            (Integrator::Bs32, None, Some(1e-3)),
            (Integrator::Bs32, None, Some(1e-4)),
            (Integrator::Bs32, None, Some(1e-5)),
            (Integrator::Bs32, None, Some(1e-6)),
            (Integrator::Rk4, Some(0.02), None),
            (Integrator::Euler, Some(0.005), None),
        ];
        for (m, dt, tol) in settings {
            let (o, wall) = run(10.0, c0, 20.0, m, dt, tol);
            let l = lambda_last(&o);
            println!("| {c0} | {} | {l:.6} | {:.2e} | {} | {wall:.2} |", label(m, dt, tol), (l - exact).abs(), o.stats.steps);
        }
    }
}
