//! The grand mobility applied by direct summation, M x without M ([`apply`]), and the field of a
//! few loaded beads ([`field`]: the preconditioner's columns). Its hot loop, the unbounded RPY
//! mobility's, has the pair formulas of [`super::mobility::rpy`] written out on coordinates held by
//! component, a lane's pairs at a time so that the compiler keeps them in vector registers
//! (AVX-512 or AVX2 with FMA where the processor has them, chosen at run time; the numbers are
//! the same either way: the same order, the same lanes, and the pairs' fused multiply–adds
//! rounded once on each, by the instruction or without it by libm's, exact
//! but slow). Above the wall the
//! Rotne–Prager–Blake correction is added the same way. The pairs (`summation/lanes.rs`) run in double
//! precision, or in single for a conjugate-gradient iteration whose correction is small enough for
//! single precision's error not to matter ([`Precision`]); the beads' own terms, the largest, and
//! every sum of the pairs' parts stay in double.

use super::mobility;
use super::resistance::{ZETA_R, ZETA_T};
use crate::math::Vec3;
use crate::params::Hydrodynamics;

/// The precision the pairs are summed in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// f64, eight lanes: the product.
    Double,
    /// f32, sixteen lanes: twice the pairs a second (N = 30–480, one thread), for a correction
    /// small enough that single precision's error in it is below the tolerance ([`SINGLE_ERROR`]).
    Single,
}

/// A bound on the relative error of a conjugate-gradient iteration's product G p = C M Cᵀ p with
/// the pairs of M in [`Precision::Single`], in the preconditioned norm. The largest measured is
/// 4.1·10⁻⁷, for rough, smooth and preconditioned p on bent chains of 15–480 beads, unbounded and
/// 0.05σ above the wall (`solve::krylov`'s `the_single_product_s_error_is_within_its_bound`); this
/// is a tenfold margin over it. It does not grow with N: the single copy's positions are held in
/// two parts (`LOW_PARTS`), without which the nearest pairs' separations lost
/// 1.5·10⁻⁸ N to the coordinates' size.
pub const SINGLE_ERROR: f64 = 5e-6;

/// The pairs in double precision: a solve's start, and the reference the tests hold.
#[allow(clippy::duplicate_mod)] // `lanes` is compiled once for each precision.
#[path = "summation"]
pub(crate) mod double {
    pub type Real = f64;
    pub const LANES: usize = 8;
    /// Whether the positions are held in two parts ([`lanes::Sums`]).
    pub const LOW_PARTS: bool = false;
    #[path = "lanes.rs"]
    pub mod lanes;
    pub use self::lanes::*;
}

/// The pairs in single precision: a conjugate-gradient iteration's product ([`Precision::Single`])
/// and the preconditioner's columns.
#[allow(clippy::duplicate_mod)]
#[path = "summation"]
mod single {
    pub type Real = f32;
    pub const LANES: usize = 16;
    pub const LOW_PARTS: bool = true;
    #[path = "lanes.rs"]
    pub mod lanes;
    pub use self::lanes::*;
}

/// M x without M (`hydrodynamics` = rpy or rpy-wall): bead i's velocity and spin in `out` (6N, as
/// the rows of [`mobility::grand`]) from every bead's force and torque in `x`, by direct summation
/// over the pairs, O(N²), each pair's blocks made where they are used, the pairs in `precision`,
/// on `components` (which hold the same positions, and for rpy-wall the wall they were set with).
/// The same numbers on any thread count.
pub fn apply(components: &mut Components, hydrodynamics: Hydrodynamics, precision: Precision, x: &[f64], out: &mut [f64]) {
    if hydrodynamics == Hydrodynamics::FreeDraining {
        // The beads' own mobilities alone.
        for (out, load) in out.chunks_exact_mut(6).zip(x.chunks_exact(6)) {
            out.copy_from_slice(&isolated(load.try_into().expect("six loads a bead")));
        }
        return;
    }
    assert_eq!(components.wall.is_some(), hydrodynamics == Hydrodynamics::RpyWall, "the positions were set with the wall if and only if it is in the mobility");
    components.set_loads(x, precision);
    let Components { n, load, double, single, wall, .. } = components;
    // A bead crossing the wall's plane has its rows and columns damped: its loads in `set_loads`,
    // its rows here.
    let damping = |j: usize| Wall::damping(wall, j);
    for (j, out) in out[..6 * *n].chunks_exact_mut(6).enumerate() {
        out.copy_from_slice(&own(wall, j, std::array::from_fn(|c| load[c][j])));
    }
    let finish = |j: usize, sum: f64| damping(j) * sum;
    match precision {
        Precision::Double => {
            let pairs = Wall::double_pairs(wall);
            double.add_to(pairs, out, &finish);
        }
        Precision::Single => {
            let pairs = Wall::single_pairs(wall);
            single.add_to(pairs, out, &finish);
        }
    }
}

/// Bead j's velocity and spin under its own loads `load` (6): the isolated bead's, or above the
/// wall its own blocks with the wall's.
fn own(wall: &Option<Wall>, j: usize, load: [f64; 6]) -> [f64; 6] {
    let Some(wall) = wall else { return isolated(load) };
    let vec3 = |v: &[f64]| Vec3::new(v[0], v[1], v[2]);
    let (u, w) = wall.own[j].applied(vec3(&load[..3]), vec3(&load[3..]));
    let (u, w) = (u.to_array(), w.to_array());
    [u[0], u[1], u[2], w[0], w[1], w[2]]
}

/// An isolated bead's velocity and spin under `load`.
fn isolated(load: [f64; 6]) -> [f64; 6] {
    std::array::from_fn(|c| load[c] / if c < 3 { ZETA_T } else { ZETA_R })
}

/// The velocities and spins of beads `from`.. (6 each, into `out`; the rows below `from` left as
/// they were) under loads on a few `sources` beads alone (bead, F and T): M x for an x that vanishes
/// but at them, O(N) a source, by the tiles' pairs ([`apply`]'s, lane by lane, in `precision`) and
/// the sources' own blocks. The preconditioner's columns are such fields.
pub fn field(components: &Components, hydrodynamics: Hydrodynamics, precision: Precision, sources: &[(usize, [f64; 6])], from: usize, out: &mut [f64]) {
    let Components { n, double, single, wall, .. } = components;
    out[6 * from..6 * n].fill(0.0);
    let damping = |j: usize| Wall::damping(wall, j);
    if hydrodynamics != Hydrodynamics::FreeDraining {
        match precision {
            Precision::Double => {
                let pairs = Wall::double_pairs(wall);
                double::field_of(pairs, double, &damping, sources, from, out);
            }
            Precision::Single => {
                let pairs = Wall::single_pairs(wall);
                single::field_of(pairs, single, &damping, sources, from, out);
            }
        }
    }
    for &(s, load) in sources.iter().filter(|(s, _)| *s >= from) {
        let own = own(wall, s, load.map(|x| x * damping(s)));
        out[6 * s..6 * s + 6].iter_mut().zip(own).for_each(|(o, x)| *o += x);
    }
    for (p, row) in out[6 * from..6 * n].chunks_exact_mut(6).enumerate() {
        row.iter_mut().for_each(|x| *x *= damping(from + p));
    }
}

/// The beads' positions and loads for the pairs in each precision, and the wall's data.
pub struct Components {
    n: usize,
    /// The loads of the last product, damped (F, T by component).
    load: [Vec<f64>; 6],
    /// In double precision: the positions the pairs are made at (raised clear of the wall's plane
    /// above it, [`mobility::raised`]) and the loads as given.
    double: double::Sums,
    /// In single: the same about the beads' mean, heights from the wall above it.
    single: single::Sums,
    /// Scratch: the positions the pairs are made at.
    pairs_at: Vec<[f64; 3]>,
    /// Above a wall, what its pairs read.
    wall: Option<Wall>,
}

/// The wall's data, per bead: the damping of a bead through the plane ([`mobility::raised`]) and
/// each bead's own blocks undamped (the wall's self mobility).
struct Wall {
    height: f64,
    damping: Vec<f64>,
    own: Vec<mobility::Pair>,
}

impl Wall {
    /// Bead j's damping (1 without a wall).
    fn damping(wall: &Option<Wall>, j: usize) -> f64 {
        wall.as_ref().map_or(1.0, |wall| wall.damping[j])
    }

    /// The pairs in double precision, with the wall (if any) at y = −height/2.
    fn double_pairs(wall: &Option<Wall>) -> double::Pairs {
        wall.as_ref().map_or(double::Pairs::Unbounded, |wall| double::Pairs::Wall { offset: 0.5 * wall.height })
    }

    /// In single, whose heights are measured from the wall.
    fn single_pairs(wall: &Option<Wall>) -> single::Pairs {
        wall.as_ref().map_or(single::Pairs::Unbounded, |_| single::Pairs::Wall { offset: 0.0 })
    }
}

impl Components {
    /// Storage for `n` beads.
    pub fn new(n: usize) -> Self {
        Components {
            n,
            load: std::array::from_fn(|_| vec![0.0; n]),
            double: double::Sums::new(n),
            single: single::Sums::new(n),
            pairs_at: Vec::with_capacity(n),
            wall: None,
        }
    }

    /// Bead j's own translational and rotational mobilities along the axes with the wall (the
    /// diagonals of its self mobility, damped as [`mobility::pair`] damps them for a bead through
    /// the wall's plane: the same numbers); None without a wall.
    pub fn own_diagonals(&self, j: usize) -> Option<([f64; 3], [f64; 3])> {
        let wall = self.wall.as_ref()?;
        let own = wall.own[j].damped(wall.damping[j] * wall.damping[j]);
        Some((std::array::from_fn(|c| own.tt[c][c]), std::array::from_fn(|c| own.rr[c][c])))
    }

    /// Take the beads' positions, and the wall at y = −height/2 if `wall` = Some(height).
    pub fn set_positions(&mut self, position: &[Vec3], wall: Option<f64>) {
        let mut data = self.wall.take().unwrap_or_else(|| Wall { height: 0.0, damping: Vec::new(), own: Vec::new() });
        data.damping.clear();
        data.own.clear();
        self.pairs_at.clear();
        for r in position {
            let Some(height) = wall else {
                self.pairs_at.push(r.to_array());
                continue;
            };
            let (raised, damping) = mobility::raised(*r, height);
            self.pairs_at.push(raised.to_array());
            data.height = height;
            data.damping.push(damping);
            data.own.push(mobility::pair_raised(raised, raised, height, 1.0));
        }
        self.double.set_positions(&self.pairs_at);
        // The single copy about the beads' mean, its heights from the wall.
        let n = position.len() as f64;
        let mut mean = self.pairs_at.iter().fold([0.0; 3], |sum, x| std::array::from_fn(|c| sum[c] + x[c] / n));
        if let Some(height) = wall {
            mean[1] = -0.5 * height;
        }
        self.pairs_at.iter_mut().for_each(|x| (0..3).for_each(|c| x[c] -= mean[c]));
        self.single.set_positions(&self.pairs_at);
        self.wall = wall.map(|_| data);
    }

    /// Take the loads (F, T: 6 per bead), damped by the wall's factor, and give them to the pairs
    /// of `precision`.
    fn set_loads(&mut self, x: &[f64], precision: Precision) {
        for (k, load) in x.chunks_exact(6).enumerate() {
            let damping = Wall::damping(&self.wall, k);
            for (c, value) in load.iter().enumerate() {
                self.load[c][k] = value * damping;
            }
        }
        match precision {
            Precision::Double => self.double.set_loads(&self.load),
            Precision::Single => self.single.set_loads(&self.load),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The beads' own diagonals above the wall are their self mobility's, `mobility::pair(r, r)`,
    /// to the bit: clear of the wall, near it, touching it and through its plane (raised and
    /// damped); none without the wall.
    #[test]
    fn own_diagonals_are_the_self_mobility_s() {
        let height = 10.0;
        let position: Vec<Vec3> = [3.0, 0.6, 0.5, 0.2].iter().map(|h| Vec3::new(0.3 * h, h - 0.5 * height, -0.2 * h)).collect();
        let mut components = Components::new(position.len());
        components.set_positions(&position, Some(height));
        for (j, r) in position.iter().enumerate() {
            let own = mobility::pair(*r, *r, Some(height));
            let (tt, rr) = components.own_diagonals(j).expect("the wall's");
            assert_eq!((tt, rr), (std::array::from_fn(|c| own.tt[c][c]), std::array::from_fn(|c| own.rr[c][c])), "bead {j}");
        }
        components.set_positions(&position, None);
        assert!(components.own_diagonals(0).is_none());
    }
}
