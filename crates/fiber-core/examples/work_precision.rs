//! Work–precision study: error against wall time for every integrator over a range of dt or tol.
//!
//! Run: `cargo run --release -p fiber-core --example work_precision [-- OUT.csv [METHOD,…]]`
//! (the optional list keeps only those integrators, e.g. `ros34pw2,auto`)
//! Prints a Markdown table; writes CSV rows (case, integrator, setting, error, wall, steps,
//! rejected, solves) for `scripts/work_precision.py`, which draws the log-log plot.
//!
//! Cases (N = 15, k1 = k2 = 0.1, simple shear), each against a reference of the same model
//! (classic RK4 at a step where halving it changes the answer by < 1e-9 of it):
//!  (a) the period T γ̇ of one rotation at k(B)* = 2500, C0 = 0.5 (relative error; the analytic
//!      rigid-chain period differs from the converged one by the finite-stiffness −3.24e-4);
//!  (b) λxz at the 10th crossing (5 rotations) at k(B)* = 10, C0 = 0.2 (degrees);
//!  (c) the same at k(B)* = 100.

use fiber_core::{simulate, FiberSpec, Flow, Integrator, Outcome, Recording, RunSpec};
use std::io::Write;
use std::time::Instant;

struct Case {
    name: &'static str,
    k_bend: f64,
    c0: f64,
    periods: f64,
    reference_dt: f64,
    measure: fn(&Outcome) -> f64,
    relative: bool,
}

fn period(o: &Outcome) -> f64 {
    o.periods.first().copied().unwrap_or(f64::NAN)
}
fn lambda_10(o: &Outcome) -> f64 {
    o.crossings.get(10).map_or(f64::NAN, |c| c.lambda_xz)
}

/// The outcome, its wall time and the integrator the run resolved to.
fn run(case: &Case, integrator: Integrator, dt: Option<f64>, tol: Option<f64>) -> (Outcome, f64, Integrator) {
    let spec = RunSpec { periods: case.periods, dt, tol, integrator, ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, case.k_bend), Flow::Simple, case.c0) };
    let run = spec.validate().expect("valid study run");
    let start = Instant::now();
    let out = simulate(&run, Recording::default());
    (out, start.elapsed().as_secs_f64(), run.integrator)
}

fn main() {
    let csv_path = std::env::args().nth(1).unwrap_or_else(|| "work_precision.csv".into());
    let only: Option<Vec<String>> = std::env::args().nth(2).map(|list| list.split(',').map(String::from).collect());
    let cases = [
        Case { name: "a: period k(B)*=2500", k_bend: 2500.0, c0: 0.5, periods: 1.0, reference_dt: 2.5e-4, measure: period, relative: true },
        Case { name: "b: λxz(5 rot) k(B)*=10", k_bend: 10.0, c0: 0.2, periods: 5.0, reference_dt: 2.5e-3, measure: lambda_10, relative: false },
        Case { name: "c: λxz(5 rot) k(B)*=100", k_bend: 100.0, c0: 0.2, periods: 5.0, reference_dt: 5e-4, measure: lambda_10, relative: false },
    ];
    let mut csv = std::fs::File::create(&csv_path).expect("create the CSV file");
    writeln!(csv, "case,integrator,setting,error,wall_s,steps,rejected,solves").unwrap();
    println!("| case | integrator | setting | error | wall (s) | steps | rejected | solves |");
    println!("|---|---|---|---|---|---|---|---|");
    for case in &cases {
        let (reference, ..) = run(case, Integrator::Rk4, Some(case.reference_dt), None);
        let exact = (case.measure)(&reference);
        // Explicit fixed steps: from just inside the stability limit (ρ ≈ 3.7·k(B)*) down by halves.
        let rho = 3.7 * case.k_bend;
        let fixed = |limit: f64| -> Vec<f64> {
            let mut dt = 0.02f64.min(0.9 * limit / rho);
            (0..3)
                .map(|_| {
                    let d = dt;
                    dt /= 2.0;
                    d
                })
                .collect()
        };
        let mut settings: Vec<(Integrator, Option<f64>, Option<f64>)> = Vec::new();
        for (method, limit) in [(Integrator::Euler, 2.0), (Integrator::Heun, 2.0), (Integrator::Rk4, 2.785)] {
            settings.extend(fixed(limit).into_iter().map(|dt| (method, Some(dt), None)));
        }
        settings.extend([1e-4, 1e-5, 1e-6, 1e-7].map(|tol| (Integrator::Bs32, None, Some(tol))));
        settings.extend([0.04, 0.02, 0.01, 0.005].map(|dt| (Integrator::Ros2, Some(dt), None)));
        settings.extend([1e-3, 1e-4, 1e-5].map(|tol| (Integrator::Ros2, None, Some(tol))));
        settings.extend([0.1, 0.05, 0.025, 0.0125].map(|dt| (Integrator::Ros34pw2, Some(dt), None)));
        settings.extend([1e-4, 1e-5, 1e-6, 1e-7, 1e-8].map(|tol| (Integrator::Ros34pw2, None, Some(tol))));
        settings.extend([1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10].map(|tol| (Integrator::Bdf, None, Some(tol))));
        settings.extend([1e-4, 1e-5, 1e-6, 1e-7].map(|tol| (Integrator::Auto, None, Some(tol))));
        settings.retain(|(method, ..)| only.as_ref().is_none_or(|only| only.iter().any(|m| m == method.name())));
        for (method, dt, tol) in settings {
            let (out, wall, chosen) = run(case, method, dt, tol);
            let name = if method == Integrator::Auto { format!("auto ({})", chosen.name()) } else { method.name().to_string() };
            let value = (case.measure)(&out);
            let error = if case.relative { ((value - exact) / exact).abs() } else { (value - exact).abs() };
            let setting = match (dt, tol) {
                (_, Some(t)) => format!("tol={t:e}"),
                (Some(d), None) => format!("dt={d:e}"),
                (None, None) => unreachable!(),
            };
            println!(
                "| {} | {} | {} | {:.2e} | {:.2} | {} | {} | {} |",
                case.name, name, setting, error, wall, out.stats.steps, out.stats.rejected, out.stats.solves
            );
            writeln!(csv, "{},{},{},{:e},{},{},{},{}", case.name, name, setting, error, wall, out.stats.steps, out.stats.rejected, out.stats.solves).unwrap();
        }
    }
    eprintln!("wrote {csv_path}");
}
