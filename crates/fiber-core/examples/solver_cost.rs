//! Cost of one evaluation of the rates against N with each solver of Z ω = t, measured so that the
//! ratio survives a shared, noisy machine: both solvers evaluate the same state in alternating
//! batches, and each keeps the fastest batch (interference only ever slows a batch down).
//!
//! The fiber: the benchmarks' ([`warm::warmed_up`]: N beads, k(B)* = 10, excluded volume on, bent).
//! Run: `cargo run --release -p fiber-core --example solver_cost -- docs/solver_cost.csv`
//! (about 1 min), then `python3 scripts/solver_cost.py docs/solver_cost.csv docs/solver_cost.png`.

use fiber_core::Model;
use fiber_core::Solver;
use std::hint::black_box;
use std::io::Write;
use std::time::Instant;

#[path = "../benches/warm/mod.rs"]
mod warm;
use warm::warmed_up;

const SIZES: [usize; 12] = [5, 10, 15, 20, 30, 42, 60, 84, 120, 250, 500, 1000];
/// The dense LU stops here (0.1 s per evaluation at N = 500).
const LARGEST_DENSE: usize = 250;
const BATCHES: usize = 30;

/// Seconds per evaluation of one batch of `count`.
fn batch(model: &mut Model, y: &[f64], dydt: &mut [f64], count: usize) -> f64 {
    let start = Instant::now();
    for _ in 0..count {
        model.rates(black_box(y), dydt);
    }
    start.elapsed().as_secs_f64() / count as f64
}

fn main() {
    let path = std::env::args().nth(1).unwrap_or_else(|| "solver_cost.csv".into());
    let mut csv = std::fs::File::create(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    writeln!(csv, "n_beads,lu_seconds,chain_seconds").unwrap();
    println!("{:>5} {:>12} {:>12} {:>9}", "N", "lu (µs)", "chain (µs)", "lu/chain");
    for n in SIZES {
        let (mut chain, y) = warmed_up(n, Solver::Chain);
        let mut dense = (n <= LARGEST_DENSE).then(|| Model::with_solver(chain.fiber().clone(), *chain.scene(), Solver::Lu));
        let mut dydt = vec![0.0; y.len()];
        // Batches of about a millisecond each.
        let mut size = |model: &mut Model| (1e-3 / batch(model, &y, &mut dydt, 3)).ceil() as usize;
        let (chain_count, lu_count) = (size(&mut chain), dense.as_mut().map_or(0, &mut size));
        let (mut lu_best, mut chain_best) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..BATCHES {
            chain_best = chain_best.min(batch(&mut chain, &y, &mut dydt, chain_count));
            if let Some(dense) = &mut dense {
                lu_best = lu_best.min(batch(dense, &y, &mut dydt, lu_count));
            }
        }
        writeln!(csv, "{n},{},{chain_best:e}", if dense.is_some() { format!("{lu_best:e}") } else { String::new() }).unwrap();
        let ratio = if dense.is_some() { format!("{:9.1}", lu_best / chain_best) } else { format!("{:>9}", "-") };
        let lu = if dense.is_some() { format!("{:12.2}", lu_best * 1e6) } else { format!("{:>12}", "-") };
        println!("{n:>5} {lu} {:>12.2} {ratio}", chain_best * 1e6);
    }
    println!("wrote {path}");
}
