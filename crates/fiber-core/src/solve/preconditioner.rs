//! The preconditioner of [`super::krylov`]: the interacting chain's own G = C M Cᵀ at a past
//! configuration, Cholesky-factored, kept while the fiber stays near that shape and refactored when
//! that is the cheaper way on.
//!
//! Why not a local preconditioner: the free-draining chain of the beads' own mobilities (G
//! block-tridiagonal, O(N)) leaves the interactions' long reach to the iterations. The Stokeslet's
//! 1/r adds to a smooth force field's mobility a logarithm of its wavelength and nothing to a
//! zigzag's, so no local model fits both ends of the spectrum; measured, 10–12 iterations a solve
//! at N = 60–120 (2.5 here), whatever the beads' drag is scaled by (docs/hydrodynamics.md).
//!
//! The factor costs what one dense solve's does (G column by column, each the field of the two
//! beads a unit hinge force loads, by the product's vectorised pairs: O(N²), never M itself;
//! Cholesky, O(N³)); it is shared among the solves until it is refactored. G, its factor and its
//! inverse are held in single precision, one in the other's place (9N² numbers, and 9N² for the
//! factor's inverse between them; G's columns are summed in double precision and rounded once
//! stored): a preconditioner's error only slows
//! the iteration, whose residual stays in double precision, and the stale shape's error is far
//! above single precision's. Measured, N = 120, one rotation: the whole run 8 % faster, the
//! iterations per solve the same within 2 % (docs/hydrodynamics.md).
//!
//! It is applied as G⁻¹ itself, formed from the factor (L⁻ᵀ L⁻¹, twice a factorisation's
//! arithmetic again), not by the factor's two triangular solves: a product with the symmetric
//! G⁻¹'s lower triangle reads the numbers the solves read, once instead of twice, with no chain of
//! dependences, and its column blocks split among threads (the sums in a fixed order, so the
//! same bits on any number). Measured, N = 240, the first 40 time units: one thread about as fast
//! as the solves, two 1.3× faster than one (the solves: 0.96×, the least of five runs each);
//! N = 120, one rotation, 1.2× faster on one thread (docs/hydrodynamics.md).

use super::mobility::hinge_mismatches;
use crate::math::{each_chunk, on_the_processor_s_vectors, Vec3};
use crate::params::Hydrodynamics;
use crate::physics::summation::{self, Components, Precision};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::{cholesky_in_place, cholesky_in_place_scratch};
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::linalg::triangular_inverse::invert_lower_triangular;
use faer::Accum;
use faer::{MatMut, MatRef, Par};
use std::sync::Mutex;

/// A factorisation's cost in iterations, as the refactoring rule counts it: G from the pairs costs
/// a fixed number of products M x, the Cholesky factorisation grows with N. A factorisation takes
/// 9 + 0.04 N iterations' time (`cargo test --release -p fiber-core --lib factor_cost -- --ignored
/// --nocapture`), but the iterations scatter from solve to solve (a Newton iterate's 1, a new
/// step's 5), so the rule refactors early on that figure: whole runs at N = 120 take 20 % less
/// time at 40 + 0.2 N, and within 5 % of the least from half to twice it.
const FACTOR_COST: f64 = 40.0;
const FACTOR_COST_PER_BEAD: f64 = 0.2;

/// The column blocks of G⁻¹'s lower triangle that the application splits into (each a task's,
/// with about equal numbers), from 270 unknowns (90 beads) on; one below, where a solve is a few µs
/// that two threads do no faster (`one_thread_and_two` below: N = 60 1.9 µs on one thread and 2.4 on
/// two, N = 90 even, N = 120 1.2×, N = 240 1.7×).
const BLOCKS: usize = 4;
const BLOCKS_FROM: usize = 270;
/// The dot products' lanes (a 512-bit register of f32).
const LANES: usize = 16;

/// The first column of each block and the end (n), fixed by n alone so that the sums are the
/// same on any number of threads: block b ends where the columns before it hold b/B of the
/// triangle's numbers.
fn column_blocks(n: usize) -> Vec<usize> {
    let blocks = if n >= BLOCKS_FROM { BLOCKS } else { 1 };
    (0..=blocks).map(|b| (n as f64 * (1.0 - (1.0 - b as f64 / blocks as f64).sqrt())).round() as usize).collect()
}

on_the_processor_s_vectors! {
    /// `y[first..] =` the part of G⁻¹ x from the columns `first..end` of G⁻¹'s lower triangle
    /// `inverse` (column-major, n square; G⁻¹ is symmetric): each column read once, for its dot
    /// product with x below the diagonal (row j's number) and its multiple of x_j (the rows
    /// below), four columns at a time so that x and y are loaded once for four.
    fn block_product(inverse: &[f32], x: &[f32], columns: (usize, usize), y: &mut [f32]) => block_product_portable
}

#[inline(always)]
fn block_product_portable(inverse: &[f32], x: &[f32], (first, end): (usize, usize), y: &mut [f32]) {
    let n = x.len();
    let column = |j: usize| &inverse[j * n..(j + 1) * n];
    y[first..].fill(0.0);
    let mut j = first;
    while j + 4 <= end {
        let c = [column(j), column(j + 1), column(j + 2), column(j + 3)];
        let x_j = [x[j], x[j + 1], x[j + 2], x[j + 3]];
        // The four columns' corner (rows j + 1 to j + 3), then the rows below it in lanes.
        let mut dots = [0.0f32; 4];
        for r in j + 1..j + 4 {
            for k in 0..r - j {
                dots[k] += c[k][r] * x[r];
                y[r] += c[k][r] * x_j[k];
            }
        }
        let (below, mut lanes) = (j + 4, [[0.0f32; LANES]; 4]);
        let whole = below + (n - below) / LANES * LANES;
        for at in (below..whole).step_by(LANES) {
            let (x, y) = (&x[at..at + LANES], &mut y[at..at + LANES]);
            let l = c.map(|c| &c[at..at + LANES]);
            for k in 0..LANES {
                for (lanes, l) in lanes.iter_mut().zip(l) {
                    lanes[k] += l[k] * x[k];
                }
                y[k] += l[0][k] * x_j[0] + l[1][k] * x_j[1] + l[2][k] * x_j[2] + l[3][k] * x_j[3];
            }
        }
        for r in whole..n {
            (0..4).for_each(|k| dots[k] += c[k][r] * x[r]);
            y[r] += c[0][r] * x_j[0] + c[1][r] * x_j[1] + c[2][r] * x_j[2] + c[3][r] * x_j[3];
        }
        for (k, mut lanes) in lanes.into_iter().enumerate() {
            let mut width = LANES;
            while width > 1 {
                width /= 2;
                (0..width).for_each(|l| lanes[l] += lanes[l + width]);
            }
            y[j + k] += c[k][j + k] * x_j[k] + dots[k] + lanes[0];
        }
        j += 4;
    }
    for j in j..end {
        let (c, mut dot) = (column(j), 0.0);
        for r in j + 1..n {
            dot += c[r] * x[r];
            y[r] += c[r] * x[j];
        }
        y[j] += c[j] * x[j] + dot;
    }
}

/// The interacting chain's G at one configuration, Cholesky-factored: the preconditioner while the
/// fiber keeps near that shape.
pub(super) struct Reference {
    /// In single precision, lower triangles (column-major, 3(N−1) square): G, then its Cholesky
    /// factor L in its place, then G⁻¹ = L⁻ᵀ L⁻¹ in L's; L⁻¹ between the two.
    inverse: Vec<f32>,
    l_inverse: Vec<f32>,
    /// `column_blocks`, and each block's part of a product (n each).
    blocks: Vec<usize>,
    parts: Vec<f32>,
    /// A solve's right-hand side in single precision.
    z: Vec<f32>,
    /// A column's beads' velocities (6N) and its hinges' mismatches (3(N−1)) in double precision,
    /// one pair of buffers per thread of the pool (made again only if the pool grew), so that the
    /// columns allocate nothing.
    velocity: Vec<Mutex<(Vec<f64>, Vec<f64>)>>,
    scratch: MemBuffer,
    scratch_bytes: usize,
    /// Whether the next solve factors it afresh.
    pub(super) stale: bool,
    /// Solves and iterations since it was factored.
    solves: u64,
    iterations: u64,
    /// Factorisations so far.
    pub(super) factorizations: u64,
}

/// faer's parallelism where the pool this runs in has more than one thread.
fn spare_threads() -> Par {
    match rayon::current_num_threads() {
        1 => Par::Seq,
        threads => Par::rayon(threads),
    }
}

impl Reference {
    pub(super) fn new(hinges: usize) -> Self {
        let scratch = cholesky_in_place_scratch::<f32>(hinges, spare_threads(), Default::default()).or(StackReq::EMPTY);
        let blocks = column_blocks(hinges);
        Reference {
            inverse: vec![0.0; hinges * hinges],
            l_inverse: vec![0.0; hinges * hinges],
            parts: vec![0.0; (blocks.len() - 1) * hinges],
            blocks,
            z: vec![0.0; hinges],
            velocity: Vec::new(),
            scratch: MemBuffer::new(scratch),
            scratch_bytes: scratch.unaligned_bytes_required(),
            stale: true,
            solves: 0,
            iterations: 0,
            factorizations: 0,
        }
    }

    /// G = C M Cᵀ of the beads `components` holds, with hinge `levers`, formed and factored, and
    /// its inverse formed. False if it is not positive definite.
    pub(super) fn factor(&mut self, components: &Components, levers: &[(Vec3, Vec3)], hydrodynamics: Hydrodynamics) -> bool {
        self.form(components, levers, hydrodynamics);
        self.invert()
    }

    /// G's lower triangle into `inverse`, column by column (M itself is never stored), on the
    /// spare threads of the pool: each column one task's, so its numbers do not depend on the
    /// thread.
    fn form(&mut self, components: &Components, levers: &[(Vec3, Vec3)], hydrodynamics: Hydrodynamics) {
        let (n, hinges) = (levers.len() + 1, 3 * levers.len());
        // Column 3k + d, its rows j ≥ k (the lower triangle the factorisation reads): C M Cᵀ of a
        // unit force along d at hinge k, whose loads are on beads k and k + 1 alone: the field of
        // those two beads at the beads from k on, then C.
        if self.velocity.len() < rayon::current_num_threads() {
            self.velocity.resize_with(rayon::current_num_threads(), || Mutex::new((vec![0.0; 6 * n], vec![0.0; hinges])));
        }
        let velocity = &self.velocity;
        // Each task takes its thread's buffers (uncontended).
        let column = |(column, out): (usize, &mut [f32])| {
            let mut buffers = velocity[rayon::current_thread_index().unwrap_or(0)].lock().expect("a column's buffers");
            let (velocity, mismatches) = &mut *buffers;
            let (k, mut unit) = (column / 3, [0.0; 3]);
            unit[column % 3] = 1.0;
            let (f, (inboard, outboard)) = (Vec3::new(unit[0], unit[1], unit[2]), levers[k]);
            let load = |force: Vec3, torque: Vec3| {
                let (force, torque) = (force.to_array(), torque.to_array());
                [force[0], force[1], force[2], torque[0], torque[1], torque[2]]
            };
            let sources = [(k, load(-f, -inboard.cross(f))), (k + 1, load(f, -outboard.cross(f)))];
            summation::field(components, hydrodynamics, Precision::Single, &sources, k, velocity);
            hinge_mismatches(levers, velocity, k, mismatches);
            out[3 * k..].iter_mut().zip(&mismatches[3 * k..]).for_each(|(out, g)| *out = *g as f32);
        };
        each_chunk(spare_threads() != Par::Seq, &mut self.inverse, hinges, column);
    }

    /// The formed G factored and inverted in place (faer's, on the spare threads of the pool: the
    /// same numbers on one thread and on two). False if it is not positive definite.
    fn invert(&mut self) -> bool {
        let (hinges, par) = (self.z.len(), spare_threads());
        (self.stale, self.solves, self.iterations) = (false, 0, 0);
        self.factorizations += 1;
        // faer's scratch for the parallelism at hand (made again only if the pool grew).
        let needed = cholesky_in_place_scratch::<f32>(hinges, par, Default::default()).or(StackReq::EMPTY);
        if needed.unaligned_bytes_required() > self.scratch_bytes {
            (self.scratch, self.scratch_bytes) = (MemBuffer::new(needed), needed.unaligned_bytes_required());
        }
        let l = MatMut::from_column_major_slice_mut(&mut self.inverse, hinges, hinges);
        if cholesky_in_place(l, Default::default(), par, MemStack::new(&mut self.scratch), Default::default()).is_err() {
            return false;
        }
        let (l, l_inverse) =
            (MatRef::from_column_major_slice(&self.inverse, hinges, hinges), MatMut::from_column_major_slice_mut(&mut self.l_inverse, hinges, hinges));
        invert_lower_triangular(l_inverse, l, par);
        let (lower, l_inverse) = (BlockStructure::TriangularLower, MatRef::from_column_major_slice(&self.l_inverse, hinges, hinges));
        triangular::matmul(
            MatMut::from_column_major_slice_mut(&mut self.inverse, hinges, hinges),
            lower,
            Accum::Replace,
            l_inverse.adjoint(),
            BlockStructure::TriangularUpper,
            l_inverse,
            lower,
            1.0,
            par,
        );
        true
    }

    /// z = G_ref⁻¹ z in place, G_ref⁻¹'s column blocks on the spare threads of the pool.
    pub(super) fn solve(&mut self, z: &mut [f64]) {
        let hinges = z.len();
        self.z.iter_mut().zip(z.iter()).for_each(|(s, z)| *s = *z as f32);
        let (inverse, x, blocks) = (&self.inverse, &self.z[..], &self.blocks);
        let part = |(b, y): (usize, &mut [f32])| block_product(inverse, x, (blocks[b], blocks[b + 1]), y);
        each_chunk(blocks.len() > 2 && spare_threads() != Par::Seq, &mut self.parts, hinges, part);
        // The blocks' parts summed in their order, each from its first column's row on (into the
        // single-precision copy of z, read by the products and free now).
        let sum = &mut self.z;
        sum.fill(0.0);
        for (part, &first) in self.parts.chunks(hinges).zip(&blocks[..blocks.len() - 1]) {
            sum[first..].iter_mut().zip(&part[first..]).for_each(|(sum, part)| *sum += part);
        }
        z.iter_mut().zip(sum.iter()).for_each(|(z, sum)| *z = f64::from(*sum));
    }

    /// Count a solve of `iterations` for `n` beads, and mark the factor stale when refactoring is
    /// the cheaper way on: when the solve cost more than the mean since the factorisation, the
    /// factorisation's own cost shared among them. For iterations that grow as the fiber leaves
    /// the shape, that is where the mean cost per solve is least.
    pub(super) fn count(&mut self, iterations: usize, n: usize) {
        let cost = FACTOR_COST + FACTOR_COST_PER_BEAD * n as f64;
        self.solves += 1;
        self.iterations += iterations as u64;
        let mean = (cost + self.iterations as f64) / self.solves as f64;
        if iterations as f64 > mean {
            self.stale = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Instant;

    /// A gently bent chain of `n` beads 1.2σ apart and its hinge levers.
    fn chain(n: usize) -> (Vec<Vec3>, Vec<(Vec3, Vec3)>) {
        let axis: Vec<Vec3> = (0..n).map(|k| Vec3::new((0.05 * k as f64).cos(), (0.05 * k as f64).sin(), 0.1 * (0.3 * k as f64).sin()).normalized()).collect();
        let mut position = vec![Vec3::ZERO];
        for k in 1..n {
            position.push(position[k - 1] + 0.6 * axis[k - 1] + 0.6 * axis[k]);
        }
        (position, (0..n - 1).map(|j| (0.6 * axis[j], 0.6 * axis[j + 1])).collect())
    }

    /// G's columns by the fields of two beads are C M Cᵀ with the dense grand mobility: unbounded,
    /// above the wall, and with the lowest bead through the wall's plane (raised and damped); to
    /// round-off in double precision, to single's in the preconditioner.
    #[test]
    fn g_is_the_constrained_grand_mobility() {
        use crate::physics::mobility;
        use crate::solve::mobility::add_hinge_loads;
        for (n, lowest, hydrodynamics) in [(13, 0.0, Hydrodynamics::Rpy), (20, 0.8, Hydrodynamics::RpyWall), (20, 0.3, Hydrodynamics::RpyWall)] {
            let (mut position, levers) = chain(n);
            // The wall 0.5 below y = 0 at height 1: the chain lifted so its lowest centre is `lowest` above it.
            let low = position.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
            position.iter_mut().for_each(|p| p.y += lowest - 0.5 - low);
            let (dim, hinges) = (6 * n, 3 * (n - 1));
            let mut m = vec![0.0; dim * dim];
            mobility::grand(&position, hydrodynamics, 1.0, &mut m);
            let mut components = Components::new(n);
            components.set_positions(&position, (hydrodynamics == Hydrodynamics::RpyWall).then_some(1.0));
            let mut reference = Reference::new(hinges);
            reference.form(&components, &levers, hydrodynamics);
            let (mut largest, mut single, mut double) = (0.0f64, 0.0f64, 0.0f64);
            for column in 0..hinges {
                let (mut f, mut x, mut want) = (vec![0.0; hinges], vec![0.0; dim], vec![0.0; hinges]);
                f[column] = 1.0;
                add_hinge_loads(&levers, &f, &mut x);
                let v: Vec<f64> = (0..dim).map(|r| (0..dim).map(|c| m[c * dim + r] * x[c]).sum()).collect();
                hinge_mismatches(&levers, &v, 0, &mut want);
                // The same column from the field in double precision.
                let sources: Vec<(usize, [f64; 6])> =
                    (0..n).filter(|k| x[6 * k..6 * k + 6].iter().any(|x| *x != 0.0)).map(|k| (k, x[6 * k..6 * k + 6].try_into().unwrap())).collect();
                let (mut field, mut exact) = (vec![0.0; dim], vec![0.0; hinges]);
                summation::field(&components, hydrodynamics, Precision::Double, &sources, 0, &mut field);
                hinge_mismatches(&levers, &field, 0, &mut exact);
                for (row, want) in want.iter().enumerate().skip(column / 3 * 3) {
                    largest = largest.max(want.abs());
                    single = single.max((f64::from(reference.inverse[column * hinges + row]) - want).abs());
                    double = double.max((exact[row] - want).abs());
                }
            }
            assert!(double < 1e-13 * largest, "N = {n}, {hydrodynamics:?}, lowest {lowest}: {double:e} of {largest}");
            // Its pairs in single precision (the preconditioner's own precision).
            assert!(single < 1e-6 * largest && single > 1e-10 * largest, "N = {n}, {hydrodynamics:?}, lowest {lowest}: {single:e} of {largest}");
        }
    }

    /// The solve is G⁻¹ z: against G's own Cholesky solve in double precision (of G as formed, in
    /// single precision), to single precision's error times G's condition (measured 2·10⁻⁷ to
    /// 6·10⁻⁶; without the corners of the four columns' blocks 0.2), in one block of G⁻¹'s columns and in four (270 and
    /// 297 unknowns, neither a multiple of the four columns taken at a time); and the same bits on
    /// a pool of one thread and of two.
    #[test]
    fn the_solve_is_g_s_inverse_on_any_number_of_threads() {
        use faer::linalg::cholesky::llt::solve::solve_in_place;
        for n in [13, 91, 100] {
            let (position, levers) = chain(n);
            let hinges = 3 * (n - 1);
            let mut components = Components::new(n);
            components.set_positions(&position, None);
            let z: Vec<f64> = (0..hinges).map(|k| (0.37 * k as f64).sin() + 0.2).collect();
            let on = |threads| {
                rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| {
                    let mut reference = Reference::new(hinges);
                    reference.form(&components, &levers, Hydrodynamics::Rpy);
                    let g: Vec<f64> = reference.inverse.iter().map(|g| f64::from(*g)).collect();
                    assert!(reference.invert());
                    let mut x = z.clone();
                    reference.solve(&mut x);
                    (x, g)
                })
            };
            let ((one, g), (two, _)) = (on(1), on(2));
            assert_eq!(one, two, "N = {n}");
            assert_eq!(column_blocks(hinges).len() - 1, if n > 13 { BLOCKS } else { 1 });
            let (mut l, mut want) = (g, z.clone());
            let mut scratch = MemBuffer::new(cholesky_in_place_scratch::<f64>(hinges, Par::Seq, Default::default()));
            let factor = MatMut::from_column_major_slice_mut(&mut l, hinges, hinges);
            cholesky_in_place(factor, Default::default(), Par::Seq, MemStack::new(&mut scratch), Default::default()).unwrap();
            let l = MatRef::from_column_major_slice(&l, hinges, hinges);
            solve_in_place(l, MatMut::from_column_major_slice_mut(&mut want, hinges, 1), Par::Seq, MemStack::new(&mut []));
            let norm = |v: &mut dyn Iterator<Item = f64>| v.map(|x| x * x).sum::<f64>().sqrt();
            let error = norm(&mut one.iter().zip(&want).map(|(x, w)| x - w)) / norm(&mut want.iter().copied());
            assert!(error < 1e-4 && error > 1e-9, "N = {n}: {error:e}");
        }
    }

    /// The mean time of `repeats` calls of `f`.
    fn seconds_a_call(repeats: usize, f: &mut dyn FnMut()) -> f64 {
        let start = Instant::now();
        for _ in 0..repeats {
            f();
        }
        start.elapsed().as_secs_f64() / repeats as f64
    }

    /// The refactoring rule's constants: a factorisation's time over an iteration's (one product
    /// M x and one solve with the factor), N = 30 to 480.
    /// Run: `cargo test --release -p fiber-core --lib factor_cost -- --ignored --nocapture`.
    #[test]
    #[ignore = "a measurement: prints a table"]
    fn factor_cost() {
        println!("{:>5} {:>12} {:>12} {:>10} {:>10} {:>10}", "N", "factor (ms)", "iteration (ms)", "M x (ms)", "ratio", "model");
        for n in [30, 60, 120, 240, 480] {
            let (position, levers) = chain(n);
            let mut reference = Reference::new(3 * (n - 1));
            let mut components = Components::new(n);
            components.set_positions(&position, None);
            let x: Vec<f64> = (0..6 * n).map(|k| (k as f64).sin()).collect();
            let (mut out, mut z) = (vec![0.0; 6 * n], vec![1.0; 3 * (n - 1)]);
            let time = |f: &mut dyn FnMut()| seconds_a_call((2_000_000 / (n * n)).max(2), f);
            let factor = time(&mut || assert!(reference.factor(&components, &levers, Hydrodynamics::Rpy)));
            let iteration = time(&mut || {
                crate::physics::summation::apply(&mut components, Hydrodynamics::Rpy, Precision::Double, &x, &mut out);
                reference.solve(&mut z);
            });
            let product = time(&mut || crate::physics::summation::apply(&mut components, Hydrodynamics::Rpy, Precision::Double, &x, &mut out));
            println!(
                "{n:>5} {:>12.3} {:>12.4} {:>10.4} {:>10.1} {:>10.1}",
                1e3 * factor,
                1e3 * iteration,
                1e3 * product,
                factor / iteration,
                FACTOR_COST + FACTOR_COST_PER_BEAD * n as f64
            );
        }
    }

    /// What the spare thread gives an iteration's parts: the product in single and in double
    /// precision and the preconditioner's solve, each on a pool of one thread and of two, twice
    /// over (the machine's speed moves between runs; compare within one).
    /// Run: `cargo test --release -p fiber-core --lib one_thread_and_two -- --ignored --nocapture`.
    #[test]
    #[ignore = "a measurement: prints a table"]
    fn one_thread_and_two() {
        println!("{:>5} {:>8} {:>12} {:>12} {:>12}", "N", "threads", "single (µs)", "double (µs)", "solve (µs)");
        for n in [60, 120, 240, 480] {
            let (position, levers) = chain(n);
            for threads in [1, 2, 1, 2] {
                rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap().install(|| {
                    let mut reference = Reference::new(3 * (n - 1));
                    let mut components = Components::new(n);
                    components.set_positions(&position, None);
                    assert!(reference.factor(&components, &levers, Hydrodynamics::Rpy));
                    let x: Vec<f64> = (0..6 * n).map(|k| (k as f64).sin()).collect();
                    let (mut out, mut z) = (vec![0.0; 6 * n], vec![1.0; 3 * (n - 1)]);
                    let time = |f: &mut dyn FnMut()| 1e6 * seconds_a_call((20_000_000 / (n * n)).max(2), f);
                    let single = time(&mut || summation::apply(&mut components, Hydrodynamics::Rpy, Precision::Single, &x, &mut out));
                    let double = time(&mut || summation::apply(&mut components, Hydrodynamics::Rpy, Precision::Double, &x, &mut out));
                    let solve = time(&mut || reference.solve(&mut z));
                    println!("{n:>5} {threads:>8} {single:>12.1} {double:>12.1} {solve:>12.1}");
                });
            }
        }
    }
}
