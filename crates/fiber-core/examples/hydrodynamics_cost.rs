//! What bead–bead hydrodynamic interactions cost: one evaluation of the rates, and one ROS2 stage
//! with Z + γhK, free-draining (the dense LU) against `rpy` and `rpy-wall`, N = 5 to 120, on the
//! same bent state (the benchmarks' fiber, [`warm::warmed_up`]; for rpy-wall its lowest bead 1σ
//! above the wall). Alternating batches, each way keeping its fastest (interference only slows a batch),
//! so the ratios survive a shared, noisy machine.
//! Run: `cargo run --release -p fiber-core --example hydrodynamics_cost -- docs/hydrodynamics_cost.csv`
//! (about a minute).

use fiber_core::params::Hydrodynamics;
use fiber_core::{Model, Scene, Solver, Wall};
use std::hint::black_box;
use std::io::Write;
use std::time::Instant;

#[path = "../benches/warm/mod.rs"]
mod warm;
use warm::warmed_up;

const SIZES: [usize; 9] = [5, 10, 15, 20, 30, 42, 60, 84, 120];
const BATCHES: usize = 20;
/// γh of the stage: ROS2's γ = 1 + 1/√2 times a step of 0.01.
const GAMMA_H: f64 = 0.017;

/// Seconds per evaluation (`shifted`: per ROS2 first stage) of one batch of `count`.
fn batch(model: &mut Model, y: &[f64], dydt: &mut [f64], count: usize, shifted: bool) -> f64 {
    let start = Instant::now();
    for _ in 0..count {
        if shifted {
            model.shifted_rates(black_box(y), GAMMA_H, dydt);
        } else {
            model.rates(black_box(y), dydt);
        }
    }
    start.elapsed().as_secs_f64() / count as f64
}

fn main() {
    let path = std::env::args().nth(1).unwrap_or_else(|| "hydrodynamics_cost.csv".into());
    let mut csv = std::fs::File::create(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    writeln!(csv, "n_beads,free_draining,rpy,rpy_wall,free_draining_shifted,rpy_shifted").unwrap();
    println!(
        "{:>5} {:>10} {:>10} {:>10} {:>8} {:>8} | shifted: {:>10} {:>10} {:>8}",
        "N", "free (µs)", "rpy (µs)", "wall (µs)", "rpy/fd", "wall/fd", "free (µs)", "rpy (µs)", "rpy/fd"
    );
    for n in SIZES {
        let (free, y) = warmed_up(n, Solver::Lu);
        let height = free.scene().height;
        let make = |hydrodynamics, wall| Model::with_solver(free.fiber().clone(), Scene { hydrodynamics, wall, ..*free.scene() }, Solver::Lu);
        let mut models = [make(Hydrodynamics::FreeDraining, Wall::None), make(Hydrodynamics::Rpy, Wall::None), make(Hydrodynamics::RpyWall, Wall::Repulsion)];
        // For rpy-wall, the same shape with its lowest bead 1σ above the wall.
        let lowest = free.config().position.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
        let y_wall = {
            let mut y = y.clone();
            y[4 * n + 1] += -0.5 * height + 1.0 - lowest;
            y
        };
        let mut dydt = vec![0.0; y.len()];
        let mut best = [f64::INFINITY; 5];
        let ways: [(usize, bool); 5] = [(0, false), (1, false), (2, false), (0, true), (1, true)];
        // Batches of about a millisecond each.
        let counts: Vec<usize> = ways
            .iter()
            .map(|&(m, shifted)| {
                let state = if m == 2 { &y_wall } else { &y };
                (1e-3 / batch(&mut models[m], state, &mut dydt, 3, shifted)).ceil() as usize
            })
            .collect();
        for _ in 0..BATCHES {
            for (w, &(m, shifted)) in ways.iter().enumerate() {
                let state = if m == 2 { &y_wall } else { &y };
                best[w] = best[w].min(batch(&mut models[m], state, &mut dydt, counts[w], shifted));
            }
        }
        writeln!(csv, "{n},{:e},{:e},{:e},{:e},{:e}", best[0], best[1], best[2], best[3], best[4]).unwrap();
        println!(
            "{n:>5} {:>10.2} {:>10.2} {:>10.2} {:>8.2} {:>8.2} |          {:>10.2} {:>10.2} {:>8.2}",
            best[0] * 1e6,
            best[1] * 1e6,
            best[2] * 1e6,
            best[1] / best[0],
            best[2] / best[0],
            best[3] * 1e6,
            best[4] * 1e6,
            best[4] / best[3]
        );
    }
    println!("wrote {path}");
}
