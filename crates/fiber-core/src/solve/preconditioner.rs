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
//! The factor costs what one dense solve's does (G from the pairs' blocks, O(N²), never M itself;
//! Cholesky, O(N³)); it is shared among the solves until it is refactored. It is held and applied
//! in single precision (9N² numbers, beside G's 9N² doubles): a preconditioner's error only slows
//! the iteration, whose residual stays in double precision, and the stale shape's error is far
//! above single precision's. Measured, N = 120, one rotation: the whole run 8 % faster, the
//! iterations per solve the same within 2 % (docs/hydrodynamics.md).

use crate::math::Vec3;
use crate::params::Hydrodynamics;
use crate::physics::mobility;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::{cholesky_in_place, cholesky_in_place_scratch};
use faer::{MatMut, MatRef, Par};

/// A factorisation's cost in iterations, as the refactoring rule counts it: G from the pairs costs
/// a fixed number of products M x, the Cholesky factorisation grows with N. A factorisation takes
/// 9 + 0.04 N iterations' time (`cargo test --release -p fiber-core --lib factor_cost -- --ignored
/// --nocapture`), but the iterations scatter from solve to solve (a Newton iterate's 1, a new
/// step's 5), so the rule refactors early on that figure: whole runs at N = 120 take 20 % less
/// time at 40 + 0.2 N, and within 5 % of the least from half to twice it.
const FACTOR_COST: f64 = 40.0;
const FACTOR_COST_PER_BEAD: f64 = 0.2;

/// The interacting chain's G at one configuration, Cholesky-factored: the preconditioner while the
/// fiber keeps near that shape.
pub(super) struct Reference {
    /// G (column-major, 3(N−1) square), then its factor in single precision (lower triangle).
    g: Vec<f64>,
    l: Vec<f32>,
    /// A solve's right-hand side in single precision.
    z: Vec<f32>,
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
        Reference {
            g: vec![0.0; hinges * hinges],
            l: vec![0.0; hinges * hinges],
            z: vec![0.0; hinges],
            scratch: MemBuffer::new(scratch),
            scratch_bytes: scratch.unaligned_bytes_required(),
            stale: true,
            solves: 0,
            iterations: 0,
            factorizations: 0,
        }
    }

    /// G = C M Cᵀ of beads at `position` with hinge `levers`, from the pairs' blocks (M itself is
    /// never stored), then factored. False if it is not positive definite. Both on the spare
    /// threads of the pool: G by its hinges' columns (each one task's, summed in a fixed order),
    /// the Cholesky factorisation by faer's (the same numbers on one thread and on two).
    pub(super) fn factor(&mut self, position: &[Vec3], levers: &[(Vec3, Vec3)], hydrodynamics: Hydrodynamics, height: f64) -> bool {
        let (n, hinges) = (position.len(), 3 * levers.len());
        // Hinge j's rows of C on bead p: (s I, [l]×), s = −1 and l = a e_j where p = j (the
        // hinge's inboard bead), s = +1 and l = b e_{j+1} where p = j + 1.
        let on_bead = |p: usize| {
            let inboard = (p + 1 < n).then(|| (p, -1.0, levers[p].0.cross_matrix()));
            let outboard = (p > 0).then(|| (p - 1, 1.0, levers[p - 1].1.cross_matrix()));
            [inboard, outboard].into_iter().flatten()
        };
        // Column block k, its rows j ≥ k (the lower triangle the factorisation reads):
        // G_jk = Σ_{p ∈ {j, j+1}, q ∈ {k, k+1}} C_j^p M_pq (C_k^q)ᵀ.
        let column = |(k, out): (usize, &mut [f64])| {
            out.fill(0.0);
            for (q, s_q, lever_q) in [(k, -1.0, levers[k].0.cross_matrix()), (k + 1, 1.0, levers[k].1.cross_matrix())] {
                for p in k..n {
                    let m = mobility::pair_at(position, p, q, hydrodynamics, height);
                    for (j, s_p, lever_p) in on_bead(p).filter(|(j, _, _)| *j >= k) {
                        // T = C_j^p M_pq, 3×6, then T (C_k^q)ᵀ.
                        let mut t = [[0.0; 6]; 3];
                        for (r, row) in t.iter_mut().enumerate() {
                            for c in 0..3 {
                                row[c] = s_p * m.tt[r][c] + (0..3).map(|i| lever_p[r][i] * m.rt[i][c]).sum::<f64>();
                                row[3 + c] = s_p * m.tr[r][c] + (0..3).map(|i| lever_p[r][i] * m.rr[i][c]).sum::<f64>();
                            }
                        }
                        for (r, row) in t.iter().enumerate() {
                            for c in 0..3 {
                                out[c * hinges + 3 * j + r] += s_q * row[c] + (0..3).map(|i| row[3 + i] * lever_q[c][i]).sum::<f64>();
                            }
                        }
                    }
                }
            }
        };
        let par = spare_threads();
        if par == Par::Seq {
            self.g.chunks_mut(3 * hinges).enumerate().for_each(column);
        } else {
            use rayon::prelude::*;
            self.g.par_chunks_mut(3 * hinges).enumerate().for_each(column);
        }
        (self.stale, self.solves, self.iterations) = (false, 0, 0);
        self.factorizations += 1;
        // faer's scratch for the parallelism at hand (made again only if the pool grew).
        let needed = cholesky_in_place_scratch::<f32>(hinges, par, Default::default()).or(StackReq::EMPTY);
        if needed.unaligned_bytes_required() > self.scratch_bytes {
            (self.scratch, self.scratch_bytes) = (MemBuffer::new(needed), needed.unaligned_bytes_required());
        }
        self.l.iter_mut().zip(&self.g).for_each(|(l, g)| *l = *g as f32);
        let l = MatMut::from_column_major_slice_mut(&mut self.l, hinges, hinges);
        cholesky_in_place(l, Default::default(), par, MemStack::new(&mut self.scratch), Default::default()).is_ok()
    }

    /// z = G_ref⁻¹ z in place.
    pub(super) fn solve(&mut self, z: &mut [f64]) {
        let hinges = z.len();
        self.z.iter_mut().zip(z.iter()).for_each(|(s, z)| *s = *z as f32);
        let l = MatRef::from_column_major_slice(&self.l, hinges, hinges);
        faer::linalg::cholesky::llt::solve::solve_in_place(l, MatMut::from_column_major_slice_mut(&mut self.z, hinges, 1), Par::Seq, MemStack::new(&mut []));
        z.iter_mut().zip(&self.z).for_each(|(z, s)| *z = f64::from(*s));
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
    use crate::physics::summation::Components;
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
            let time = |f: &mut dyn FnMut()| {
                let repeats = (2_000_000 / (n * n)).max(2);
                let start = Instant::now();
                for _ in 0..repeats {
                    f();
                }
                start.elapsed().as_secs_f64() / repeats as f64
            };
            let factor = time(&mut || assert!(reference.factor(&position, &levers, Hydrodynamics::Rpy, 25.0)));
            let iteration = time(&mut || {
                crate::physics::summation::apply(&mut components, Hydrodynamics::Rpy, &x, &mut out);
                reference.solve(&mut z);
            });
            let product = time(&mut || crate::physics::summation::apply(&mut components, Hydrodynamics::Rpy, &x, &mut out));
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
}
