//! The grand mobility applied by direct summation, M x without M ([`apply`]). Its hot loop, the
//! unbounded RPY mobility's, has the pair formulas of [`super::mobility::rpy`] (its coefficients,
//! [`rpy_coefficients`]) written out on coordinates held by component, four pairs at a time so that the compiler keeps them in one vector register
//! (AVX2 where the processor has it, chosen at run time; the numbers are the same either way: no
//! fused multiply–add, the same order).
//!
//! Each pair is evaluated once and acts both ways (M_ji = M_ijᵀ: the rotlets change sign). The
//! beads are taken in tiles of [`BLOCK`]: tile (I, J > I) adds to I's rows at once and leaves its
//! part of J's in a buffer of its own, which J's rows add in the order of I after. Every sum runs
//! in an order fixed by the beads alone: the same numbers on any thread count.

use super::mobility::{self, rpy_coefficients, rpy_far};
use super::resistance::{ZETA_R, ZETA_T};
use crate::math::Vec3;
use crate::params::Hydrodynamics;

/// M x without M (`hydrodynamics` = rpy or rpy-wall, the wall at y = −`height`/2): bead i's
/// velocity and spin in `out` (6N, as the rows of [`mobility::grand`]) from every bead's force and
/// torque in `x`, by direct summation over the pairs, O(N²), each pair's blocks made where they are
/// used: unbounded by the tiles below on `components` (which hold the same positions), above the
/// wall bead by bead with [`mobility::pair`]. The same numbers on any thread count.
pub fn apply(position: &[Vec3], components: &mut Components, hydrodynamics: Hydrodynamics, height: f64, x: &[f64], out: &mut [f64]) {
    match hydrodynamics {
        Hydrodynamics::Rpy => {
            components.set_loads(x);
            components.apply(out);
        }
        Hydrodynamics::RpyWall => {
            apply_pairs(position, x, out, |i, j, force, torque| mobility::pair(position[i], position[j], Some(height)).applied(force, torque))
        }
        Hydrodynamics::FreeDraining => {
            apply_pairs(position, x, out, |i, j, force, torque| if i == j { mobility::isolated().applied(force, torque) } else { (Vec3::ZERO, Vec3::ZERO) })
        }
    }
}

/// [`apply`] with `applied(i, j, F_j, T_j)` bead i's velocity and spin under bead j's loads, bead
/// i's rows summed over j in order.
#[inline]
fn apply_pairs(position: &[Vec3], x: &[f64], out: &mut [f64], applied: impl Fn(usize, usize, Vec3, Vec3) -> (Vec3, Vec3) + Sync) {
    let vec3_at = |at: usize| Vec3::new(x[at], x[at + 1], x[at + 2]);
    rows(position.len(), out, |i, out| {
        let (mut u, mut w) = (Vec3::ZERO, Vec3::ZERO);
        for j in 0..position.len() {
            let (du, dw) = applied(i, j, vec3_at(6 * j), vec3_at(6 * j + 3));
            u += du;
            w += dw;
        }
        out[..3].copy_from_slice(&u.to_array());
        out[3..].copy_from_slice(&w.to_array());
    });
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

/// Four lanes of the six components (U, Ω or F, T) of some beads.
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
        }
    }

    /// Take the positions (3 per bead).
    pub fn set_positions(&mut self, position: impl Iterator<Item = [f64; 3]>) {
        for (k, p) in position.enumerate() {
            for (c, x) in p.into_iter().enumerate() {
                self.position[c][k] = x;
            }
        }
    }

    /// Take the loads (F, T: 6 per bead).
    pub fn set_loads(&mut self, x: &[f64]) {
        for (k, load) in x.chunks_exact(6).enumerate() {
            for (c, value) in load.iter().enumerate() {
                self.load[c][k] = *value;
            }
        }
    }

    /// M x into `out` (6N) for the loads last set.
    pub fn apply(&mut self, out: &mut [f64]) {
        let (n, blocks) = (self.n, self.blocks);
        let parallel = n >= PARALLEL_FROM && rayon::current_num_threads() > 1;
        let Components { position, load, rows, parts, .. } = self;
        let first = |(block, (rows, parts)): (usize, (&mut [f64], &mut [f64]))| tiles(position, load, block, rows, parts);
        if parallel {
            use rayon::prelude::*;
            rows.par_chunks_mut(SIDE).zip(parts.par_chunks_mut(blocks * SIDE)).enumerate().for_each(first);
        } else {
            rows.chunks_mut(SIDE).zip(parts.chunks_mut(blocks * SIDE)).enumerate().for_each(first);
        }
        let (rows, parts) = (&*rows, &*parts);
        let second = |(block, out): (usize, &mut [f64])| gather(rows, parts, load, blocks, block, out);
        if parallel {
            use rayon::prelude::*;
            out[..6 * n].par_chunks_mut(SIDE).enumerate().for_each(second);
        } else {
            out[..6 * n].chunks_mut(SIDE).enumerate().for_each(second);
        }
    }
}

/// Tile side I = `block`: its rows' sums over the beads of every tile J ≥ I into `rows`, and each
/// J > I's part from I's beads into `parts` (J's SIDE numbers at J·SIDE; the tiles are owned by
/// I, so each task writes only its own).
fn tiles(position: &[Vec<f64>; 3], load: &[Vec<f64>; 6], block: usize, rows: &mut [f64], parts: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx512f") {
        // SAFETY: the processor has AVX-512.
        return unsafe { tiles_avx512(position, load, block, rows, parts) };
    }
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has AVX2.
        return unsafe { tiles_avx2(position, load, block, rows, parts) };
    }
    tiles_portable(position, load, block, rows, parts)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
fn tiles_avx512(position: &[Vec<f64>; 3], load: &[Vec<f64>; 6], block: usize, rows: &mut [f64], parts: &mut [f64]) {
    tiles_portable(position, load, block, rows, parts)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn tiles_avx2(position: &[Vec<f64>; 3], load: &[Vec<f64>; 6], block: usize, rows: &mut [f64], parts: &mut [f64]) {
    tiles_portable(position, load, block, rows, parts)
}

#[inline(always)]
fn tiles_portable(position: &[Vec<f64>; 3], load: &[Vec<f64>; 6], block: usize, rows: &mut [f64], parts: &mut [f64]) {
    let blocks = position[0].len() / BLOCK;
    let lane = |v: &Vec<f64>, at: usize| -> [f64; LANES] { v[at..at + LANES].try_into().expect("a whole lane") };
    let mut own: [Lanes; BLOCK] = [[[0.0; LANES]; 6]; BLOCK];
    for other in block..blocks {
        // Within the diagonal tile each pair is met twice: there only i's side is taken.
        let both = other > block;
        for chunk in 0..BLOCK / LANES {
            let at = other * BLOCK + chunk * LANES;
            let four = Four { at, x: std::array::from_fn(|c| lane(&position[c], at)), f: std::array::from_fn(|c| lane(&load[c], at)) };
            let mut theirs: Lanes = [[0.0; LANES]; 6];
            for (k, own) in own.iter_mut().enumerate() {
                let i = block * BLOCK + k;
                let bead = Bead { index: i, x: std::array::from_fn(|c| position[c][i]), f: std::array::from_fn(|c| load[c][i]) };
                if both {
                    pair_lanes::<false>(&bead, &four, own, &mut theirs);
                } else {
                    pair_lanes::<true>(&bead, &four, own, &mut theirs);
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

/// One bead: its index, position and loads (F, T).
struct Bead {
    index: usize,
    x: [f64; 3],
    f: [f64; 6],
}

/// Four beads from index `at`, by component.
struct Four {
    at: usize,
    x: [[f64; LANES]; 3],
    f: Lanes,
}

/// Bead i against four beads: i's side into `own`, theirs (off the diagonal tile) into `theirs`;
/// in the diagonal tile (`DIAGONAL`), where each pair is met twice, i's side only, and a lane that
/// is i itself adds nothing. Four beads all clear of i (s ≥ 2, nearly always) take the far-field
/// coefficients alone.
#[inline(always)]
fn pair_lanes<const DIAGONAL: bool>(i: &Bead, four: &Four, own: &mut Lanes, theirs: &mut Lanes) {
    let (xi, x, f) = (i.x, &four.x, &four.f);
    let (mut e, mut inv, mut s, mut keep) = ([[0.0; LANES]; 3], [0.0; LANES], [0.0; LANES], [1.0; LANES]);
    for l in 0..LANES {
        let (dx, dy, dz) = (xi[0] - x[0][l], xi[1] - x[1][l], xi[2] - x[2][l]);
        let d2 = dx * dx + dy * dy + dz * dz;
        let me = DIAGONAL && four.at + l == i.index;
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
fn gather(rows: &[f64], parts: &[f64], load: &[Vec<f64>; 6], blocks: usize, block: usize, out: &mut [f64]) {
    for (k, out) in out.chunks_exact_mut(6).enumerate() {
        let j = block * BLOCK + k;
        for (c, o) in out.iter_mut().enumerate() {
            let own = load[c][j] / if c < 3 { ZETA_T } else { ZETA_R };
            let mut sum = own + rows[block * SIDE + c * BLOCK + k];
            for other in 0..block {
                sum += parts[(other * blocks + block) * SIDE + c * BLOCK + k];
            }
            *o = sum;
        }
    }
}

/// Beads per task of [`rows`]: fixed, so every bead's sums run in the same order on any number
/// of threads (its rows are one task's).
const ROWS_PER_TASK: usize = 8;
/// Below this many beads [`rows`] stays on the calling thread: the product is a few µs.
const PARALLEL_FROM: usize = 48;

/// `row(i, out_i)` for every bead i of `n`, `out` 6 per bead: on the spare threads of the rayon
/// pool this runs in (a sweep's jobs leave none; `fibersweep one` and a sweep's tail do).
pub fn rows(n: usize, out: &mut [f64], row: impl Fn(usize, &mut [f64]) + Sync) {
    let task = |(t, chunk): (usize, &mut [f64])| {
        for (k, out) in chunk.chunks_exact_mut(6).enumerate() {
            row(t * ROWS_PER_TASK + k, out);
        }
    };
    let out = &mut out[..6 * n];
    if n < PARALLEL_FROM || rayon::current_num_threads() == 1 {
        out.chunks_mut(6 * ROWS_PER_TASK).enumerate().for_each(task);
    } else {
        use rayon::prelude::*;
        out.par_chunks_mut(6 * ROWS_PER_TASK).enumerate().for_each(task);
    }
}
