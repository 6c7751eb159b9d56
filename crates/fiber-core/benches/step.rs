//! Cost of one explicit step, split into assembly (configuration, torques, Z and t) and the LU
//! factor + solve, beside a bare faer LU factor + solve of a matrix of the same size. `observe`
//! prices what the run loop watches after each step (crossings, spin, and the shape the
//! configurational classes are read from) against one evaluation with the chain solver.
//! The `scene` group prices each effect at N = 15: one evaluation without bead–bead excluded
//! volume, unbounded (the default scene), with the wall's repulsion, and with its resistance.
//! `lu_recursion` tries faer's LU recursion threshold on the matrices of N = 15 and 84. The two
//! solvers against each other, N = 5 to 1000: `examples/solver_cost.rs`.
//! Run: `cargo bench -p fiber-core --bench step` (or one group: `... -- lu_recursion`).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::{Mat, Par};
use fiber_core::Model;
use fiber_core::Observer;
use fiber_core::{Flow, Scene, Solver, Wall};
use std::hint::black_box;

mod warm;
use warm::warmed_up;

const SIZES: [usize; 4] = [5, 15, 30, 60];

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("step");
    for n in SIZES {
        let (mut model, y) = warmed_up(n, Solver::Lu);
        let mut dydt = vec![0.0; y.len()];
        group.bench_with_input(BenchmarkId::new("assembly", n), &n, |b, _| b.iter(|| model.assemble(black_box(&y))));
        group.bench_with_input(BenchmarkId::new("assembly+lu", n), &n, |b, _| {
            b.iter(|| {
                model.assemble(black_box(&y));
                model.solve();
            })
        });
        group.bench_with_input(BenchmarkId::new("whole_rates", n), &n, |b, _| b.iter(|| model.rates(black_box(&y), &mut dydt)));

        // The bare LU of the same matrix, copied in each time (a copy is also what assembly writes).
        model.assemble(&y);
        let a = model.dense().expect("the dense solver").matrix().to_owned();
        let dim = 3 * n;
        let mut lu = Mat::<f64>::zeros(dim, dim);
        let mut rhs = Mat::<f64>::zeros(dim, 1);
        let (mut p, mut pi) = (vec![0usize; dim], vec![0usize; dim]);
        let mut buf = MemBuffer::new(
            factor::lu_in_place_scratch::<usize, f64>(dim, dim, Par::Seq, Default::default()).or(solve::solve_in_place_scratch::<usize, f64>(dim, 1, Par::Seq)),
        );
        group.bench_with_input(BenchmarkId::new("bare_lu", n), &n, |b, _| {
            b.iter(|| {
                lu.copy_from(&a);
                rhs.fill(1.0);
                let stack = MemStack::new(&mut buf);
                let (_, perm) = factor::lu_in_place(lu.as_mut(), &mut p, &mut pi, Par::Seq, stack, Default::default());
                solve::solve_in_place(lu.as_ref(), lu.as_ref(), perm, rhs.as_mut(), Par::Seq, MemStack::new(&mut buf));
                black_box(&rhs);
            })
        });
    }
    group.finish();
}

fn scenes(c: &mut Criterion) {
    let mut group = c.benchmark_group("scene");
    let n = 15;
    let (warm, y) = warmed_up(n, Solver::Lu);
    // The wall 0.1σ below the lowest bead: the near field, the repulsion acting.
    let lowest = warm.config().position.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
    let height = 2.0 * (0.1 + 0.5 - lowest);
    for (name, f0, wall) in
        [("no_excluded_volume", 0.0, Wall::None), ("unbounded", 1.0, Wall::None), ("wall_repulsion", 1.0, Wall::Repulsion), ("wall_hydro", 1.0, Wall::Hydro)]
    {
        let mut fiber = warm.fiber().clone();
        fiber.f0 = f0;
        let mut model = Model::new(fiber, Scene { wall, ..Scene::unbounded(Flow::Simple, height) });
        let mut dydt = vec![0.0; y.len()];
        group.bench_function(name, |b| b.iter(|| model.rates(black_box(&y), &mut dydt)));
    }
    group.finish();
}

fn observe(c: &mut Criterion) {
    let mut group = c.benchmark_group("observe");
    for n in [15, 84] {
        let (mut model, y) = warmed_up(n, Solver::Chain);
        let mut dydt = vec![0.0; y.len()];
        group.bench_with_input(BenchmarkId::new("chain_rates", n), &n, |b, _| b.iter(|| model.rates(black_box(&y), &mut dydt)));
        let mut observer = Observer::new(model.topology(), 0, 0.0);
        let mut t = 0.0;
        group.bench_with_input(BenchmarkId::new("observe_step", n), &n, |b, _| {
            b.iter(|| {
                t += 1e-3;
                observer.observe(t, black_box(&y), None);
            })
        });
    }
    group.finish();
}

fn lu_recursion(c: &mut Criterion) {
    let mut group = c.benchmark_group("lu_recursion");
    for n in [15, 84] {
        let (mut model, y) = warmed_up(n, Solver::Lu);
        model.assemble(&y);
        let a = model.dense().expect("the dense solver").matrix().to_owned();
        let dim = 3 * n;
        let mut lu = Mat::<f64>::zeros(dim, dim);
        let (mut p, mut pi) = (vec![0usize; dim], vec![0usize; dim]);
        for threshold in [4, 8, 16, 32, 64] {
            let mut params = <factor::PartialPivLuParams as faer::Auto<f64>>::auto();
            params.recursion_threshold = threshold;
            let mut buf = MemBuffer::new(factor::lu_in_place_scratch::<usize, f64>(dim, dim, Par::Seq, params.into()));
            group.bench_with_input(BenchmarkId::new(format!("N{n}"), threshold), &threshold, |b, _| {
                b.iter(|| {
                    lu.copy_from(&a);
                    factor::lu_in_place(lu.as_mut(), &mut p, &mut pi, Par::Seq, MemStack::new(&mut buf), params.into());
                    black_box(&lu);
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench, scenes, observe, lu_recursion);
criterion_main!(benches);
