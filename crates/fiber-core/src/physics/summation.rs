//! The grand mobility applied by direct summation, M x without M ([`apply`]), and the field of a
//! few loaded beads ([`field`]: the preconditioner's columns). Its hot loop, the unbounded RPY
//! mobility's, has the pair formulas of [`super::mobility::rpy`] (its coefficients,
//! [`rpy_coefficients`]) written out on coordinates held by component, eight pairs at a time so
//! that the compiler keeps them in vector registers (AVX-512 or AVX2 where the processor has it,
//! chosen at run time; the numbers are the same either way: no fused multiply–add, the same order,
//! eight lanes on each). Above the wall the Rotne–Prager–Blake correction is added the same way
//! ([`blake_lanes`]).
//!
//! Each pair is evaluated once and acts both ways (M_ji = M_ijᵀ: the rotlets change sign). The
//! beads are taken in tiles of [`BLOCK`]: tile (I, J > I) adds to I's rows at once and leaves its
//! part of J's in a buffer of its own, which J's rows add in the order of I after. Every sum runs
//! in an order fixed by the beads alone: the same numbers on any thread count.

use super::mobility::{self, rpy_coefficients, rpy_far};
use super::resistance::{ZETA_R, ZETA_T};
use crate::math::Vec3;
use crate::params::Hydrodynamics;

/// `fn NAME(ARGS) => BODY`: NAME runs the `#[inline(always)]` BODY compiled for AVX-512, for AVX2
/// or for neither, whichever the processor has (chosen at run time). The lanes' loops are written
/// for eight, so the numbers are the same on each. Each variant is a function of its own with the
/// feature enabled: a dispatcher taking the body as a closure compiled it without the vector
/// instructions (the product 1.3× slower).
macro_rules! on_the_processor_s_vectors {
    ($(#[$doc:meta])* fn $name:ident($($arg:ident: $ty:ty),* $(,)?) => $body:ident) => {
        $(#[$doc])*
        fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            {
                #[target_feature(enable = "avx512f")]
                fn avx512($($arg: $ty),*) {
                    $body($($arg),*)
                }
                #[target_feature(enable = "avx2")]
                fn avx2($($arg: $ty),*) {
                    $body($($arg),*)
                }
                if std::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the processor has AVX-512.
                    return unsafe { avx512($($arg),*) };
                }
                if std::is_x86_feature_detected!("avx2") {
                    // SAFETY: the processor has AVX2.
                    return unsafe { avx2($($arg),*) };
                }
            }
            $body($($arg),*)
        }
    };
}

/// M x without M (`hydrodynamics` = rpy or rpy-wall): bead i's velocity and spin in `out` (6N, as
/// the rows of [`mobility::grand`]) from every bead's force and torque in `x`, by direct summation
/// over the pairs, O(N²), each pair's blocks made where they are used, by the tiles below on
/// `components` (which hold the same positions, and for rpy-wall the wall they were set with).
/// The same numbers on any thread count.
pub fn apply(components: &mut Components, hydrodynamics: Hydrodynamics, x: &[f64], out: &mut [f64]) {
    components.set_loads(x);
    match hydrodynamics {
        Hydrodynamics::Rpy => components.apply(&Unbounded, out),
        Hydrodynamics::RpyWall => {
            let wall = components.wall.take().expect("the positions were set with the wall");
            // A bead crossing the wall's plane has its rows and columns damped: its loads here,
            // its rows in `Wall::finish`.
            for k in (0..components.n).filter(|&k| wall.load_scale(k) < 1.0) {
                components.load.iter_mut().for_each(|load| load[k] *= wall.load_scale(k));
            }
            components.apply(&wall, out);
            components.wall = Some(wall);
        }
        // The beads' own mobilities alone.
        Hydrodynamics::FreeDraining => {
            for (out, load) in out.chunks_exact_mut(6).zip(x.chunks_exact(6)) {
                out.copy_from_slice(&Unbounded.own(0, load.try_into().expect("six loads a bead")));
            }
        }
    }
}

/// The velocities and spins of beads `from`.. (6 each, into `out`; the rows below `from` left as
/// they were) under loads on a few `sources` beads alone (bead, F and T): M x for an x that vanishes
/// but at them, O(N) a source, by the tiles' pairs ([`apply`]'s, lane by lane) and the sources' own
/// blocks. The preconditioner's columns are such fields.
pub fn field(components: &Components, hydrodynamics: Hydrodynamics, sources: &[(usize, [f64; 6])], from: usize, out: &mut [f64]) {
    match hydrodynamics {
        Hydrodynamics::Rpy => field_of(&Unbounded, &components.position, components.n, sources, from, out),
        Hydrodynamics::RpyWall => {
            let wall = components.wall.as_ref().expect("the positions were set with the wall");
            field_of(wall, &wall.raised, components.n, sources, from, out)
        }
        Hydrodynamics::FreeDraining => {
            out[6 * from..6 * components.n].fill(0.0);
            for &(s, load) in sources.iter().filter(|(s, _)| *s >= from) {
                out[6 * s..6 * s + 6].copy_from_slice(&Unbounded.own(s, load));
            }
        }
    }
}

on_the_processor_s_vectors! {
    fn field_of(kernel: &impl Kernel, position: &[Vec<f64>; 3], n: usize, sources: &[(usize, [f64; 6])], from: usize, out: &mut [f64]) => field_portable
}

#[inline(always)]
fn field_portable(kernel: &impl Kernel, position: &[Vec<f64>; 3], n: usize, sources: &[(usize, [f64; 6])], from: usize, out: &mut [f64]) {
    out[6 * from..6 * n].fill(0.0);
    let zero: Lanes = [[0.0; LANES]; 6];
    for &(s, load) in sources {
        let f = load.map(|x| x * kernel.load_scale(s));
        let bead = Bead { index: s, x: std::array::from_fn(|c| position[c][s]), f };
        for at in (from / LANES * LANES..n).step_by(LANES) {
            let mut x: [[f64; LANES]; 3] = std::array::from_fn(|c| position[c][at..at + LANES].try_into().expect("a whole lane"));
            // The source's own lane far away (its value is its own blocks', below).
            if (at..at + LANES).contains(&s) {
                (0..3).for_each(|c| x[c][s - at] = 1e6 * (c + 1) as f64);
            }
            let (mut own, mut theirs) = (zero, zero);
            kernel.pairs::<false>(&bead, &Others { at, x, f: zero }, &mut own, &mut theirs);
            for p in (at..(at + LANES).min(n)).filter(|&p| p >= from && p != s) {
                (0..6).for_each(|c| out[6 * p + c] += theirs[c][p - at]);
            }
        }
        if s >= from {
            out[6 * s..6 * s + 6].iter_mut().zip(kernel.own(s, f)).for_each(|(o, x)| *o += x);
        }
    }
    for (p, row) in out[6 * from..6 * n].chunks_exact_mut(6).enumerate() {
        row.iter_mut().for_each(|x| *x = kernel.finish(from + p, *x));
    }
}

/// Lanes of the inner loop.
const LANES: usize = 8;
/// Beads per side of a tile (two lanes' worth).
const BLOCK: usize = 2 * LANES;
/// Numbers a tile keeps for the beads of one side: 6 per bead.
const SIDE: usize = 6 * BLOCK;
/// 1/(8πηa), 1/(8πηa²), 1/(8πηa³) in the paper's units (a = ½, 8πη = 8).
const TT: f64 = 1.0 / 4.0;
const TR: f64 = 1.0 / 2.0;
const RR: f64 = 1.0;

/// The lanes of the six components (U, Ω or F, T) of some beads.
type Lanes = [[f64; LANES]; 6];

/// Positions and loads by component, padded to whole tiles with far, unloaded beads, and the
/// tiles' buffers.
pub struct Components {
    n: usize,
    blocks: usize,
    /// x, y, z of every bead.
    position: [Vec<f64>; 3],
    /// F and T of every bead.
    load: [Vec<f64>; 6],
    /// Per tile side I, its rows' sums (6 × BLOCK, component-major) and then, per J, its part of
    /// J's rows.
    rows: Vec<f64>,
    parts: Vec<f64>,
    /// Above a wall, what its pairs read.
    wall: Option<Wall>,
}

/// The wall's pairs' data, per bead: centres raised clear of the plane and their damping
/// ([`mobility::raised`]; padded as the positions are), and each bead's own blocks undamped (the
/// wall's self mobility).
struct Wall {
    height: f64,
    raised: [Vec<f64>; 3],
    damping: Vec<f64>,
    own: Vec<mobility::Pair>,
}

impl Components {
    /// Storage for `n` beads.
    pub fn new(n: usize) -> Self {
        let blocks = n.div_ceil(BLOCK);
        let padded = blocks * BLOCK;
        // The padding beads sit far apart and carry nothing.
        let far = |c: usize| (0..padded).map(|k| 1e6 * (k * 3 + c + 1) as f64).collect();
        Components {
            n,
            blocks,
            position: [far(0), far(1), far(2)],
            load: std::array::from_fn(|_| vec![0.0; padded]),
            rows: vec![0.0; blocks * SIDE],
            parts: vec![0.0; blocks * blocks * SIDE],
            wall: None,
        }
    }

    /// Take the beads' positions, and the wall at y = −height/2 if `wall` = Some(height).
    pub fn set_positions(&mut self, position: &[Vec3], wall: Option<f64>) {
        for (k, p) in position.iter().enumerate() {
            for (c, x) in p.to_array().into_iter().enumerate() {
                self.position[c][k] = x;
            }
        }
        self.wall = wall.map(|height| {
            let padded = self.position[0].len();
            let mut data = self.wall.take().unwrap_or_else(|| Wall { height, raised: self.position.clone(), damping: vec![1.0; padded], own: Vec::new() });
            data.height = height;
            data.own.clear();
            for (k, r) in position.iter().enumerate() {
                let (raised, damping) = mobility::raised(*r, height);
                for (c, x) in raised.to_array().into_iter().enumerate() {
                    data.raised[c][k] = x;
                }
                data.damping[k] = damping;
                data.own.push(mobility::pair_raised(raised, raised, height, 1.0));
            }
            data
        });
    }

    /// Take the loads (F, T: 6 per bead).
    pub fn set_loads(&mut self, x: &[f64]) {
        for (k, load) in x.chunks_exact(6).enumerate() {
            for (c, value) in load.iter().enumerate() {
                self.load[c][k] = *value;
            }
        }
    }

    /// M x into `out` (6N) for the loads last set, the pairs by `kernel`.
    fn apply(&mut self, kernel: &impl Kernel, out: &mut [f64]) {
        let (n, blocks) = (self.n, self.blocks);
        let parallel = n >= PARALLEL_FROM && rayon::current_num_threads() > 1;
        let Components { position, load, rows, parts, .. } = self;
        let position = kernel.positions(position);
        let first = |(block, (rows, parts)): (usize, (&mut [f64], &mut [f64]))| tiles(kernel, position, load, block, rows, parts);
        if parallel {
            use rayon::prelude::*;
            rows.par_chunks_mut(SIDE).zip(parts.par_chunks_mut(blocks * SIDE)).enumerate().for_each(first);
        } else {
            rows.chunks_mut(SIDE).zip(parts.chunks_mut(blocks * SIDE)).enumerate().for_each(first);
        }
        let (rows, parts) = (&*rows, &*parts);
        let second = |(block, out): (usize, &mut [f64])| gather(kernel, rows, parts, load, blocks, block, out);
        if parallel {
            use rayon::prelude::*;
            out[..6 * n].par_chunks_mut(SIDE).enumerate().for_each(second);
        } else {
            out[..6 * n].chunks_mut(SIDE).enumerate().for_each(second);
        }
    }
}

on_the_processor_s_vectors! {
    /// Tile side I = `block`: its rows' sums over the beads of every tile J ≥ I into `rows`, and each
    /// J > I's part from I's beads into `parts` (J's SIDE numbers at J·SIDE; the tiles are owned by
    /// I, so each task writes only its own).
    fn tiles(kernel: &impl Kernel, position: &[Vec<f64>; 3], load: &[Vec<f64>; 6], block: usize, rows: &mut [f64], parts: &mut [f64]) => tiles_portable
}

#[inline(always)]
fn tiles_portable(kernel: &impl Kernel, position: &[Vec<f64>; 3], load: &[Vec<f64>; 6], block: usize, rows: &mut [f64], parts: &mut [f64]) {
    let blocks = position[0].len() / BLOCK;
    let lane = |v: &Vec<f64>, at: usize| -> [f64; LANES] { v[at..at + LANES].try_into().expect("a whole lane") };
    let mut own: [Lanes; BLOCK] = [[[0.0; LANES]; 6]; BLOCK];
    for other in block..blocks {
        // Within the diagonal tile each pair is met twice: there only i's side is taken.
        let both = other > block;
        for chunk in 0..BLOCK / LANES {
            let at = other * BLOCK + chunk * LANES;
            let others = Others { at, x: std::array::from_fn(|c| lane(&position[c], at)), f: std::array::from_fn(|c| lane(&load[c], at)) };
            let mut theirs: Lanes = [[0.0; LANES]; 6];
            for (k, own) in own.iter_mut().enumerate() {
                let i = block * BLOCK + k;
                let bead = Bead { index: i, x: std::array::from_fn(|c| position[c][i]), f: std::array::from_fn(|c| load[c][i]) };
                if both {
                    kernel.pairs::<false>(&bead, &others, own, &mut theirs);
                } else {
                    kernel.pairs::<true>(&bead, &others, own, &mut theirs);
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

/// How a tile's pairs are made: bead i against the lanes' beads, i's side into `own`, theirs (off
/// the diagonal tile) into `theirs`; in the diagonal tile (`DIAGONAL`), where each pair is met
/// twice, i's side only, and a lane that is i itself adds nothing ([`Kernel::own`] adds it).
trait Kernel: Sync {
    /// The positions the pairs are made at, given the beads' own.
    fn positions<'a>(&'a self, beads: &'a [Vec<f64>; 3]) -> &'a [Vec<f64>; 3] {
        beads
    }
    fn pairs<const DIAGONAL: bool>(&self, i: &Bead, others: &Others, own: &mut Lanes, theirs: &mut Lanes);
    /// Bead j's velocity and spin under its own loads `load` (6).
    fn own(&self, j: usize, load: [f64; 6]) -> [f64; 6];
    /// The factor bead j's loads are taken at (its rows' [`Kernel::finish`] the other half).
    fn load_scale(&self, _j: usize) -> f64 {
        1.0
    }
    /// Bead j's velocity or spin component from its sum.
    fn finish(&self, _j: usize, sum: f64) -> f64 {
        sum
    }
}

/// The unbounded RPY mobility, its pairs vectorised ([`pair_lanes`]), the beads' own mobility
/// the isolated bead's.
struct Unbounded;

impl Kernel for Unbounded {
    #[inline(always)]
    fn pairs<const DIAGONAL: bool>(&self, i: &Bead, others: &Others, own: &mut Lanes, theirs: &mut Lanes) {
        pair_lanes::<DIAGONAL>(i, others, own, theirs)
    }

    fn own(&self, _: usize, load: [f64; 6]) -> [f64; 6] {
        std::array::from_fn(|c| load[c] / if c < 3 { ZETA_T } else { ZETA_R })
    }
}

/// Above the wall: the unbounded RPY pairs at the raised centres ([`pair_lanes`]) and the
/// wall's correction ([`blake_lanes`]), each pair once for both beads; the beads' own blocks
/// from [`mobility::pair_raised`]; damping by the loads and [`Kernel::finish`].
impl Kernel for Wall {
    fn positions<'a>(&'a self, _: &'a [Vec<f64>; 3]) -> &'a [Vec<f64>; 3] {
        &self.raised
    }

    #[inline(always)]
    fn pairs<const DIAGONAL: bool>(&self, i: &Bead, others: &Others, own: &mut Lanes, theirs: &mut Lanes) {
        pair_lanes::<DIAGONAL>(i, others, own, theirs);
        blake_lanes::<DIAGONAL>(0.5 * self.height, i, others, own, theirs);
    }

    fn own(&self, j: usize, load: [f64; 6]) -> [f64; 6] {
        let vec3 = |v: &[f64]| Vec3::new(v[0], v[1], v[2]);
        let (u, w) = self.own[j].applied(vec3(&load[..3]), vec3(&load[3..]));
        let (u, w) = (u.to_array(), w.to_array());
        [u[0], u[1], u[2], w[0], w[1], w[2]]
    }

    fn load_scale(&self, j: usize) -> f64 {
        self.damping[j]
    }

    fn finish(&self, j: usize, sum: f64) -> f64 {
        self.damping[j] * sum
    }
}

/// A lab vector's components in the wall's frame of [`mobility`]'s Blake blocks (0: lab z, 1: lab
/// x, 2: the normal, lab y), and back.
const WALL: [usize; 3] = [2, 0, 1];

/// The Rotne–Prager–Blake correction of bead i against a lane's beads, both ways: the formulas of
/// `mobility::blake_tt`, `blake_rt` and `blake_rr` written out lane by lane (M_ij's tt, rt from
/// them at (i, j), tr from rt at (j, i) transposed, rr; M_ji = M_ijᵀ), in the wall's frame and in
/// radii, the wall at y = −`offset`. In the diagonal tile the lane that is i adds nothing.
#[inline(always)]
fn blake_lanes<const DIAGONAL: bool>(offset: f64, i: &Bead, others: &Others, own: &mut Lanes, theirs: &mut Lanes) {
    const R: f64 = 0.5;
    let wall = |v: &[f64], c: usize| v[WALL[c]];
    let (fi, ti) = (std::array::from_fn::<f64, 3, _>(|c| wall(&i.f[..3], c)), std::array::from_fn::<f64, 3, _>(|c| wall(&i.f[3..], c)));
    let hi = (i.x[1] + offset) / R;
    for l in 0..LANES {
        let keep = if DIAGONAL && others.at + l == i.index { 0.0 } else { 1.0 };
        let (a0, a1) = ((i.x[2] - others.x[2][l]) / R, (i.x[0] - others.x[0][l]) / R);
        let hj = (others.x[1][l] + offset) / R;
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
        let rt = |h: f64| {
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
        let times = |m: &[[f64; 3]; 3], v: &[f64; 3]| -> [f64; 3] { std::array::from_fn(|r| m[r][0] * v[0] + m[r][1] * v[1] + m[r][2] * v[2]) };
        let times_t = |m: &[[f64; 3]; 3], v: &[f64; 3]| -> [f64; 3] { std::array::from_fn(|r| m[0][r] * v[0] + m[1][r] * v[1] + m[2][r] * v[2]) };
        let tt = |v: &[f64; 3], (f3, f4): (f64, f64)| -> [f64; 3] {
            let ev = e[0] * v[0] + e[1] * v[1] + e[2] * v[2];
            let mut u: [f64; 3] = std::array::from_fn(|a| f1 * v[a] + f2 * e[a] * ev + f3 * e[a] * v[2]);
            u[2] += f4 * ev + f5 * v[2];
            u
        };
        let (fj, tj): ([f64; 3], [f64; 3]) = (std::array::from_fn(|c| others.f[WALL[c]][l]), std::array::from_fn(|c| others.f[3 + WALL[c]][l]));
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

/// One bead: its index, position and loads (F, T).
struct Bead {
    index: usize,
    x: [f64; 3],
    f: [f64; 6],
}

/// A lane's beads from index `at`, by component.
struct Others {
    at: usize,
    x: [[f64; LANES]; 3],
    f: Lanes,
}

/// Bead i against a lane's beads: i's side into `own`, theirs (off the diagonal tile) into `theirs`;
/// in the diagonal tile (`DIAGONAL`), where each pair is met twice, i's side only, and a lane that
/// is i itself adds nothing. A lane's beads all clear of i (s ≥ 2, nearly always) take the far-field
/// coefficients alone.
#[inline(always)]
fn pair_lanes<const DIAGONAL: bool>(i: &Bead, others: &Others, own: &mut Lanes, theirs: &mut Lanes) {
    let (xi, x, f) = (i.x, &others.x, &others.f);
    let (mut e, mut inv, mut s, mut keep) = ([[0.0; LANES]; 3], [0.0; LANES], [0.0; LANES], [1.0; LANES]);
    for l in 0..LANES {
        let (dx, dy, dz) = (xi[0] - x[0][l], xi[1] - x[1][l], xi[2] - x[2][l]);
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
    let mut put = |l: usize, (c1, c2, g, d1, d2): (f64, f64, f64, f64, f64)| {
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
        let (fx, fy, fz, tx, ty, tz) = (f[0][l], f[1][l], f[2][l], f[3][l], f[4][l], f[5][l]);
        let (ef, et) = (ex * fx + ey * fy + ez * fz, ex * tx + ey * ty + ez * tz);
        // U_i += c1 F + c2 (ê·F) ê + g T × ê;  Ω_i += g F × ê + d1 T + d2 (ê·T) ê.
        own[0][l] += c1 * fx + c2 * ef * ex + g * (ty * ez - tz * ey);
        own[1][l] += c1 * fy + c2 * ef * ey + g * (tz * ex - tx * ez);
        own[2][l] += c1 * fz + c2 * ef * ez + g * (tx * ey - ty * ex);
        own[3][l] += g * (fy * ez - fz * ey) + d1 * tx + d2c * et * ex;
        own[4][l] += g * (fz * ex - fx * ez) + d1 * ty + d2c * et * ey;
        own[5][l] += g * (fx * ey - fy * ex) + d1 * tz + d2c * et * ez;
        if !DIAGONAL {
            // Seen from j, ê is reversed: the rotlets change sign.
            let [gx, gy, gz, sx, sy, sz] = i.f;
            let (eg, es) = (ex * gx + ey * gy + ez * gz, ex * sx + ey * sy + ez * sz);
            theirs[0][l] += c1 * gx + c2 * eg * ex - g * (sy * ez - sz * ey);
            theirs[1][l] += c1 * gy + c2 * eg * ey - g * (sz * ex - sx * ez);
            theirs[2][l] += c1 * gz + c2 * eg * ez - g * (sx * ey - sy * ex);
            theirs[3][l] += -g * (gy * ez - gz * ey) + d1 * sx + d2c * es * ex;
            theirs[4][l] += -g * (gz * ex - gx * ez) + d1 * sy + d2c * es * ey;
            theirs[5][l] += -g * (gx * ey - gy * ex) + d1 * sz + d2c * es * ez;
        }
    }
}

/// Tile side J = `block`'s beads into `out` (6 each): their own mobility's term, their rows' sums
/// and the parts of every I < J, in the order of I.
fn gather(kernel: &impl Kernel, rows: &[f64], parts: &[f64], load: &[Vec<f64>; 6], blocks: usize, block: usize, out: &mut [f64]) {
    for (k, out) in out.chunks_exact_mut(6).enumerate() {
        let j = block * BLOCK + k;
        let own = kernel.own(j, std::array::from_fn(|c| load[c][j]));
        for (c, o) in out.iter_mut().enumerate() {
            let mut sum = own[c] + rows[block * SIDE + c * BLOCK + k];
            for other in 0..block {
                sum += parts[(other * blocks + block) * SIDE + c * BLOCK + k];
            }
            *o = kernel.finish(j, sum);
        }
    }
}

/// Below this many beads the product stays on the calling thread: it is a few µs. Above it the
/// tiles run on the spare threads of the rayon pool it runs in (a sweep's jobs leave none;
/// `fibersweep one` and a sweep's tail do).
const PARALLEL_FROM: usize = 48;
