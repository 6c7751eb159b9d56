//! The pairs' part of [`crate::physics::summation`]'s product in one precision: `Real` in `LANES`
//! lanes, from the module that declares this one (f64 in 8 for a solve's start and the reference
//! the tests hold; f32 in 16 for the iterations [`crate::physics::summation::Precision::Single`]
//! allows and the preconditioner's columns). The formulas are written once; their literals take
//! the precision's type.
//!
//! Each pair is evaluated once and acts both ways (M_ji = M_ijᵀ: the rotlets change sign). The
//! beads are taken in tiles of [`BLOCK`]: tile (I, J > I) adds to I's rows at once and leaves its
//! part of J's in a buffer of its own, which J's rows add in the order of I after. Every sum runs
//! in an order fixed by the beads alone: the same numbers on any thread count.

use super::{Real, LANES, LOW_PARTS};
use crate::math::{each_chunk, on_the_processor_s_vectors};
use crate::physics::mobility::{rpy_coefficients, rpy_far};

/// Below this many beads the product stays on the calling thread: it is a few µs. Above it the
/// tiles run on the spare threads of the rayon pool it runs in (a sweep's jobs leave none;
/// `fibersweep one` and a sweep's tail do).
const PARALLEL_FROM: usize = 48;
/// Beads per side of a tile (two lanes' worth).
pub const BLOCK: usize = 2 * LANES;
/// Numbers a tile keeps for the beads of one side: 6 per bead.
const SIDE: usize = 6 * BLOCK;
/// 1/(8πηa), 1/(8πηa²), 1/(8πηa³) in the paper's units (a = ½, 8πη = 8).
const TT: Real = 1.0 / 4.0;
const TR: Real = 1.0 / 2.0;
const RR: Real = 1.0;

/// The lanes of the six components (U, Ω or F, T) of some beads.
pub type Lanes = [[Real; LANES]; 6];

/// Which pairs: the unbounded RPY mobility's ([`pair_lanes`]), or above the wall also the
/// Rotne–Prager–Blake correction ([`blake_lanes`]), the wall at y = −`offset`.
#[derive(Clone, Copy)]
pub enum Pairs {
    Unbounded,
    Wall { offset: Real },
}

impl Pairs {
    /// Bead i against a lane's beads: i's side into `own`, theirs (off the diagonal tile) into
    /// `theirs`; in the diagonal tile (`DIAGONAL`), where each pair is met twice, i's side only, and
    /// a lane that is i itself adds nothing (its own blocks are the caller's).
    #[inline(always)]
    pub fn add<const DIAGONAL: bool>(self, i: &Bead, others: &Others, own: &mut Lanes, theirs: &mut Lanes) {
        pair_lanes::<DIAGONAL>(i, others, own, theirs);
        if let Pairs::Wall { offset } = self {
            blake_lanes::<DIAGONAL>(offset, i, others, own, theirs);
        }
    }
}

/// One bead: its index, position (in two parts, [`Sums`]'s) and loads (F, T).
pub struct Bead {
    pub index: usize,
    pub x: [Real; 3],
    pub low: [Real; 3],
    pub f: [Real; 6],
}

/// A lane's beads from index `at`, by component.
pub struct Others {
    pub at: usize,
    pub x: [[Real; LANES]; 3],
    pub low: [[Real; LANES]; 3],
    pub f: Lanes,
}

/// The coordinate a − b of two beads' positions: with low parts, the high parts' difference
/// (exact, [`Sums`]) and the low parts'.
#[inline(always)]
fn difference(a: Real, a_low: Real, b: Real, b_low: Real) -> Real {
    if LOW_PARTS {
        (a - b) + (a_low - b_low)
    } else {
        a - b
    }
}

/// A bead's coordinate from its parts.
#[inline(always)]
fn coordinate(a: Real, a_low: Real) -> Real {
    if LOW_PARTS {
        a + a_low
    } else {
        a
    }
}

/// The pairs' positions and loads by component, padded to whole tiles with far, unloaded beads,
/// and the tiles' buffers.
pub struct Sums {
    n: usize,
    blocks: usize,
    /// x, y, z of every bead, as the pairs take them; with [`LOW_PARTS`], on a grid coarse enough
    /// for the differences of any two to be exact, and the rest in `low`, so that the nearest
    /// pairs' separations keep the precision's relative accuracy however far from the origin.
    pub position: [Vec<Real>; 3],
    low: [Vec<Real>; 3],
    /// F and T of every bead, scaled by a power of two that brings the largest near one, and its
    /// inverse. Single precision's range is narrow: a correction's loads (10⁻⁹–10⁻⁴ at N = 240)
    /// made the far padding beads' terms subnormal numbers, and N = 240's run took 1.2× the time.
    load: [Vec<Real>; 6],
    unscale: f64,
    /// Per tile side I, its rows' sums (6 × BLOCK, component-major) and then, per J, its part of
    /// J's rows.
    rows: Vec<Real>,
    parts: Vec<Real>,
}

impl Sums {
    /// Storage for `n` beads.
    pub fn new(n: usize) -> Self {
        let blocks = n.div_ceil(BLOCK);
        let padded = blocks * BLOCK;
        // The padding beads sit far apart and carry nothing.
        let far = |c: usize| (0..padded).map(|k| 1e6 * (k * 3 + c + 1) as Real).collect();
        Sums {
            n,
            blocks,
            position: [far(0), far(1), far(2)],
            low: std::array::from_fn(|_| vec![0.0; padded]),
            load: std::array::from_fn(|_| vec![0.0; padded]),
            unscale: 1.0,
            rows: vec![0.0; blocks * SIDE],
            parts: vec![0.0; blocks * blocks * SIDE],
        }
    }

    /// The beads at `position`.
    pub fn set_positions(&mut self, position: &[[f64; 3]]) {
        // A grid of 2⁻¹¹ the largest coordinate: its points up to twice that need 13 bits.
        let largest = position.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        let grid = if largest > 0.0 { (largest.log2().floor() - 11.0).exp2() } else { 1.0 };
        for (k, x) in position.iter().enumerate() {
            for (c, x) in x.iter().enumerate() {
                let high = if LOW_PARTS { (x / grid).round() * grid } else { *x };
                (self.position[c][k], self.low[c][k]) = (high as Real, (x - high) as Real);
            }
        }
    }

    /// The beads' loads (F, T by component). The scale is a power of two, so that it changes no
    /// digit of the sums in double precision.
    pub fn set_loads(&mut self, load: &[Vec<f64>; 6]) {
        let largest = load.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        let scale = if largest > 0.0 && largest.is_finite() { (-largest.log2().floor()).exp2() } else { 1.0 };
        for (to, from) in self.load.iter_mut().zip(load) {
            to.iter_mut().zip(from).for_each(|(to, from)| *to = (from * scale) as Real);
        }
        self.unscale = 1.0 / scale;
    }

    /// The pairs' part of M x added to `out` (6N, as [`crate::physics::summation::apply`]'s; it holds the beads' own
    /// terms), bead j's component ending `finish(j, its sum)`.
    pub fn add_to(&mut self, pairs: Pairs, out: &mut [f64], finish: &(impl Fn(usize, f64) -> f64 + Sync)) {
        let (n, blocks) = (self.n, self.blocks);
        let parallel = n >= PARALLEL_FROM && rayon::current_num_threads() > 1;
        let Sums { position, low, load, rows, parts, unscale, .. } = self;
        let unscale = *unscale;
        let first = |(block, (rows, parts)): (usize, (&mut [Real], &mut [Real]))| tiles(pairs, [&*position, &*low], load, block, rows, parts);
        if parallel {
            // Side I of B has the tiles from I on: a task takes I with B − 1 − I, B + 1 tiles each
            // (an odd B's middle side is a task of its own), so that the pool's shares are equal.
            use rayon::prelude::*;
            let (half, middle) = (blocks / 2, blocks % 2);
            let (front_rows, back_rows) = rows.split_at_mut(half * SIDE);
            let (front_parts, back_parts) = parts.split_at_mut(half * blocks * SIDE);
            let ((middle_rows, back_rows), (middle_parts, back_parts)) =
                (back_rows.split_at_mut(middle * SIDE), back_parts.split_at_mut(middle * blocks * SIDE));
            let front = front_rows.par_chunks_mut(SIDE).zip(front_parts.par_chunks_mut(blocks * SIDE));
            let back = back_rows.par_chunks_mut(SIDE).zip(back_parts.par_chunks_mut(blocks * SIDE)).rev();
            rayon::join(
                || {
                    front.zip(back).enumerate().for_each(|(side, (front, back))| {
                        first((side, front));
                        first((blocks - 1 - side, back));
                    })
                },
                || middle_rows.chunks_mut(SIDE).zip(middle_parts.chunks_mut(blocks * SIDE)).for_each(|side| first((half, side))),
            );
        } else {
            rows.chunks_mut(SIDE).zip(parts.chunks_mut(blocks * SIDE)).enumerate().for_each(first);
        }
        let (rows, parts) = (&*rows, &*parts);
        each_chunk(parallel, &mut out[..6 * n], SIDE, |(block, out)| gather(rows, parts, unscale, blocks, block, out, finish));
    }
}

on_the_processor_s_vectors! {
    /// Tile side I = `block`: its rows' sums over the beads of every tile J ≥ I into `rows`, and each
    /// J > I's part from I's beads into `parts` (J's SIDE numbers at J·SIDE; the tiles are owned by
    /// I, so each task writes only its own).
    fn tiles(pairs: Pairs, position: [&[Vec<Real>; 3]; 2], load: &[Vec<Real>; 6], block: usize, rows: &mut [Real], parts: &mut [Real]) => tiles_portable
}

#[inline(always)]
fn tiles_portable(pairs: Pairs, [position, low]: [&[Vec<Real>; 3]; 2], load: &[Vec<Real>; 6], block: usize, rows: &mut [Real], parts: &mut [Real]) {
    let blocks = position[0].len() / BLOCK;
    let lane = |v: &Vec<Real>, at: usize| -> [Real; LANES] { v[at..at + LANES].try_into().expect("a whole lane") };
    let mut own: [Lanes; BLOCK] = [[[0.0; LANES]; 6]; BLOCK];
    for other in block..blocks {
        // Within the diagonal tile each pair is met twice: there only i's side is taken.
        let both = other > block;
        for chunk in 0..BLOCK / LANES {
            let at = other * BLOCK + chunk * LANES;
            let others = Others {
                at,
                x: std::array::from_fn(|c| lane(&position[c], at)),
                low: std::array::from_fn(|c| lane(&low[c], at)),
                f: std::array::from_fn(|c| lane(&load[c], at)),
            };
            let mut theirs: Lanes = [[0.0; LANES]; 6];
            for (k, own) in own.iter_mut().enumerate() {
                let i = block * BLOCK + k;
                let bead = Bead {
                    index: i,
                    x: std::array::from_fn(|c| position[c][i]),
                    low: std::array::from_fn(|c| low[c][i]),
                    f: std::array::from_fn(|c| load[c][i]),
                };
                if both {
                    pairs.add::<false>(&bead, &others, own, &mut theirs);
                } else {
                    pairs.add::<true>(&bead, &others, own, &mut theirs);
                }
            }
            if both {
                for (c, values) in theirs.iter().enumerate() {
                    parts[other * SIDE + c * BLOCK + chunk * LANES..][..LANES].copy_from_slice(values);
                }
            }
        }
    }
    for (k, lanes) in own.iter().enumerate() {
        for (c, values) in lanes.iter().enumerate() {
            rows[c * BLOCK + k] = values.iter().sum();
        }
    }
}

on_the_processor_s_vectors! {
    /// The pairs' part of the field of a few loaded `sources` (bead, F and T, each bead's loads
    /// scaled by `damping`) at the beads from `from` on, added to `out` (6 each;
    /// [`crate::physics::summation::field`]).
    pub fn field_of(pairs: Pairs, sums: &Sums, damping: &impl Fn(usize) -> f64, sources: &[(usize, [f64; 6])], from: usize, out: &mut [f64]) => field_portable
}

#[allow(clippy::useless_conversion)] // f64 from f64 in the double instance.
#[inline(always)]
fn field_portable(pairs: Pairs, sums: &Sums, damping: &impl Fn(usize) -> f64, sources: &[(usize, [f64; 6])], from: usize, out: &mut [f64]) {
    let (n, Sums { position, low, .. }) = (sums.n, sums);
    let zero: Lanes = [[0.0; LANES]; 6];
    for &(s, load) in sources {
        let f = load.map(|x| (x * damping(s)) as Real);
        let bead = Bead { index: s, x: std::array::from_fn(|c| position[c][s]), low: std::array::from_fn(|c| low[c][s]), f };
        for at in (from / LANES * LANES..n).step_by(LANES) {
            let lane = |v: &Vec<Real>| -> [Real; LANES] { v[at..at + LANES].try_into().expect("a whole lane") };
            let (mut x, mut x_low): ([[Real; LANES]; 3], [[Real; LANES]; 3]) =
                (std::array::from_fn(|c| lane(&position[c])), std::array::from_fn(|c| lane(&low[c])));
            // The source's own lane far away (its own blocks are the caller's).
            if (at..at + LANES).contains(&s) {
                (0..3).for_each(|c| (x[c][s - at], x_low[c][s - at]) = (1e6 * (c + 1) as Real, 0.0));
            }
            let (mut mine, mut theirs) = (zero, zero);
            pairs.add::<false>(&bead, &Others { at, x, low: x_low, f: zero }, &mut mine, &mut theirs);
            for p in (at..(at + LANES).min(n)).filter(|&p| p >= from && p != s) {
                (0..6).for_each(|c| out[6 * p + c] += f64::from(theirs[c][p - at]));
            }
        }
    }
}

/// Tile side J = `block`'s beads into `out` (6 each, holding their own terms): their rows' sums
/// and the parts of every I < J, in the order of I, summed in f64 at the loads' own scale.
#[allow(clippy::useless_conversion)] // f64 from f64 in the double instance.
fn gather(rows: &[Real], parts: &[Real], unscale: f64, blocks: usize, block: usize, out: &mut [f64], finish: &impl Fn(usize, f64) -> f64) {
    for (k, out) in out.chunks_exact_mut(6).enumerate() {
        let j = block * BLOCK + k;
        for (c, o) in out.iter_mut().enumerate() {
            let mut sum = *o + f64::from(rows[block * SIDE + c * BLOCK + k]) * unscale;
            for other in 0..block {
                sum += f64::from(parts[(other * blocks + block) * SIDE + c * BLOCK + k]) * unscale;
            }
            *o = finish(j, sum);
        }
    }
}

/// A lab vector's components in the wall's frame of [`crate::physics::mobility`]'s Blake blocks (0: lab z, 1: lab
/// x, 2: the normal, lab y), and back.
const WALL: [usize; 3] = [2, 0, 1];

/// The Rotne–Prager–Blake correction of bead i against a lane's beads, both ways: the formulas of
/// `mobility::blake_tt`, `blake_rt` and `blake_rr` written out lane by lane (M_ij's tt, rt from
/// them at (i, j), tr from rt at (j, i) transposed, rr; M_ji = M_ijᵀ), in the wall's frame and in
/// radii, the wall at y = −`offset`. In the diagonal tile the lane that is i adds nothing.
#[inline(always)]
fn blake_lanes<const DIAGONAL: bool>(offset: Real, i: &Bead, others: &Others, own: &mut Lanes, theirs: &mut Lanes) {
    const R: Real = 0.5;
    let wall = |v: &[Real], c: usize| v[WALL[c]];
    let (fi, ti) = (std::array::from_fn::<Real, 3, _>(|c| wall(&i.f[..3], c)), std::array::from_fn::<Real, 3, _>(|c| wall(&i.f[3..], c)));
    let hi = (coordinate(i.x[1], i.low[1]) + offset) / R;
    for l in 0..LANES {
        let keep = if DIAGONAL && others.at + l == i.index { 0.0 } else { 1.0 };
        let across = |c: usize| difference(i.x[c], i.low[c], others.x[c][l], others.low[c][l]) / R;
        let (a0, a1) = (across(2), across(0));
        let hj = (coordinate(others.x[1][l], others.low[1][l]) + offset) / R;
        let rz = hi + hj;
        let inv = 1.0 / (a0 * a0 + a1 * a1 + rz * rz).sqrt();
        let (ex, ey, ez) = (a0 * inv, a1 * inv, rz * inv);
        let (h, hp) = (hj / rz, hi / rz);
        let (inv2, ez2) = (inv * inv, ez * ez);
        let (inv3, inv4) = (inv2 * inv, inv2 * inv2);
        let inv5 = inv4 * inv;
        // tt: f1 I + f2 êê + f3 ê n̂ᵀ + f4 n̂ êᵀ + f5 n̂n̂ᵀ (n̂ the normal), units 1/(8πηa).
        let t = keep * TT;
        let f1 = -t * (3.0 * (1.0 + 2.0 * h * (1.0 - h) * ez2) * inv + 2.0 * (1.0 - 3.0 * ez2) * inv3 - 2.0 * (1.0 - 5.0 * ez2) * inv5) / 3.0;
        let f2 = -t * (3.0 * (1.0 - 6.0 * h * (1.0 - h) * ez2) * inv - 6.0 * (1.0 - 5.0 * ez2) * inv3 + 10.0 * (1.0 - 7.0 * ez2) * inv5) / 3.0;
        let f3 = t * ez * (3.0 * h * (1.0 - 6.0 * (1.0 - h) * ez2) * inv - 6.0 * (1.0 - 5.0 * ez2) * inv3 + 10.0 * (2.0 - 7.0 * ez2) * inv5) * 2.0 / 3.0;
        let f4 = t * ez * (3.0 * h * inv - 10.0 * inv5) * 2.0 / 3.0;
        let f5 = -t * (3.0 * h * h * ez2 * inv + 3.0 * ez2 * inv3 + (2.0 - 15.0 * ez2) * inv5) * 4.0 / 3.0;
        // rt at (i, j): A; at (j, i), ê's lateral part reversed and h → h': B. Units 1/(8πηa²).
        let r = keep * TR;
        let rt = |h: Real| {
            let g1 = r * inv2;
            let g2 = r * (6.0 * h * ez2 * inv2 + (1.0 - 10.0 * ez2) * inv4) * 2.0;
            let g3 = -r * ez * (3.0 * h * inv2 - 5.0 * inv4) * 2.0;
            let g4 = -r * ez * (h * inv2 - inv4) * 2.0;
            (g1, g2, g3, g4)
        };
        let (g1, g2, g3, g4) = rt(h);
        let a = [
            [g3 * ex * ey, -(g1 * ez - g3 * ey * ey + g4), (g1 + g2 + g3 * ez) * ey],
            [g1 * ez - g3 * ex * ex + g4, -g3 * ex * ey, -(g1 + g2 + g3 * ez) * ex],
            [-g1 * ey, g1 * ex, 0.0],
        ];
        let (g1, g2, g3, g4) = rt(hp);
        let b = [
            [g3 * ex * ey, -(g1 * ez - g3 * ey * ey + g4), -(g1 + g2 + g3 * ez) * ey],
            [g1 * ez - g3 * ex * ex + g4, -g3 * ex * ey, (g1 + g2 + g3 * ez) * ex],
            [g1 * ey, -g1 * ex, 0.0],
        ];
        // rr, units 1/(8πηa³).
        let q = keep * RR * inv3;
        let (q1, q2, q3, q4) = (q * (1.0 - 6.0 * ez2) * 0.5, -q * 9.0 / 6.0, 3.0 * q * ez, 3.0 * q);
        let c = [
            [q1 + q2 * ex * ex + q4 * ey * ey, (q2 - q4) * ex * ey, q2 * ex * ez],
            [(q2 - q4) * ex * ey, q1 + q2 * ey * ey + q4 * ex * ex, q2 * ey * ez],
            [q2 * ez * ex + q3 * ex, q2 * ez * ey + q3 * ey, q1 + q2 * ez * ez + q3 * ez],
        ];
        let e = [ex, ey, ez];
        // a b + c rounded once, as in the unbounded pairs.
        let fma = |a: Real, b: Real, c: Real| a.mul_add(b, c);
        let times = |m: &[[Real; 3]; 3], v: &[Real; 3]| -> [Real; 3] { std::array::from_fn(|r| fma(m[r][0], v[0], fma(m[r][1], v[1], m[r][2] * v[2]))) };
        let times_t = |m: &[[Real; 3]; 3], v: &[Real; 3]| -> [Real; 3] { std::array::from_fn(|r| fma(m[0][r], v[0], fma(m[1][r], v[1], m[2][r] * v[2]))) };
        let tt = |v: &[Real; 3], (f3, f4): (Real, Real)| -> [Real; 3] {
            let ev = fma(e[0], v[0], fma(e[1], v[1], e[2] * v[2]));
            let mut u: [Real; 3] = std::array::from_fn(|a| fma(f1, v[a], fma(f2 * ev, e[a], f3 * v[2] * e[a])));
            u[2] = fma(f4, ev, fma(f5, v[2], u[2]));
            u
        };
        let (fj, tj): ([Real; 3], [Real; 3]) = (std::array::from_fn(|c| others.f[WALL[c]][l]), std::array::from_fn(|c| others.f[3 + WALL[c]][l]));
        // Bead i: U += tt F_j + Bᵀ T_j, Ω += A F_j + C T_j.
        let (u, bt, af, ct) = (tt(&fj, (f3, f4)), times_t(&b, &tj), times(&a, &fj), times(&c, &tj));
        for w in 0..3 {
            own[WALL[w]][l] += u[w] + bt[w];
            own[3 + WALL[w]][l] += af[w] + ct[w];
        }
        if !DIAGONAL {
            // Bead j: U += ttᵀ F_i + Aᵀ T_i, Ω += B F_i + Cᵀ T_i.
            let (u, at, bf, ct) = (tt(&fi, (f4, f3)), times_t(&a, &ti), times(&b, &fi), times_t(&c, &ti));
            for w in 0..3 {
                theirs[WALL[w]][l] += u[w] + at[w];
                theirs[3 + WALL[w]][l] += bf[w] + ct[w];
            }
        }
    }
}

/// Bead i against a lane's beads: i's side into `own`, theirs (off the diagonal tile) into `theirs`;
/// in the diagonal tile (`DIAGONAL`), where each pair is met twice, i's side only, and a lane that
/// is i itself adds nothing. A lane's beads all clear of i (s ≥ 2, nearly always) take the far-field
/// coefficients alone.
#[inline(always)]
fn pair_lanes<const DIAGONAL: bool>(i: &Bead, others: &Others, own: &mut Lanes, theirs: &mut Lanes) {
    let f = &others.f;
    let (mut e, mut inv, mut s, mut keep) = ([[0.0; LANES]; 3], [0.0; LANES], [0.0; LANES], [1.0; LANES]);
    for l in 0..LANES {
        let d = |c: usize| difference(i.x[c], i.low[c], others.x[c][l], others.low[c][l]);
        let (dx, dy, dz) = (d(0), d(1), d(2));
        let d2 = dx * dx + dy * dy + dz * dz;
        let me = DIAGONAL && others.at + l == i.index;
        let inv_d = 1.0 / if me { 1.0 } else { d2 }.sqrt();
        (e[0][l], e[1][l], e[2][l]) = (dx * inv_d, dy * inv_d, dz * inv_d);
        // s = r/a = 2r.
        (s[l], inv[l]) = (2.0 * d2 * inv_d, 0.5 * inv_d);
        if me {
            keep[l] = 0.0;
        }
    }
    let mut c = [[0.0; LANES]; 5];
    let mut put = |l: usize, (c1, c2, g, d1, d2): (Real, Real, Real, Real, Real)| {
        let k = if DIAGONAL { keep[l] } else { 1.0 };
        (c[0][l], c[1][l], c[2][l], c[3][l], c[4][l]) = (k * TT * c1, k * TT * c2, k * TR * g, k * RR * d1, k * RR * d2);
    };
    if s.iter().all(|s| *s >= 2.0) {
        (0..LANES).for_each(|l| put(l, rpy_far(inv[l])));
    } else {
        (0..LANES).for_each(|l| put(l, rpy_coefficients(s[l], inv[l])));
    }
    for l in 0..LANES {
        let (ex, ey, ez) = (e[0][l], e[1][l], e[2][l]);
        let (c1, c2, g, d1, d2c) = (c[0][l], c[1][l], c[2][l], c[3][l], c[4][l]);
        // a b + c, rounded once (the same on every processor: its instruction or libm's).
        let m = |a: Real, b: Real, c: Real| a.mul_add(b, c);
        let along = |x: Real, y: Real, z: Real| m(ex, x, m(ey, y, ez * z));
        // A bead's U += c1 F + c2 (ê·F) ê + h T × ê and Ω += h F × ê + d1 T + d2 (ê·T) ê under the
        // other's loads [F, T]: h = g for bead i; seen from j, ê is reversed and the rotlets change
        // sign, h = −g.
        let add = |v: &mut Lanes, [fx, fy, fz, tx, ty, tz]: [Real; 6], h: Real| {
            let (cf, dt) = (c2 * along(fx, fy, fz), d2c * along(tx, ty, tz));
            v[0][l] = m(c1, fx, m(cf, ex, m(h, m(ty, ez, -tz * ey), v[0][l])));
            v[1][l] = m(c1, fy, m(cf, ey, m(h, m(tz, ex, -tx * ez), v[1][l])));
            v[2][l] = m(c1, fz, m(cf, ez, m(h, m(tx, ey, -ty * ex), v[2][l])));
            v[3][l] = m(d1, tx, m(dt, ex, m(h, m(fy, ez, -fz * ey), v[3][l])));
            v[4][l] = m(d1, ty, m(dt, ey, m(h, m(fz, ex, -fx * ez), v[4][l])));
            v[5][l] = m(d1, tz, m(dt, ez, m(h, m(fx, ey, -fy * ex), v[5][l])));
        };
        add(own, std::array::from_fn(|c| f[c][l]), g);
        if !DIAGONAL {
            add(theirs, i.f, -g);
        }
    }
}
