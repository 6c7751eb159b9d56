//! Bead–bead hydrodynamic interactions (`hydrodynamics` = rpy, rpy-wall): the grand mobility M,
//! which gives every bead's velocity and spin relative to the ambient flow from every bead's force
//! F_j and torque T_j (the force–torque level; stresslets are a later level):
//!
//!   U_i − U^∞(r_i) = Σ_j M^tt_ij F_j + M^tr_ij T_j,   Ω_i − Ω^∞(r_i) = Σ_j M^rt_ij F_j + M^rr_ij T_j.
//!
//! Formulas and sources in `../shared/hydrodynamics.md`; transcribed from the papers and checked
//! against the kernels of stochasticHydroTools/RigidMultiblobsWall (`mobility/mobility_numba.py`).
//!
//! - Unbounded: Rotne–Prager–Yamakawa, with Wajnryb et al. (2013)'s forms for overlapping beads
//!   (r < 2a), which keep every block continuous at r = 2a and M positive definite for every
//!   configuration. The self blocks are the isolated bead's 1/ζt and 1/ζr: free-draining is M's
//!   block diagonal alone.
//! - Above the no-slip wall: the Rotne–Prager–Blake correction (Swan & Brady 2007; rotation: Balboa
//!   Usabiaga, Delmotte & Donev 2017). The correction of pair (i, j) is a function of R = r_i − r̄_j,
//!   r̄_j the image of bead j in the wall, and of j's height; the same formula at i = j is the self
//!   correction (tested against its closed form). A bead whose centre is nearer the wall than a
//!   (its sphere crossing the plane) is treated as in that code: its height raised to a and its rows
//!   and columns scaled by h/a, which keeps M positive definite down to h → 0.
//!
//! Units are the paper's (a = σ/2, ζt = 6πηa = 3, ζr = 8πηa³ = 1, so 8πη = 8); the kernels work in
//! lengths of a, as the printed formulas do, and scale by 1/(8πη aᵏ) at the end.

use crate::math::{Real, Vec3};
use crate::params::Hydrodynamics;
use crate::physics::resistance::{ZETA_R, ZETA_T};

/// A 3×3 block, by rows.
pub type Block = [[f64; 3]; 3];

/// Bead radius a, σ.
const RADIUS: f64 = 0.5;
/// 8πη in the paper's units (6πηa = ζt).
const EIGHT_PI_ETA: f64 = 8.0 * ZETA_T / (6.0 * RADIUS);

/// How bead i moves when bead j is loaded: the four blocks of M_ij.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    /// Velocity of i per force on j.
    pub tt: Block,
    /// Velocity of i per torque on j.
    pub tr: Block,
    /// Spin of i per force on j.
    pub rt: Block,
    /// Spin of i per torque on j.
    pub rr: Block,
}

impl Pair {
    /// M_ji = M_ijᵀ as its four blocks.
    pub fn transposed(&self) -> Pair {
        Pair { tt: transpose(&self.tt), tr: transpose(&self.rt), rt: transpose(&self.tr), rr: transpose(&self.rr) }
    }

    /// Every block times `damping`, the product of two [`raised`] beads' factors (as it is
    /// without a bead through the wall's plane, where it is 1).
    pub(crate) fn damped(mut self, damping: f64) -> Pair {
        if damping < 1.0 {
            for block in [&mut self.tt, &mut self.tr, &mut self.rt, &mut self.rr] {
                block.iter_mut().flatten().for_each(|x| *x *= damping);
            }
        }
        self
    }
}

fn transpose(m: &Block) -> Block {
    let mut t = [[0.0; 3]; 3];
    for (r, row) in m.iter().enumerate() {
        for (s, x) in row.iter().enumerate() {
            t[s][r] = *x;
        }
    }
    t
}

/// c1 I + c2 e eᵀ.
fn isotropic_plus_dyad(c1: f64, c2: f64, e: [f64; 3]) -> Block {
    let mut m = [[0.0; 3]; 3];
    for (r, row) in m.iter_mut().enumerate() {
        for (s, x) in row.iter_mut().enumerate() {
            *x = c2 * e[r] * e[s] + if r == s { c1 } else { 0.0 };
        }
    }
    m
}

/// The unbounded RPY blocks of beads i and j, `r` = r_i − r_j in σ (r = 0: the self blocks).
pub fn rpy(r: Vec3) -> Pair {
    let distance = r.norm();
    let s = distance / RADIUS; // distance in radii
    let e = if s > 0.0 { (1.0 / distance * r).to_array() } else { [0.0; 3] };
    let (c1, c2, f, d1, d2) = rpy_coefficients(s, 1.0 / s);
    let (tt_unit, tr_unit, rr_unit) = units();
    // T × ê = −[ê]× T.
    let rotlet = Vec3::new(e[0], e[1], e[2]).cross_matrix().map(|row| row.map(|x| -f * tr_unit * x));
    Pair { tt: isotropic_plus_dyad(c1 * tt_unit, c2 * tt_unit, e), tr: rotlet, rt: rotlet, rr: isotropic_plus_dyad(d1 * rr_unit, d2 * rr_unit, e) }
}

/// The unbounded pair's coefficients at `s` radii apart (`inv` = 1/s), in units of 1/(8πηa),
/// 1/(8πηa²), 1/(8πηa³): tt = c1 I + c2 êê, rr = d1 I + d2 êê, and the rotlet U_i = f T_j × ê,
/// Ω_i = f F_j × ê. Chosen without a branch, so that [`super::summation`]'s lanes stay together;
/// in f64 here and there, in f32 in its single-precision products.
#[inline(always)]
pub(super) fn rpy_coefficients<R: Real>(s: R, inv: R) -> (R, R, R, R, R) {
    let far = rpy_far(inv);
    let (s3, c) = (s * s * s, R::of);
    let near = (
        c(4.0 / 3.0) * (c(1.0) - c(9.0) * s / c(32.0)),
        c(4.0 / 3.0) * (c(3.0) * s / c(32.0)),
        c(0.5) * s * (c(1.0) - c(3.0) * s / c(8.0)),
        c(1.0) - c(27.0) * s / c(32.0) + c(5.0) * s3 / c(64.0),
        c(9.0) * s / c(32.0) - c(3.0) * s3 / c(64.0),
    );
    let pick = |a: R, b: R| if s >= c(2.0) { a } else { b };
    (pick(far.0, near.0), pick(far.1, near.1), pick(far.2, near.2), pick(far.3, near.3), pick(far.4, near.4))
}

/// [`rpy_coefficients`] of beads that do not overlap (s ≥ 2), from `inv` = 1/s alone.
#[inline(always)]
pub(super) fn rpy_far<R: Real>(inv: R) -> (R, R, R, R, R) {
    let (inv2, inv3, c) = (inv * inv, inv * inv * inv, R::of);
    (inv + c(2.0 / 3.0) * inv3, inv - c(2.0) * inv3, inv2, c(-0.5) * inv3, c(1.5) * inv3)
}

/// 1/(8πηa), 1/(8πηa²), 1/(8πηa³).
fn units() -> (f64, f64, f64) {
    (1.0 / (EIGHT_PI_ETA * RADIUS), 1.0 / (EIGHT_PI_ETA * RADIUS * RADIUS), 1.0 / (EIGHT_PI_ETA * RADIUS * RADIUS * RADIUS))
}

/// The free-draining limit: an isolated bead's mobilities 1/ζt, 1/ζr (what [`rpy`] gives at r = 0).
pub fn isolated() -> Pair {
    let zero = [[0.0; 3]; 3];
    Pair { tt: isotropic_plus_dyad(1.0 / ZETA_T, 0.0, [0.0; 3]), tr: zero, rt: zero, rr: isotropic_plus_dyad(1.0 / ZETA_R, 0.0, [0.0; 3]) }
}

/// A position or vector in the wall's frame, in radii: Swan & Brady's (x, y, z) with z the
/// normal, here (z, x, y) (a cyclic relabelling, so the cross products keep their signs);
/// positions measured from the wall at y = −H/2.
fn to_wall_frame(v: Vec3, wall_offset: f64) -> [f64; 3] {
    [v.z / RADIUS, v.x / RADIUS, (v.y + wall_offset) / RADIUS]
}

/// A block of the wall's frame in the lab frame (lab x, y, z are the wall frame's 1, 2, 0).
fn from_wall_frame(m: &Block) -> Block {
    const LAB: [usize; 3] = [1, 2, 0];
    let mut out = [[0.0; 3]; 3];
    for (r, row) in out.iter_mut().enumerate() {
        for (s, x) in row.iter_mut().enumerate() {
            *x = m[LAB[r]][LAB[s]];
        }
    }
    out
}

/// The wall's correction to the translation of i per force on j, in the wall frame, units of
/// 1/(8πηa); `ri`, `rj` in radii above the wall.
fn blake_tt(ri: [f64; 3], rj: [f64; 3]) -> Block {
    let rz = ri[2] + rj[2];
    let (e, inv) = unit_and_inverse([ri[0] - rj[0], ri[1] - rj[1], rz]);
    let h = rj[2] / rz;
    let (ez2, inv3) = (e[2] * e[2], inv * inv * inv);
    let inv5 = inv3 * inv * inv;
    let f1 = -(3.0 * (1.0 + 2.0 * h * (1.0 - h) * ez2) * inv + 2.0 * (1.0 - 3.0 * ez2) * inv3 - 2.0 * (1.0 - 5.0 * ez2) * inv5) / 3.0;
    let f2 = -(3.0 * (1.0 - 6.0 * h * (1.0 - h) * ez2) * inv - 6.0 * (1.0 - 5.0 * ez2) * inv3 + 10.0 * (1.0 - 7.0 * ez2) * inv5) / 3.0;
    let f3 = e[2] * (3.0 * h * (1.0 - 6.0 * (1.0 - h) * ez2) * inv - 6.0 * (1.0 - 5.0 * ez2) * inv3 + 10.0 * (2.0 - 7.0 * ez2) * inv5) * 2.0 / 3.0;
    let f4 = e[2] * (3.0 * h * inv - 10.0 * inv5) * 2.0 / 3.0;
    let f5 = -(3.0 * h * h * ez2 * inv + 3.0 * ez2 * inv3 + (2.0 - 15.0 * ez2) * inv5) * 4.0 / 3.0;
    let mut m = isotropic_plus_dyad(f1, f2, e);
    for a in 0..3 {
        m[a][2] += f3 * e[a];
        m[2][a] += f4 * e[a];
    }
    m[2][2] += f5;
    m
}

/// The wall's correction to the spin of i per force on j, wall frame, units of 1/(8πηa²).
fn blake_rt(ri: [f64; 3], rj: [f64; 3]) -> Block {
    let rz = ri[2] + rj[2];
    let (e, inv) = unit_and_inverse([ri[0] - rj[0], ri[1] - rj[1], rz]);
    let h = rj[2] / rz;
    let (ex, ey, ez) = (e[0], e[1], e[2]);
    let (inv2, ez2) = (inv * inv, ez * ez);
    let inv4 = inv2 * inv2;
    let f1 = inv2;
    let f2 = (6.0 * h * ez2 * inv2 + (1.0 - 10.0 * ez2) * inv4) * 2.0;
    let f3 = -ez * (3.0 * h * inv2 - 5.0 * inv4) * 2.0;
    let f4 = -ez * (h * inv2 - inv4) * 2.0;
    [
        [f3 * ex * ey, -(f1 * ez - f3 * ey * ey + f4), f1 * ey + f2 * ey + f3 * ey * ez],
        [f1 * ez - f3 * ex * ex + f4, -f3 * ex * ey, -(f1 * ex + f2 * ex + f3 * ex * ez)],
        [-f1 * ey, f1 * ex, 0.0],
    ]
}

/// The wall's correction to the spin of i per torque on j, wall frame, units of 1/(8πηa³).
fn blake_rr(ri: [f64; 3], rj: [f64; 3]) -> Block {
    let (e, inv) = unit_and_inverse([ri[0] - rj[0], ri[1] - rj[1], ri[2] + rj[2]]);
    let (ex, ey, ez) = (e[0], e[1], e[2]);
    let inv3 = inv * inv * inv;
    let f1 = (1.0 - 6.0 * ez * ez) * inv3 * 0.5;
    let f2 = -9.0 * inv3 / 6.0;
    let f3 = 3.0 * inv3 * ez;
    let f4 = 3.0 * inv3;
    [
        [f1 + f2 * ex * ex + f4 * ey * ey, (f2 - f4) * ex * ey, f2 * ex * ez],
        [(f2 - f4) * ex * ey, f1 + f2 * ey * ey + f4 * ex * ex, f2 * ey * ez],
        [f2 * ez * ex + f3 * ex, f2 * ez * ey + f3 * ey, f1 + f2 * ez * ez + f3 * ez],
    ]
}

fn unit_and_inverse(r: [f64; 3]) -> ([f64; 3], f64) {
    let inv = 1.0 / (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
    (r.map(|x| x * inv), inv)
}

fn add_scaled(m: &mut Block, c: &Block, scale: f64) {
    for (row, crow) in m.iter_mut().zip(c) {
        for (x, y) in row.iter_mut().zip(crow) {
            *x += scale * y;
        }
    }
}

/// M_ij of beads at `ri` and `rj` (σ, lab frame); `wall` = Some(H) puts the no-slip wall at
/// y = −H/2, None leaves the fluid unbounded. `ri == rj` gives the self blocks.
pub fn pair(ri: Vec3, rj: Vec3, wall: Option<f64>) -> Pair {
    let Some(height) = wall else { return rpy(ri - rj) };
    let ((ri, di), (rj, dj)) = (raised(ri, height), raised(rj, height));
    pair_raised(ri, rj, height, di * dj)
}

/// A bead crossing the plane of the wall at y = −`height`/2: its centre raised to touching, and the
/// factor h/a (≤ 1) its rows and columns are damped by; a bead clear of the wall as it is, and 1.
#[inline(always)]
pub(crate) fn raised(r: Vec3, height: f64) -> (Vec3, f64) {
    let offset = 0.5 * height;
    let h = r.y + offset;
    if h < RADIUS {
        (Vec3::new(r.x, RADIUS - offset, r.z), h / RADIUS)
    } else {
        (r, 1.0)
    }
}

/// [`pair`] above the wall of beads already [`raised`], their two factors' product `damping`.
#[inline(always)]
pub(crate) fn pair_raised(ri: Vec3, rj: Vec3, height: f64, damping: f64) -> Pair {
    let offset = 0.5 * height;
    let mut m = rpy(ri - rj);
    let (wi, wj) = (to_wall_frame(ri, offset), to_wall_frame(rj, offset));
    let (tt_unit, tr_unit, rr_unit) = units();
    add_scaled(&mut m.tt, &from_wall_frame(&blake_tt(wi, wj)), tt_unit);
    add_scaled(&mut m.rt, &from_wall_frame(&blake_rt(wi, wj)), tr_unit);
    // Reciprocity: the velocity of i per torque on j is the spin of j per force on i, transposed.
    add_scaled(&mut m.tr, &transpose(&from_wall_frame(&blake_rt(wj, wi))), tr_unit);
    add_scaled(&mut m.rr, &from_wall_frame(&blake_rr(wi, wj)), rr_unit);
    m.damped(damping)
}

/// The grand mobility of beads at `position` into `m` (6N×6N, column-major; bead k's velocity and
/// spin are rows 6k..6k+3 and 6k+3..6k+6, its force and torque the same columns) at the level
/// `hydrodynamics` names, the wall at y = −`height`/2: each pair once, its mirror M_ji = M_ijᵀ.
/// Free-draining is the block diagonal of isolated beads (the model never solves with it: it is
/// the limit the interacting instant is tested against).
pub fn grand(position: &[Vec3], hydrodynamics: Hydrodynamics, height: f64, m: &mut [f64]) {
    let dim = 6 * position.len();
    debug_assert_eq!(m.len(), dim * dim);
    for (j, &rj) in position.iter().enumerate() {
        for (i, &ri) in position.iter().enumerate().skip(j) {
            let p = match hydrodynamics {
                Hydrodynamics::FreeDraining if i == j => isolated(),
                Hydrodynamics::FreeDraining => Pair { tt: [[0.0; 3]; 3], tr: [[0.0; 3]; 3], rt: [[0.0; 3]; 3], rr: [[0.0; 3]; 3] },
                Hydrodynamics::Rpy => rpy(ri - rj),
                Hydrodynamics::RpyWall => pair(ri, rj, Some(height)),
            };
            for (bi, bj, block) in [(0, 0, &p.tt), (0, 3, &p.tr), (3, 0, &p.rt), (3, 3, &p.rr)] {
                for (r, row) in block.iter().enumerate() {
                    for (s, x) in row.iter().enumerate() {
                        let (row_i, col_j) = (6 * i + bi + r, 6 * j + bj + s);
                        m[col_j * dim + row_i] = *x;
                        m[row_i * dim + col_j] = *x;
                    }
                }
            }
        }
    }
}

/// M_pq of beads `p` and `q` of `position` at the level `hydrodynamics` names (the wall at
/// y = −`height`/2).
pub fn pair_at(position: &[Vec3], p: usize, q: usize, hydrodynamics: Hydrodynamics, height: f64) -> Pair {
    match hydrodynamics {
        Hydrodynamics::FreeDraining if p == q => isolated(),
        Hydrodynamics::FreeDraining => Pair { tt: [[0.0; 3]; 3], tr: [[0.0; 3]; 3], rt: [[0.0; 3]; 3], rr: [[0.0; 3]; 3] },
        Hydrodynamics::Rpy => rpy(position[p] - position[q]),
        Hydrodynamics::RpyWall => pair(position[p], position[q], Some(height)),
    }
}

fn times(m: &Block, v: Vec3) -> Vec3 {
    let r = |row: &[f64; 3]| row[0] * v.x + row[1] * v.y + row[2] * v.z;
    Vec3::new(r(&m[0]), r(&m[1]), r(&m[2]))
}

impl Pair {
    /// Bead i's velocity and spin under a force and torque on bead j.
    pub fn applied(&self, force: Vec3, torque: Vec3) -> (Vec3, Vec3) {
        (times(&self.tt, force) + times(&self.tr, torque), times(&self.rt, force) + times(&self.rr, torque))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::wall;
    use faer::{MatRef, Side};

    /// A deterministic stream of numbers in [0, 1).
    struct Stream(u64);
    impl Stream {
        fn next(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn direction(&mut self) -> Vec3 {
            loop {
                let v = Vec3::new(2.0 * self.next() - 1.0, 2.0 * self.next() - 1.0, 2.0 * self.next() - 1.0);
                if v.norm() > 0.1 && v.norm() < 1.0 {
                    return v.normalized();
                }
            }
        }
    }

    fn blocks(p: &Pair) -> [Block; 4] {
        [p.tt, p.tr, p.rt, p.rr]
    }

    fn largest_difference(a: &Pair, b: &Pair) -> f64 {
        blocks(a).iter().zip(blocks(b).iter()).flat_map(|(x, y)| x.iter().flatten().zip(y.iter().flatten()).map(|(u, v)| (u - v).abs())).fold(0.0, f64::max)
    }

    const H: f64 = 25.0;

    /// A bent chain of `n` beads `bond` apart, its lowest bead `lowest` above the wall at y = −H/2.
    fn chain(stream: &mut Stream, n: usize, bond: f64, bend: f64, lowest: f64) -> Vec<Vec3> {
        let mut r = vec![Vec3::ZERO];
        let mut e = Vec3::new(1.0, 0.0, 0.0);
        for _ in 1..n {
            e = (e + bend * stream.direction()).normalized();
            r.push(*r.last().unwrap() + bond * e);
        }
        let low = r.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
        r.iter().map(|p| Vec3::new(p.x, p.y - low + lowest - 0.5 * H, p.z)).collect()
    }

    /// Reciprocity, M_ij = M_jiᵀ, from each pair's own formulas (the wall's corrections read j's
    /// height and i's differently), unbounded and above the wall, for touching, overlapping and
    /// distant beads, some crossing the wall.
    #[test]
    fn every_pair_is_reciprocal() {
        let mut stream = Stream(1);
        for _ in 0..2000 {
            let ri = Vec3::new(0.0, -0.5 * H + 0.2 + 3.0 * stream.next(), 0.0);
            let rj = ri + (0.01 + 6.0 * stream.next()) * stream.direction();
            let rj = Vec3::new(rj.x, rj.y.max(-0.5 * H + 0.05), rj.z);
            for wall in [None, Some(H)] {
                let (m, mt) = (pair(ri, rj, wall), pair(rj, ri, wall).transposed());
                let scale = blocks(&m).iter().flatten().flatten().fold(0.0f64, |s, x| s.max(x.abs()));
                assert!(largest_difference(&m, &mt) < 1e-13 * scale, "{ri:?} {rj:?} {wall:?}: {m:?} against {mt:?}");
            }
        }
    }

    /// M is symmetric positive definite for bent chains at their bonds, touching, overlapping by a
    /// third, near and crossing the wall.
    #[test]
    fn grand_mobility_is_positive_definite() {
        let mut stream = Stream(7);
        let n = 15;
        let dim = 6 * n;
        let mut m = vec![0.0; dim * dim];
        let mut least = f64::INFINITY;
        for (bond, bend, lowest) in [(1.2, 0.3, 12.0), (1.2, 1.5, 0.6), (1.0, 0.8, 0.51), (0.67, 1.0, 3.0), (0.67, 2.0, 0.3), (1.2, 0.5, 0.05)] {
            for _ in 0..20 {
                let position = chain(&mut stream, n, bond, bend, lowest);
                for hydrodynamics in [Hydrodynamics::Rpy, Hydrodynamics::RpyWall] {
                    grand(&position, hydrodynamics, H, &mut m);
                    let mat = MatRef::from_column_major_slice(&m, dim, dim);
                    let asymmetry = (0..dim).flat_map(|i| (0..dim).map(move |j| (i, j))).map(|(i, j)| (mat[(i, j)] - mat[(j, i)]).abs()).fold(0.0, f64::max);
                    assert_eq!(asymmetry, 0.0);
                    let eigenvalues = mat.self_adjoint_eigenvalues(Side::Lower).unwrap();
                    assert!(eigenvalues[0] > 0.0, "bond {bond}, lowest bead {lowest}σ from the wall, {hydrodynamics:?}: λ_min = {}", eigenvalues[0]);
                    least = least.min(eigenvalues[0]);
                }
            }
        }
        eprintln!("smallest eigenvalue of M over the chains: {least:.3e}");
    }

    /// Every block of the unbounded RPY tensor is continuous where the overlap forms take over.
    #[test]
    fn blocks_are_continuous_at_contact() {
        let mut stream = Stream(3);
        for _ in 0..50 {
            let e = stream.direction();
            let (inside, outside) = (rpy((1.0 - 1e-12) * e), rpy((1.0 + 1e-12) * e));
            assert!(largest_difference(&inside, &outside) < 1e-10, "{e:?}: {inside:?} against {outside:?}");
        }
    }

    /// Far apart, beads see each other's Stokeslet (Oseen, O(1/r) with an O(a²/r³) correction), rotlet
    /// (1/(8πηr²)) and rotlet dipole ((3êê − I)/(16πηr³)).
    #[test]
    fn far_field_is_oseen_and_the_rotlets() {
        let mut stream = Stream(5);
        for _ in 0..20 {
            let e = stream.direction();
            let mut previous = f64::NAN;
            for r in [10.0, 20.0, 40.0] {
                let p = rpy(r * e);
                let oseen = isotropic_plus_dyad(1.0 / (EIGHT_PI_ETA * r), 1.0 / (EIGHT_PI_ETA * r), e.to_array());
                let departure = p.tt.iter().flatten().zip(oseen.iter().flatten()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) * EIGHT_PI_ETA * r;
                // The correction is 2a²/(3r²)(I − 3êê): at most 4a²/(3r²) = 1/(3r²).
                assert!(departure <= 1.0 / (3.0 * r * r) * (1.0 + 1e-9), "r = {r}: {departure}");
                if previous.is_finite() {
                    assert!((previous / departure - 4.0).abs() < 1e-6, "the correction falls as r⁻²: {previous} then {departure}");
                }
                previous = departure;
                let force = stream.direction();
                let spin = Vec3::new(
                    (0..3).map(|s| p.rt[0][s] * force.to_array()[s]).sum(),
                    (0..3).map(|s| p.rt[1][s] * force.to_array()[s]).sum(),
                    (0..3).map(|s| p.rt[2][s] * force.to_array()[s]).sum(),
                );
                let rotlet = (1.0 / (EIGHT_PI_ETA * r * r)) * force.cross(e);
                assert!((spin - rotlet).norm() < 1e-15, "r = {r}: {spin:?} against {rotlet:?}");
                let dipole = isotropic_plus_dyad(-1.0 / (2.0 * EIGHT_PI_ETA * r.powi(3)), 3.0 / (2.0 * EIGHT_PI_ETA * r.powi(3)), e.to_array());
                assert!(p.rr.iter().flatten().zip(dipole.iter().flatten()).all(|(a, b)| (a - b).abs() < 1e-17));
            }
        }
    }

    /// At r = 0 the pair formulas give the isolated bead's mobilities, 1/ζt and 1/ζr: free-draining.
    #[test]
    fn coincident_beads_are_one_isolated_bead() {
        assert!(largest_difference(&rpy(Vec3::ZERO), &isolated()) < 1e-16);
        assert!((isolated().tt[0][0] - 1.0 / 3.0).abs() < 1e-16 && (isolated().rr[2][2] - 1.0).abs() < 1e-16);
    }

    /// One bead's self-mobility at height h = ĥa above the wall, against the series of Faxén
    /// (parallel: 1 − 9/16 ĥ⁻¹ + 1/8 ĥ⁻³ − 45/256 ĥ⁻⁴ − 1/16 ĥ⁻⁵) and Brenner (normal:
    /// 1 − 9/8 ĥ⁻¹ + 1/2 ĥ⁻³ − …): Rotne–Prager–Blake has both to ĥ⁻³; the paper's far-field resistances
    /// (Eqs. 34–36, `wall`), which are these series' inverses, agree with it to that order.
    #[test]
    fn wall_self_mobility_follows_faxen_and_brenner() {
        for h_hat in [4.0, 8.0, 16.0, 32.0] {
            let r = Vec3::new(0.3, -0.5 * H + h_hat * RADIUS, -1.1);
            let p = pair(r, r, Some(H));
            let (parallel, normal) = (p.tt[0][0] * ZETA_T, p.tt[1][1] * ZETA_T);
            assert!((p.tt[2][2] - p.tt[0][0]).abs() < 1e-16, "isotropic in the wall's plane");
            let faxen = 1.0 - 9.0 / 16.0 / h_hat + 1.0 / 8.0 / h_hat.powi(3);
            let brenner = 1.0 - 9.0 / 8.0 / h_hat + 1.0 / 2.0 / h_hat.powi(3);
            assert!((parallel - faxen).abs() < 0.07 / h_hat.powi(5), "ĥ = {h_hat}: parallel {parallel} against Faxén's {faxen}");
            assert!((normal - brenner).abs() < 0.13 / h_hat.powi(5), "ĥ = {h_hat}: normal {normal} against Brenner's {brenner}");
            let eps = h_hat - 1.0;
            let paper = (1.0 / wall::zeta_t_parallel(eps), 1.0 / wall::zeta_t_normal(eps), 1.0 / wall::zeta_r_parallel(eps));
            assert!((parallel - paper.0).abs() < 0.25 / h_hat.powi(4), "ĥ = {h_hat}: {parallel} against Eq. 34's {}", paper.0);
            assert!((normal - paper.1).abs() < 1.3 / h_hat.powi(4), "ĥ = {h_hat}: {normal} against Eq. 35's {}", paper.1);
            let rotation = p.rr[0][0] * ZETA_R;
            assert!((rotation - paper.2).abs() < 0.2 / h_hat.powi(6), "ĥ = {h_hat}: rotation {rotation} against Eq. 36's {}", paper.2);
            assert!((p.rr[1][1] * ZETA_R - (1.0 - 0.125 / h_hat.powi(3))).abs() < 1e-15, "about the normal: 1 − ĥ⁻³/8");
        }
    }

    /// A bead turned about an axis parallel to the wall rolls along it (the numba and CUDA kernels'
    /// sign and Blake's point-force solution; mobility.py's self function has the opposite sign): a
    /// torque about +z, the wall below along −y, moves it along −x at ĥ⁻⁴/(8 · 8πηa²). The pair
    /// correction of two beads merging tends to the same coupling.
    #[test]
    fn a_bead_turned_near_the_wall_rolls_along_it() {
        let h_hat = 3.0;
        let r = Vec3::new(0.0, -0.5 * H + h_hat * RADIUS, 0.0);
        let coupling = 1.0 / (8.0 * h_hat.powi(4) * EIGHT_PI_ETA * RADIUS * RADIUS);
        let p = pair(r, r, Some(H));
        assert!((p.tr[0][2] + coupling).abs() < 1e-15 && (p.tr[2][0] - coupling).abs() < 1e-15, "{:?}", p.tr);
        assert!(p.tr[1].iter().all(|x| x.abs() < 1e-16) && p.tr.iter().all(|row| row[1].abs() < 1e-16), "no coupling along the normal");
        let mut gaps = Vec::new();
        for delta in [1e-3, 1e-5] {
            let merging = pair(r, r + Vec3::new(delta, 0.0, 0.5 * delta), Some(H));
            let wall_part = |m: &Pair, u: &Pair| -> Block { std::array::from_fn(|a| std::array::from_fn(|b| m.tr[a][b] - u.tr[a][b])) };
            let (near, own) = (wall_part(&merging, &rpy(-Vec3::new(delta, 0.0, 0.5 * delta))), wall_part(&p, &rpy(Vec3::ZERO)));
            let gap = near.iter().flatten().zip(own.iter().flatten()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(gap < 50.0 * delta * coupling, "δ = {delta}: {near:?} against {own:?}");
            gaps.push(gap);
        }
        assert!((gaps[0] / gaps[1] / 100.0 - 1.0).abs() < 0.01, "the pair's coupling tends to the self's linearly: {gaps:?}");
    }

    /// As the wall recedes, rpy-wall tends to rpy, its correction falling like the inverse distance.
    #[test]
    fn the_wall_receding_leaves_the_unbounded_fluid() {
        let (ri, rj) = (Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.1, 0.4, -0.3));
        let mut previous = f64::NAN;
        for height in [1e2, 1e3, 1e4, 1e5] {
            let gap = largest_difference(&pair(ri, rj, Some(height)), &rpy(ri - rj));
            if previous.is_finite() {
                let ratio = previous / gap;
                assert!((ratio - 10.0).abs() < 0.2, "H = {height}: correction fell by {ratio}, not 10");
            }
            previous = gap;
        }
        assert!(previous < 1e-5, "{previous}");
    }
}
