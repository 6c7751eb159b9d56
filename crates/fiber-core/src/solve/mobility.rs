//! The instant with bead–bead hydrodynamic interactions: the chain's hinge forces against the dense
//! grand mobility M ([`crate::physics::mobility`]), solved by faer's Cholesky.
//!
//! With V = (U_k, Ω_k) every bead's velocity and spin, L = (F^p_k, M^p_k) its forces and torques,
//! V^∞ the ambient flow's velocity and spin at the bead centres, and f_j the force of hinge j
//! (+f_j on bead j+1, −f_j on bead j, with the torques −a e_j × f_j and −b e_{j+1} × f_j of its
//! levers a = ½ + k1, b = ½ + k2: the loads Cᵀ f), the beads move as
//!
//!   V = V^∞ + M (L + Cᵀ f),   C V = 0  (hinge j: U_{j+1} − U_j + a e_j × Ω_j + b e_{j+1} × Ω_{j+1} = 0),
//!
//! so  G f = −C (V^∞ + M L),  G = C M Cᵀ,  symmetric positive definite (M is, C has full row rank).
//! It is [`super::chain`]'s system with M dense; with M = diag(1/ζt, 1/ζr) it is that system
//! exactly, and the same instant as Z ω = t (`tests/mobility.rs` holds them to round-off).
//!
//! Why the constrained mobility and not the resistance Z = Jᵀ M⁻¹ J the dense path eliminates to:
//! that needs M⁻¹ J, a 6N×6N Cholesky and 3N + 3 solves with it, (6N)³/3 + 2(6N)²·3N flops,
//! against G's (3N)³/3 here, with no factorisation of M at all (measured: `docs/hydrodynamics.md`).
//!
//! ROS2's Z + γhK: P = Z⁻¹ = M_ΩΩ − X_Ω G⁻¹ X_Ωᵀ (X = M Cᵀ, X_Ω its spin rows) is the chain's
//! mobility from bead torques to spins, so (Z + γhK)⁻¹ = (I + P γhK)⁻¹ P, and the shifted spins
//! are ω = (I + P γhK)⁻¹ ω₀ with ω₀ the plain instant's; the centre moves as under the loads
//! the shifted step adds, −γhK ω, through the same mobility.

use super::dense::DenseLu;
use crate::math::Vec3;
use crate::params::Hydrodynamics;
use crate::physics::mobility;
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::llt::factor::{cholesky_in_place, cholesky_in_place_scratch};
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Accum, MatMut, MatRef, Par};

/// What an interacting instant's solve finds (here and [`super::krylov`]).
pub struct Motion {
    /// Ω of every bead, 3N.
    pub omega: Vec<f64>,
    /// The hinge forces f_j, 3 per hinge.
    pub hinge_forces: Vec<f64>,
    /// The centre of mass's velocity, the beads' mean.
    pub centre: Vec3,
}

impl Motion {
    /// Storage for N beads.
    pub fn new(n: usize) -> Self {
        Motion { omega: vec![0.0; 3 * n], hinge_forces: vec![0.0; 3 * (n - 1)], centre: Vec3::ZERO }
    }

    /// Ω and the centre's velocity from every bead's velocity and spin `v` (6N).
    pub fn read(&mut self, v: &[f64]) {
        let mut centre = Vec3::ZERO;
        for (omega, v) in self.omega.chunks_exact_mut(3).zip(v.chunks_exact(6)) {
            omega.copy_from_slice(&v[3..]);
            centre += vec_at(v, 0);
        }
        self.centre = (1.0 / (v.len() / 6) as f64) * centre;
    }

    /// A solve that failed: nothing known (NaN), which the stepper reports.
    pub fn unknown(&mut self) {
        self.omega.fill(f64::NAN);
        self.centre = Vec3::new(f64::NAN, f64::NAN, f64::NAN);
    }
}

/// The instant's storage, allocated once per fiber (column-major throughout).
pub struct MobilitySystem {
    n: usize,
    /// The hinges' levers a = ½ + k1 (outboard, on bead j) and b = ½ + k2 (inboard, on bead j+1).
    a: f64,
    b: f64,
    /// The mobility's level.
    hydrodynamics: Hydrodynamics,
    /// M, 6N×6N.
    m: Vec<f64>,
    /// C M = (M Cᵀ)ᵀ, 3(N−1)×6N.
    cm: Vec<f64>,
    /// G = C M Cᵀ, then its Cholesky factor in the lower triangle.
    g: Vec<f64>,
    /// V^∞ + M L, then V.
    v: Vec<f64>,
    /// The hinge forces, every bead's spin and the centre's velocity after [`Self::solve`].
    motion: Motion,
    /// Each hinge's two levers at the configuration last assembled: a e_j and b e_{j+1}.
    levers: Vec<(Vec3, Vec3)>,
    /// Scratch: one row of C M, and faer's.
    row: Vec<f64>,
    scratch: MemBuffer,
}

/// What a stiffness-aware step keeps: P, the centre's mobility per bead torque Q (3×3N, the mean
/// of the beads' velocities), and the LU of I + P γhK.
pub struct ShiftedMobility {
    p: Vec<f64>,
    y: Vec<f64>,
    y_centre: Vec<f64>,
    q: Vec<f64>,
    lu: DenseLu,
    /// Whether P and Q have been formed.
    formed: bool,
    /// 3N.
    spins: usize,
    /// Scratch: the joints' torques K ω, and one joint's three columns of P K.
    torque: Vec<Vec3>,
    joint: Vec<f64>,
}

#[inline]
fn vec_at(v: &[f64], at: usize) -> Vec3 {
    Vec3::new(v[at], v[at + 1], v[at + 2])
}

/// C v for the hinges from `first` on, into `out` (3 per hinge): how fast each hinge's two
/// points separate under bead velocities and spins `v` (6N),
/// C_j v = U_{j+1} − U_j + a e_j × Ω_j + b e_{j+1} × Ω_{j+1}.
#[inline]
pub(super) fn hinge_mismatches(levers: &[(Vec3, Vec3)], v: &[f64], first: usize, out: &mut [f64]) {
    let hinges = levers.len();
    let (v, out) = (&v[..6 * hinges + 6], &mut out[..3 * hinges]);
    for (j, &(inboard, outboard)) in levers.iter().enumerate().skip(first) {
        let w: &[f64; 12] = v[6 * j..6 * j + 12].try_into().expect("12 values");
        let (wi, wo) = (Vec3::new(w[3], w[4], w[5]), Vec3::new(w[9], w[10], w[11]));
        let c = Vec3::new(w[6] - w[0], w[7] - w[1], w[8] - w[2]) + inboard.cross(wi) + outboard.cross(wo);
        out[3 * j..3 * j + 3].copy_from_slice(&c.to_array());
    }
}

/// `out` += Cᵀ f: the loads of hinge forces `f` (3 per hinge) on the beads (6N), +f_j on bead
/// j+1 and −f_j on bead j, with the torques −a e_j × f_j and −b e_{j+1} × f_j of their levers.
pub(super) fn add_hinge_loads(levers: &[(Vec3, Vec3)], f: &[f64], out: &mut [f64]) {
    for (j, &(inboard, outboard)) in levers.iter().enumerate() {
        let fj = vec_at(f, 3 * j);
        let add = |out: &mut [f64], at: usize, v: Vec3| out[at..at + 3].iter_mut().zip(v.to_array()).for_each(|(o, x)| *o += x);
        add(out, 6 * j, -fj);
        add(out, 6 * j + 3, -inboard.cross(fj));
        add(out, 6 * j + 6, fj);
        add(out, 6 * j + 9, -outboard.cross(fj));
    }
}

impl MobilitySystem {
    /// The system of N beads with hinge levers `half_ball`, `half_socket`, the mobility of
    /// `hydrodynamics`.
    pub fn new(n: usize, half_ball: f64, half_socket: f64, hydrodynamics: Hydrodynamics) -> Self {
        let (dim, hinges) = (6 * n, 3 * (n - 1));
        let scratch = cholesky_in_place_scratch::<f64>(hinges, Par::Seq, Default::default()).or(StackReq::EMPTY);
        MobilitySystem {
            n,
            a: half_ball,
            b: half_socket,
            hydrodynamics,
            m: vec![0.0; dim * dim],
            cm: vec![0.0; hinges * dim],
            g: vec![0.0; hinges * hinges],
            v: vec![0.0; dim],
            motion: Motion::new(n),
            levers: vec![(Vec3::ZERO, Vec3::ZERO); n - 1],
            row: vec![0.0; dim],
            scratch: MemBuffer::new(scratch),
        }
    }

    /// M, C M and G for beads at `position` with axes `axis` (the wall, if in the mobility, at
    /// y = −`height`/2); V^∞ + M L from the ambient `velocity` and `spin` and the loads `force`, `moment`.
    #[allow(clippy::too_many_arguments)]
    pub fn assemble(&mut self, position: &[Vec3], axis: &[Vec3], height: f64, velocity: &[Vec3], spin: &[Vec3], force: &[Vec3], moment: &[Vec3]) {
        let (dim, hinges) = (6 * self.n, 3 * (self.n - 1));
        mobility::grand(position, self.hydrodynamics, height, &mut self.m);
        #[cfg(debug_assertions)]
        self.check_positive_definite();
        for (j, lever) in self.levers.iter_mut().enumerate() {
            *lever = (self.a * axis[j], self.b * axis[j + 1]);
        }
        // Column ρ of C M is C applied to column ρ of M.
        for (column, out) in self.m.chunks_exact(dim).zip(self.cm.chunks_exact_mut(hinges)) {
            hinge_mismatches(&self.levers, column, 0, out);
        }
        // G = (C M) Cᵀ, symmetric: column i is C applied to row i of C M (the lower triangle is
        // what the Cholesky reads).
        for (i, out) in self.g.chunks_exact_mut(hinges).enumerate() {
            for (rho, x) in self.row.iter_mut().enumerate() {
                *x = self.cm[rho * hinges + i];
            }
            hinge_mismatches(&self.levers, &self.row, i / 3, out);
        }
        for k in 0..self.n {
            self.v[6 * k..6 * k + 3].copy_from_slice(&velocity[k].to_array());
            self.v[6 * k + 3..6 * k + 6].copy_from_slice(&spin[k].to_array());
        }
        for k in 0..self.n {
            for (c, load) in [force[k], moment[k]].iter().enumerate() {
                for (s, x) in load.to_array().iter().enumerate() {
                    let col = &self.m[(6 * k + 3 * c + s) * dim..(6 * k + 3 * c + s + 1) * dim];
                    self.v.iter_mut().zip(col).for_each(|(v, m)| *v += m * x);
                }
            }
        }
    }

    /// Debug builds: M is symmetric positive definite at every configuration a run visits.
    #[cfg(debug_assertions)]
    fn check_positive_definite(&self) {
        let m = self.mobility();
        assert!((0..m.nrows()).all(|i| (0..i).all(|j| m[(i, j)] == m[(j, i)])), "the grand mobility is not symmetric");
        assert!(m.llt(faer::Side::Lower).is_ok(), "the grand mobility is not positive definite");
    }

    /// Factor G and solve for the hinge forces, then every bead's motion. A G that is not positive
    /// definite (M lost it: a bug, never a configuration) leaves NaN, which the stepper reports.
    pub fn solve(&mut self) {
        let hinges = 3 * (self.n - 1);
        let stack = MemStack::new(&mut self.scratch);
        let g = MatMut::from_column_major_slice_mut(&mut self.g, hinges, hinges);
        if cholesky_in_place(g, Default::default(), Par::Seq, stack, Default::default()).is_err() {
            self.motion.unknown();
            return;
        }
        let f = &mut self.motion.hinge_forces;
        hinge_mismatches(&self.levers, &self.v, 0, f);
        f.iter_mut().for_each(|f| *f = -*f);
        let l = MatRef::from_column_major_slice(&self.g, hinges, hinges);
        let rhs = MatMut::from_column_major_slice_mut(f, hinges, 1);
        faer::linalg::cholesky::llt::solve::solve_in_place(l, rhs, Par::Seq, MemStack::new(&mut []));
        // V += (C M)ᵀ f.
        for (rho, v) in self.v.iter_mut().enumerate() {
            *v += self.cm[rho * hinges..(rho + 1) * hinges].iter().zip(&*f).map(|(c, f)| c * f).sum::<f64>();
        }
        self.motion.read(&self.v);
    }

    /// What the last [`Self::solve`] found.
    pub fn motion(&self) -> &Motion {
        &self.motion
    }

    /// The grand mobility of the configuration last assembled.
    pub fn mobility(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.m, 6 * self.n, 6 * self.n)
    }

    /// The shifted instant (Z + γhK) ω = t of the configuration last assembled (and not yet
    /// solved), `stiffness[j]` being γhK of joint j: ω into `omega`, the centre's velocity returned.
    pub fn solve_shifted(&mut self, stiffness: &[[[f64; 3]; 3]], shifted: &mut ShiftedMobility, omega: &mut [f64]) -> Vec3 {
        self.solve();
        self.torque_mobility(shifted);
        shifted.factor(stiffness);
        omega.copy_from_slice(&self.motion.omega);
        shifted.lu.solve(omega);
        // The centre under the shift's extra torques −γhK ω.
        crate::physics::joints::apply_stiffness(stiffness, omega, &mut shifted.torque);
        let mut centre = self.motion.centre;
        for (s, t) in shifted.torque.iter().flat_map(|t| t.to_array()).enumerate() {
            centre -= t * vec_at(&shifted.q, 3 * s);
        }
        centre
    }

    /// P and Q of the configuration last solved into `shifted`.
    fn torque_mobility(&self, shifted: &mut ShiftedMobility) {
        let (n, dim, hinges, spins) = (self.n, 6 * self.n, 3 * (self.n - 1), 3 * self.n);
        // Y = L⁻¹ X_Ωᵀ: X_Ωᵀ's columns are C M's spin columns; ȳ likewise from the mean of the
        // velocity columns.
        for k in 0..n {
            let spin_columns = (6 * k + 3) * hinges..(6 * k + 6) * hinges;
            shifted.y[3 * k * hinges..(3 * k + 3) * hinges].copy_from_slice(&self.cm[spin_columns]);
        }
        shifted.y_centre.fill(0.0);
        for k in 0..n {
            let velocity_columns = &self.cm[6 * k * hinges..(6 * k + 3) * hinges];
            shifted.y_centre.iter_mut().zip(velocity_columns).for_each(|(y, x)| *y += x / n as f64);
        }
        let l = MatRef::from_column_major_slice(&self.g, hinges, hinges);
        solve_lower_triangular_in_place(l, MatMut::from_column_major_slice_mut(&mut shifted.y, hinges, spins), Par::Seq);
        solve_lower_triangular_in_place(l, MatMut::from_column_major_slice_mut(&mut shifted.y_centre, hinges, 3), Par::Seq);
        // P = M_ΩΩ − YᵀY, Q = mean_k M_{U_k Ω} − ȳᵀY.
        let y = MatRef::from_column_major_slice(&shifted.y, hinges, spins);
        matmul(MatMut::from_column_major_slice_mut(&mut shifted.p, spins, spins), Accum::Replace, y.transpose(), y, -1.0, Par::Seq);
        let y_centre = MatRef::from_column_major_slice(&shifted.y_centre, hinges, 3);
        matmul(MatMut::from_column_major_slice_mut(&mut shifted.q, 3, spins), Accum::Replace, y_centre.transpose(), y, -1.0, Par::Seq);
        for s in 0..spins {
            let column = &self.m[(6 * (s / 3) + 3 + s % 3) * dim..][..dim];
            let mut velocity = [0.0; 3];
            for (p, m) in shifted.p[s * spins..(s + 1) * spins].chunks_exact_mut(3).zip(column.chunks_exact(6)) {
                p.iter_mut().zip(&m[3..]).for_each(|(p, m)| *p += m);
                velocity.iter_mut().zip(&m[..3]).for_each(|(v, m)| *v += m);
            }
            shifted.q[3 * s..3 * s + 3].iter_mut().zip(velocity).for_each(|(q, v)| *q += v / n as f64);
        }
        shifted.formed = true;
    }
}

impl ShiftedMobility {
    /// Storage for N beads.
    pub fn new(n: usize) -> Self {
        let (hinges, spins) = (3 * (n - 1), 3 * n);
        ShiftedMobility {
            p: vec![0.0; spins * spins],
            y: vec![0.0; hinges * spins],
            y_centre: vec![0.0; hinges * 3],
            q: vec![0.0; 3 * spins],
            lu: DenseLu::new(spins),
            formed: false,
            spins,
            torque: vec![Vec3::ZERO; n],
            joint: vec![0.0; 3 * spins],
        }
    }

    /// Whether P has been formed, by a [`MobilitySystem::solve_shifted`].
    pub fn formed(&self) -> bool {
        self.formed
    }

    /// Factor I + P γhK with the P last formed, `stiffness[j]` being γhK of joint j.
    pub fn factor(&mut self, stiffness: &[[[f64; 3]; 3]]) {
        let spins = self.spins;
        // K block-tridiagonal: column block m of P K is (P_m − P_{m−1}) K_{m−1} + (P_m − P_{m+1}) K_m,
        // so joint j adds E_j = (P_{j+1} − P_j) K_j to block j + 1 and takes it from block j.
        let (a, e) = (&mut self.lu.a, &mut self.joint);
        a.fill(0.0);
        for (j, k) in stiffness.iter().enumerate() {
            e.fill(0.0);
            for (t, row) in k.iter().enumerate() {
                let (next, this) = (&self.p[(3 * j + 3 + t) * spins..][..spins], &self.p[(3 * j + t) * spins..][..spins]);
                let [e0, e1, e2] = e.as_mut_slice().get_disjoint_mut([0..spins, spins..2 * spins, 2 * spins..3 * spins]).expect("three columns");
                for r in 0..spins {
                    let d = next[r] - this[r];
                    (e0[r], e1[r], e2[r]) = (e0[r] + d * row[0], e1[r] + d * row[1], e2[r] + d * row[2]);
                }
            }
            let (before, after) = a.split_at_mut((3 * j + 3) * spins);
            let (this, next) = (&mut before[3 * j * spins..], &mut after[..3 * spins]);
            for ((t, n), e) in this.iter_mut().zip(next.iter_mut()).zip(e.iter()) {
                *t -= e;
                *n += e;
            }
        }
        for s in 0..spins {
            a[s * spins + s] += 1.0;
        }
        self.lu.factor();
    }

    /// (Z + γhK) ω = τ for bead torques τ alone, with the factors of the last [`Self::factor`]:
    /// ω = (I + P γhK)⁻¹ P τ.
    pub fn solve_torques(&mut self, torque: &[Vec3], omega: &mut [f64]) {
        let spins = self.spins;
        omega.fill(0.0);
        // P τ column by column (each row summed in the same order as row by row).
        for (s, t) in torque.iter().flat_map(|t| t.to_array()).enumerate() {
            omega.iter_mut().zip(&self.p[s * spins..(s + 1) * spins]).for_each(|(w, p)| *w += p * t);
        }
        self.lu.solve(omega);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Quat;
    use crate::params::{FiberSpec, Flow};
    use crate::physics::joints;
    use crate::physics::scene::Scene;
    use crate::Model;
    use faer::linalg::solvers::Solve;
    use faer::Mat;

    fn column(m: &Mat<f64>) -> Vec<f64> {
        m.col(0).iter().copied().collect()
    }

    const H: f64 = 25.0;

    /// A bent, twisted 12-bead chain in simple shear, its lowest bead near the wall at y = −H/2.
    fn bent_model() -> (Model, Vec<f64>) {
        let n = 12;
        let fiber = FiberSpec::uniform(n, 0.1, 0.2, 30.0).validate().unwrap();
        let mut y = Vec::new();
        for b in 0..n {
            let (s, c) = ((b as f64 * 1.7).sin(), (b as f64 * 0.9).cos());
            let q = if b == 0 {
                Quat::from_axis_angle(Vec3::new(0.3, 1.0, 0.2).normalized(), 0.4)
            } else {
                Quat::from_axis_angle(Vec3::new(s, c, 0.5).normalized(), 0.35)
            };
            y.extend(q.to_array());
        }
        y.extend([0.4, -0.5 * H + 4.0, -0.3]);
        (Model::new(fiber, Scene::unbounded(Flow::Simple, H)), y)
    }

    fn system_for(model: &Model, hydrodynamics: Hydrodynamics) -> MobilitySystem {
        let (topology, config, scene) = (model.topology(), model.config(), model.scene());
        let velocity: Vec<Vec3> = config.position.iter().map(|r| scene.flow.velocity(*r, H)).collect();
        let spin: Vec<Vec3> = config.position.iter().map(|r| scene.flow.half_vorticity(*r, H)).collect();
        let mut z = MobilitySystem::new(topology.n, topology.half_ball, topology.half_socket, hydrodynamics);
        z.assemble(&config.position, &config.axis, H, &velocity, &spin, model.forces(), model.joint_torques());
        z
    }

    fn largest(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
    }

    /// With the free-draining M = diag(1/ζt, 1/ζr) the hinge forces give the dense Z ω = t's ω
    /// and Eq. 21's centre velocity; with the joints' stiffness, (Z + γhK)⁻¹ t and (Z + γhK)⁻¹ τ.
    #[test]
    fn free_draining_mobility_is_the_dense_instant() {
        let (mut model, y) = bent_model();
        model.assemble(&y);
        let dense = model.dense().unwrap();
        let (z, t) = (dense.matrix().to_owned(), Mat::from_fn(3 * model.n_beads(), 1, |i, _| dense.rhs()[i]));
        let mut system = system_for(&model, Hydrodynamics::FreeDraining);
        let axis = model.config().axis.clone();
        system.solve();
        let omega = z.partial_piv_lu().solve(&t);
        let scale = omega.col(0).iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(largest(&system.motion().omega, &column(&omega)) < 1e-12 * scale);
        let (velocity, force): (Vec3, Vec3) =
            model.config().position.iter().zip(model.forces()).fold((Vec3::ZERO, Vec3::ZERO), |(u, f), (r, g)| (u + Flow::Simple.velocity(*r, H), f + *g));
        let n = model.n_beads() as f64;
        let eq21 = (1.0 / n) * velocity + (1.0 / (n * 3.0)) * force;
        assert!((system.motion().centre - eq21).norm() < 1e-13, "{:?} against Eq. 21's {eq21:?}", system.motion().centre);

        let stiffness: Vec<_> = (0..model.n_beads() - 1).map(|j| joints::stiffness_block(model.fiber(), &axis, j, 0.7)).collect();
        let dim = z.nrows();
        let mut storage: Vec<f64> = (0..dim * dim).map(|k| z[(k % dim, k / dim)]).collect();
        joints::add_stiffness(&stiffness, &mut storage, dim);
        let shifted_z = Mat::from_fn(dim, dim, |i, j| storage[j * dim + i]);
        let expected = shifted_z.partial_piv_lu().solve(&t);
        let mut system = system_for(&model, Hydrodynamics::FreeDraining);
        let mut shifted = ShiftedMobility::new(model.n_beads());
        let mut omega = vec![0.0; dim];
        let centre = system.solve_shifted(&stiffness, &mut shifted, &mut omega);
        assert!(largest(&omega, &column(&expected)) < 1e-12 * scale);
        assert!((centre - eq21).norm() < 1e-13, "equal isotropic beads: torques do not move the centre");
        let torque: Vec<Vec3> = (0..model.n_beads()).map(|k| Vec3::new((k as f64).sin(), 0.3, (k as f64 * 0.4).cos())).collect();
        let tau = Mat::from_fn(dim, 1, |i, _| torque[i / 3].to_array()[i % 3]);
        let expected = shifted_z.partial_piv_lu().solve(&tau);
        shifted.solve_torques(&torque, &mut omega);
        assert!(largest(&omega, &column(&expected)) < 1e-12);
    }

    /// bdf's refactorisation with the mobility P kept: I + P γhK at a new γh, factored from the P
    /// formed at another, is the shifted system formed afresh at the new one.
    #[test]
    fn a_kept_mobility_refactors_to_the_fresh_shifted_system() {
        let (mut model, y) = bent_model();
        model.assemble(&y);
        let axis = model.config().axis.clone();
        let stiffness_at = |gamma_h| -> Vec<_> { (0..model.n_beads() - 1).map(|j| joints::stiffness_block(model.fiber(), &axis, j, gamma_h)).collect() };
        let torque: Vec<Vec3> = (0..model.n_beads()).map(|k| Vec3::new((k as f64).sin(), 0.3, (k as f64 * 0.4).cos())).collect();
        let dim = 3 * model.n_beads();
        let solve = |first: f64, then: Option<f64>| {
            let mut system = system_for(&model, Hydrodynamics::RpyWall);
            let mut shifted = ShiftedMobility::new(model.n_beads());
            let mut omega = vec![0.0; dim];
            system.solve_shifted(&stiffness_at(first), &mut shifted, &mut omega);
            if let Some(gamma_h) = then {
                assert!(shifted.formed());
                shifted.factor(&stiffness_at(gamma_h));
            }
            shifted.solve_torques(&torque, &mut omega);
            omega
        };
        let (fresh, kept, other) = (solve(0.2, None), solve(0.7, Some(0.2)), solve(0.7, None));
        let scale = fresh.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(largest(&fresh, &kept) < 1e-13 * scale, "{}", largest(&fresh, &kept) / scale);
        assert!(largest(&fresh, &other) > 1e-3 * scale, "γh matters");
    }

    /// The shifted instant with interactions, without the algebra of P: its ω and centre velocity
    /// are the plain instant's under the loads the shift adds, −γhK ω (a fixed point).
    #[test]
    fn shifted_instant_is_the_instant_under_the_stiffness_torques() {
        let (mut model, y) = bent_model();
        model.assemble(&y);
        let axis = model.config().axis.clone();
        let stiffness: Vec<_> = (0..model.n_beads() - 1).map(|j| joints::stiffness_block(model.fiber(), &axis, j, 0.7)).collect();
        for hydrodynamics in [Hydrodynamics::Rpy, Hydrodynamics::RpyWall] {
            let mut system = system_for(&model, hydrodynamics);
            let mut shifted = ShiftedMobility::new(model.n_beads());
            let mut omega = vec![0.0; 3 * model.n_beads()];
            let centre = system.solve_shifted(&stiffness, &mut shifted, &mut omega);
            let mut extra = vec![Vec3::ZERO; model.n_beads()];
            joints::apply_stiffness(&stiffness, &omega, &mut extra);
            let moment: Vec<Vec3> = model.joint_torques().iter().zip(&extra).map(|(m, k)| *m - *k).collect();
            let config = model.config();
            let velocity: Vec<Vec3> = config.position.iter().map(|r| Flow::Simple.velocity(*r, H)).collect();
            let spin: Vec<Vec3> = config.position.iter().map(|r| Flow::Simple.half_vorticity(*r, H)).collect();
            let mut plain = MobilitySystem::new(model.n_beads(), model.topology().half_ball, model.topology().half_socket, hydrodynamics);
            plain.assemble(&config.position, &axis, H, &velocity, &spin, model.forces(), &moment);
            plain.solve();
            let scale = omega.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!(largest(&plain.motion().omega, &omega) < 1e-11 * scale, "{hydrodynamics:?}");
            assert!(
                (plain.motion().centre - centre).norm() < 1e-11 * (1.0 + centre.norm()),
                "{hydrodynamics:?}: {:?} against {centre:?}",
                plain.motion().centre
            );
            assert!((centre - system.motion().centre).norm() > 1e-6, "{hydrodynamics:?}: interacting beads' torques move the centre");
        }
    }
}
