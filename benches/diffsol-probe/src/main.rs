//! diffsol's BDF (0.16, CVODE-like, over nalgebra's dense LU) on the stiff fiber of the bdf issue:
//! N = 15, k(B)* = 2500, C0 = 0.5, three rotations, the period of rotation 2 against the rigid
//! chain's closed form, and what it cost in evaluations of the model.
//!
//! diffsol's BDF builds its Newton matrix I − cJ from the right-hand side's Jacobian as a matrix,
//! which it assembles from Jacobian-vector products (one per column, 4N + 3 = 63 here). The model
//! has no Jacobian of its rates in the state's coordinates, so the products are forward
//! differences of the rates (one evaluation each, the rates at the base point cached): the
//! finite-difference Jacobian SciPy's BDF uses too. Every evaluation is one solve of the model,
//! as `solves` counts them for ours.
//!
//! `cargo run --release --manifest-path benches/diffsol-probe/Cargo.toml -- [tol]` (default 1e-8:
//! rtol = atol = tol on the state, Euler parameters and centre of mass).

use diffsol::{NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod};
use fiber_core::physics::rigid::RigidChain;
use fiber_core::{initial_state, simulate, FiberSpec, Flow, Model, Recording, RunSpec, Solver};
use std::cell::{Cell, RefCell};
use std::time::Instant;

type M = NalgebraMat<f64>;
type LS = NalgebraLU<f64>;

fn main() {
    let tol: f64 = std::env::args().nth(1).map_or(1e-8, |s| s.parse().expect("a tolerance"));
    let run = RunSpec { periods: 3.0, solver: Solver::Chain, ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, 2500.0), Flow::Simple, 0.5) }.validate().unwrap();
    let y0 = initial_state(&run);
    let n = y0.len();
    let model = RefCell::new(Model::with_solver(run.fiber.clone(), run.scene(), Solver::Chain));
    let (evaluations, jacobian_products) = (Cell::new(0u64), Cell::new(0u64));
    // The rates at the last base point of a Jacobian-vector product, so a column costs one evaluation.
    let base: RefCell<(Vec<f64>, Vec<f64>)> = RefCell::new((Vec::new(), vec![0.0; n]));
    let rates = |x: &[f64], out: &mut [f64]| {
        evaluations.set(evaluations.get() + 1);
        model.borrow_mut().rates(x, out);
    };
    let problem = OdeBuilder::<M>::new()
        .rtol(tol)
        .atol([tol])
        .h0(0.01)
        .rhs_implicit(
            |x, _p, _t, y| {
                let (xs, mut out) = ((0..n).map(|i| x[i]).collect::<Vec<_>>(), vec![0.0; n]);
                rates(&xs, &mut out);
                (0..n).for_each(|i| y[i] = out[i]);
            },
            |x, _p, _t, v, y| {
                jacobian_products.set(jacobian_products.get() + 1);
                let xs: Vec<f64> = (0..n).map(|i| x[i]).collect();
                let vs: Vec<f64> = (0..n).map(|i| v[i]).collect();
                let mut base = base.borrow_mut();
                if base.0 != xs {
                    let mut f0 = vec![0.0; n];
                    rates(&xs, &mut f0);
                    *base = (xs.clone(), f0);
                }
                let norm_v = vs.iter().map(|a| a * a).sum::<f64>().sqrt();
                if norm_v == 0.0 {
                    (0..n).for_each(|i| y[i] = 0.0);
                    return;
                }
                let eps = 1e-8 * (1.0 + xs.iter().map(|a| a * a).sum::<f64>().sqrt()) / norm_v;
                let shifted: Vec<f64> = xs.iter().zip(&vs).map(|(a, b)| a + eps * b).collect();
                let mut f1 = vec![0.0; n];
                rates(&shifted, &mut f1);
                (0..n).for_each(|i| y[i] = (f1[i] - base.1[i]) / eps);
            },
        )
        .init(move |_p, _t, y| (0..n).for_each(|i| y[i] = y0[i]), n)
        .build()
        .unwrap();
    let mut solver = problem.bdf::<LS>().unwrap();
    let started = Instant::now();
    // R_y of the end-to-end vector of a state, and the crossings of the XZ plane (the start at t = 0 one).
    let r_y = |y: &[f64]| model.borrow_mut().configuration_of(y).end_to_end().y;
    let state_of = |v: &diffsol::NalgebraVec<f64>| (0..n).map(|i| v[i]).collect::<Vec<f64>>();
    let (mut crossings, mut steps) = (vec![0.0], 0u64);
    let mut previous = (0.0, 0.0);
    while crossings.len() < 5 {
        solver.step().expect("a step");
        steps += 1;
        let t = solver.state().t;
        let ry = r_y(&state_of(solver.state().y));
        if t > 1.0 && previous.1 * ry < 0.0 {
            // The crossing on diffsol's interpolant, by bisection.
            let (mut a, mut b) = (previous.0, t);
            for _ in 0..60 {
                let m = 0.5 * (a + b);
                let rm = r_y(&state_of(&solver.interpolate(m).unwrap()));
                if (rm < 0.0) == (previous.1 < 0.0) {
                    a = m;
                } else {
                    b = m;
                }
            }
            crossings.push(0.5 * (a + b));
        }
        previous = (t, ry);
    }
    let seconds = started.elapsed().as_secs_f64();
    let exact = RigidChain::of(&run.fiber).period();
    let period = crossings[4] - crossings[2];
    println!(
        "diffsol bdf, tol {tol:e}: period of rotation 2 = {period:.7} (closed form {exact:.7}, error {:.2e}); {steps} steps, {} evaluations (with the {} Jacobian-vector products), {:.3} s to t = {:.1}",
        (period / exact - 1.0).abs(),
        evaluations.get(),
        jacobian_products.get(),
        seconds,
        crossings[4]
    );
    // Ours at the same tolerance, two rotations, the same period.
    let ours = RunSpec { periods: 2.0, tol: Some(tol), solver: Solver::Chain, ..RunSpec::new(FiberSpec::uniform(15, 0.1, 0.1, 2500.0), Flow::Simple, 0.5) }
        .validate()
        .unwrap();
    let started = Instant::now();
    let out = simulate(&ours, Recording::default());
    println!(
        "ours (bdf), tol {tol:e}: period of rotation 2 = {:.7} (error {:.2e}); {} steps, {} solves ({} evaluations, {} factorisations), {:.3} s to t = {:.1}",
        out.periods[1],
        (out.periods[1] / exact - 1.0).abs(),
        out.stats.steps,
        out.stats.solves,
        out.stats.evaluations,
        out.stats.factorizations,
        started.elapsed().as_secs_f64(),
        out.t_end
    );
}
