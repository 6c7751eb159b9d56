//! `fibersweep one`: a single fiber from the straight start, reported as a table or as JSON.

use anyhow::Result;
use fiber_core::{simulate, FiberSpec, Flow, Integrator, PerJoint, Recording, RunSpec, Stop};
use std::process::ExitCode;

#[derive(clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Number of beads N.
    #[arg(long, default_value_t = 15)]
    n_beads: usize,
    /// Ball length beyond the sphere surface, σ.
    #[arg(long, default_value_t = 0.1)]
    k1: f64,
    /// Socket length beyond the sphere surface, σ.
    #[arg(long, default_value_t = 0.1)]
    k2: f64,
    /// Bending stiffness k(B)*.
    #[arg(long)]
    k_bend: f64,
    /// Twisting stiffness k(T)* [default: 2/3 of k_bend].
    #[arg(long)]
    k_twist: Option<f64>,
    /// Excluded-volume strength F0*.
    #[arg(long, default_value_t = 1.0)]
    f0: f64,
    /// Orbit constant of the straight start in the XZ plane (a number ≥ 0, or inf).
    #[arg(long)]
    c0: f64,
    /// Imposed flow.
    #[arg(long, value_enum, default_value_t = FlowArg::Simple)]
    flow: FlowArg,
    /// Channel height H/σ.
    #[arg(long, default_value_t = 25.0)]
    height: f64,
    /// Run length in rotations.
    #[arg(long, default_value_t = 10.0)]
    periods: f64,
    /// Time step, 1/γ̇ [default: 1/(3.9·k_bend), at most 0.01].
    #[arg(long)]
    dt: Option<f64>,
    /// Time integrator.
    #[arg(long, value_enum, default_value_t = IntegratorArg::Euler)]
    integrator: IntegratorArg,
    /// Local error tolerance: the step adapts (bs32, ros2) [default: none; 1e-6 for bs32].
    #[arg(long)]
    tol: Option<f64>,
    /// Upper bound on simulated time, 1/γ̇ [default: 2 × periods × the rigid-chain period].
    #[arg(long)]
    t_max: Option<f64>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum FlowArg {
    Simple,
    Parabolic,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum IntegratorArg {
    Euler,
    Heun,
    Rk4,
    Bs32,
    Ros2,
}

impl Args {
    fn spec(&self) -> RunSpec {
        let mut fiber = FiberSpec::uniform(self.n_beads, self.k1, self.k2, self.k_bend);
        fiber.k_twist = self.k_twist.map(PerJoint::Uniform);
        fiber.f0 = self.f0;
        let flow = match self.flow {
            FlowArg::Simple => Flow::Simple,
            FlowArg::Parabolic => Flow::Parabolic,
        };
        let mut spec = RunSpec::new(fiber, flow, self.c0);
        spec.height = self.height;
        spec.periods = self.periods;
        spec.dt = self.dt;
        spec.t_max = self.t_max;
        spec.tol = self.tol;
        spec.integrator = match self.integrator {
            IntegratorArg::Euler => Integrator::Euler,
            IntegratorArg::Heun => Integrator::Heun,
            IntegratorArg::Rk4 => Integrator::Rk4,
            IntegratorArg::Bs32 => Integrator::Bs32,
            IntegratorArg::Ros2 => Integrator::Ros2,
        };
        spec
    }
}

pub fn run(args: Args) -> Result<ExitCode> {
    let run = args.spec().validate()?;
    let started = std::time::Instant::now();
    let outcome = simulate(&run, Recording::default());
    let wall = started.elapsed().as_secs_f64();
    let failure = match &outcome.stop {
        Stop::Failed(e) => Some(e.to_string()),
        _ => None,
    };
    if args.json {
        let json = serde_json::json!({
            "n_beads": run.fiber.n_beads, "k1": run.fiber.k1, "k2": run.fiber.k2,
            "k_bend": args.k_bend, "k_twist": run.fiber.k_twist[0], "f0": run.fiber.f0,
            "c0": if run.c0.is_finite() { serde_json::json!(run.c0) } else { serde_json::json!("inf") },
            "flow": run.flow.name(), "height": run.height, "periods": run.periods,
            "integrator": run.integrator.name(), "dt": run.dt, "tol": run.tol,
            "period_mean": finite_or_null(outcome.period_mean()),
            "periods_each": outcome.periods,
            "lambda_xz": outcome.crossings.iter().map(|c| c.lambda_xz).collect::<Vec<_>>(),
            "t_cross": outcome.crossings.iter().map(|c| c.t).collect::<Vec<_>>(),
            "c_apparent": outcome.apparent_orbit_constants().into_iter().map(finite_or_null).collect::<Vec<_>>(),
            "spins": outcome.spins,
            "rigid_ar_e": outcome.rigid_ar_e, "theta0_deg": outcome.theta0,
            "t_end": outcome.t_end, "steps": outcome.stats.steps, "rejected": outcome.stats.rejected, "solves": outcome.stats.solves,
            "wall_time_s": wall,
            "end_to_end_length": { "initial": outcome.initial_length, "min": outcome.min_length, "max": outcome.max_length },
            "elastic_energy_end": outcome.final_energy,
            "status": if failure.is_some() { "failed" } else { "ok" },
            "error": failure,
        });
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        print_table(&run, &outcome, wall);
    }
    Ok(if failure.is_some() { ExitCode::from(1) } else { ExitCode::SUCCESS })
}

fn finite_or_null(x: f64) -> serde_json::Value {
    if x.is_finite() {
        serde_json::json!(x)
    } else {
        serde_json::Value::Null
    }
}

fn print_table(run: &fiber_core::Run, outcome: &fiber_core::Outcome, wall: f64) {
    println!(
        "N = {}, k1 = {}, k2 = {}, k(B)* = {}, k(T)* = {}, F0* = {}, C0 = {}, {} flow, H/σ = {}, {} dt = {}",
        run.fiber.n_beads,
        run.fiber.k1,
        run.fiber.k2,
        run.fiber.k_bend[0],
        run.fiber.k_twist[0],
        run.fiber.f0,
        run.c0,
        run.flow.name(),
        run.height,
        run.integrator.name(),
        run.dt
    );
    println!("start: straight in the XZ plane at θ0 = {:.4}° from Z (tan θ0 = C0·ar_e, rigid ar_e = {:.5})", outcome.theta0, outcome.rigid_ar_e);
    println!("{:>9} {:>12} {:>10} {:>10} {:>10}", "crossing", "t", "λxz (°)", "C (Eq. 4)", "T γ̇");
    let apparent = outcome.apparent_orbit_constants();
    for (i, c) in outcome.crossings.iter().enumerate() {
        // The rotation ending at crossing i (i even, ≥ 2) is rotation i/2.
        let period = if i >= 2 && i % 2 == 0 { format!("{:.4}", outcome.periods[i / 2 - 1]) } else { String::new() };
        println!("{:>9} {:>12.4} {:>10.4} {:>10.4} {:>10}", i, c.t, c.lambda_xz, apparent[i], period);
    }
    println!(
        "rotations: {}, mean T γ̇ = {:.5}, t_end = {:.3}, steps = {} ({} rejected), solves = {}, wall time = {:.2} s",
        outcome.periods.len(),
        outcome.period_mean(),
        outcome.t_end,
        outcome.stats.steps,
        outcome.stats.rejected,
        outcome.stats.solves,
        wall
    );
    match &outcome.stop {
        Stop::Rotations => {}
        Stop::TimeLimit => println!("stopped at t_max = {} before all rotations were seen", run.t_max),
        Stop::Failed(e) => println!("FAILED: {e}"),
    }
}
