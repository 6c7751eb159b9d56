//! The angular-velocity system Z ω = t (Eqs. 27–29), solved by faer's dense LU with partial
//! pivoting on storage allocated once per fiber.
//!
//! With the geometry of [`crate::physics::geometry`] (b_hk = β_hk e_h) and isotropic, equal bead resistance,
//! Eq. 28 collapses to N² 3×3 blocks built from constants and dot products:
//!
//!   Z_hj = δ_hj ζr I + ζt G_hj [(e_h·e_j) I − e_j e_hᵀ],   G = β βᵀ,
//!
//! since b̃_hkᵀ b̃_jk = β_hk β_jk [(e_h·e_j) I − e_j e_hᵀ]. Z is a Gram matrix plus ζr I: symmetric
//! positive definite. The right-hand side (Eq. 29) is
//!
//!   t_h = ζr Ω^∞(r_h) + M_h^p + e_h × Σ_k β_hk (ζt U^∞_k + F^p_k).
//!
//! Near a resisting wall each bead has its own diagonal tensors ζt_k = diag(a_k, b_k, a_k) and
//! ζr_k, and the centre-of-mass coupling of Eq. 28 no longer vanishes. With [e]× the cross-product
//! matrix, the blocks are
//!
//!   Z_hj = δ_hj ζr_h + [e_h]×ᵀ D_hj [e_j]×,
//!   D_hj = diag(A_hj − wa_h wa_j / Σa, B_hj − wb_h wb_j / Σb, A_hj − wa_h wa_j / Σa),
//!
//! with A = β diag(a) βᵀ, B = β diag(b) βᵀ (O(N²) by suffix sums) and wa_h = Σ_k β_hk a_k (wb likewise):
//! still a Gram matrix (of the dissipation with the centre of mass eliminated) plus ζr, so SPD.
//! The right-hand side gains −e_h × (W_h μ Σ_k drive_k), W_h = diag(wa_h, wb_h, wa_h), μ = (Σ ζt)⁻¹.

use crate::math::Vec3;
use crate::physics::geometry::ChainTopology;
use crate::physics::resistance::{ZETA_R, ZETA_T};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::{MatMut, MatRef, Par};

/// A dense square matrix with faer's LU (partial pivoting) on storage allocated once.
pub struct DenseLu {
    dim: usize,
    /// The matrix, column-major; after [`Self::factor`] its L and U factors.
    pub a: Vec<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    scratch: MemBuffer,
}

impl DenseLu {
    pub fn new(dim: usize) -> Self {
        let req =
            factor::lu_in_place_scratch::<usize, f64>(dim, dim, Par::Seq, Default::default()).or(solve::solve_in_place_scratch::<usize, f64>(dim, 1, Par::Seq));
        DenseLu { dim, a: vec![0.0; dim * dim], perm: vec![0; dim], perm_inv: vec![0; dim], scratch: MemBuffer::new(req) }
    }

    /// Factor in place (sequential: sweeps parallelise across jobs, not inside one).
    pub fn factor(&mut self) {
        let stack = MemStack::new(&mut self.scratch);
        let a = MatMut::from_column_major_slice_mut(&mut self.a, self.dim, self.dim);
        factor::lu_in_place(a, &mut self.perm, &mut self.perm_inv, Par::Seq, stack, Default::default());
    }

    /// Solve with the factors of the last [`Self::factor`]; `x` holds the right-hand side on entry.
    pub fn solve(&mut self, x: &mut [f64]) {
        let stack = MemStack::new(&mut self.scratch);
        let lu = MatRef::from_column_major_slice(&self.a, self.dim, self.dim);
        // perm and perm_inv were written together by `factor`; the check is O(dim).
        let perm = faer::perm::PermRef::new_checked(&self.perm, &self.perm_inv, self.dim);
        let rhs = MatMut::from_column_major_slice_mut(x, self.dim, 1);
        solve::solve_in_place(lu, lu, perm, rhs, Par::Seq, stack);
    }

    pub fn matrix(&self) -> MatRef<'_, f64> {
        MatRef::from_column_major_slice(&self.a, self.dim, self.dim)
    }
}

/// Sums over the chain of anisotropic bead resistances (see the module notes), for Z, t and ṙ_cm.
pub struct ResistanceSums {
    n: usize,
    /// A_hj and B_hj, row-major N×N.
    parallel: Vec<f64>,
    normal: Vec<f64>,
    /// W_h's diagonal (wa_h, wb_h, wa_h).
    pub weight: Vec<Vec3>,
    /// μ's diagonal (1/Σa, 1/Σb, 1/Σa).
    pub mobility: Vec3,
    /// Scratch: T_h = Σ_{k>h} ζ_k and P_h = Σ_k α_hk ζ_k.
    outboard: Vec<Vec3>,
    lever: Vec<Vec3>,
}

impl ResistanceSums {
    /// Sums for N beads; the pair sums only if `pairs` (the dense Z needs them).
    pub fn new(n: usize, pairs: bool) -> Self {
        let square = if pairs { n * n } else { 0 };
        ResistanceSums {
            n,
            parallel: vec![0.0; square],
            normal: vec![0.0; square],
            weight: vec![Vec3::ZERO; n],
            mobility: Vec3::ZERO,
            outboard: vec![Vec3::ZERO; n],
            lever: vec![Vec3::ZERO; n],
        }
    }

    /// Recompute from the beads' translational resistances (diagonals; x and z parallel to the wall):
    /// W and μ always (O(N), for ṙ_cm), the pair sums A and B if made with them (the dense Z).
    ///
    /// With β_hk = α_hk − ᾱ_h, α_hk = ℓ (k > h), ½ + k2 (k = h), 0 (k < h), and the suffix sums
    /// T_h = Σ_{k>h} ζ_k, each sum over k is O(1): P_h = Σ_k α_hk ζ_k = ℓ T_h + (½ + k2) ζ_h,
    /// Σ_k α_hk α_jk ζ_k = ℓ (½ + k2) ζ_j + ℓ² T_j (h < j) or (½ + k2)² ζ_h + ℓ² T_h (h = j), and
    /// A_hj = Σ_k α_hk α_jk ζ_k − ᾱ_j P_h − ᾱ_h P_j + ᾱ_h ᾱ_j Σ_k ζ_k: O(N²) in all.
    pub fn update(&mut self, topology: &ChainTopology, zeta_t: &[Vec3]) {
        let n = self.n;
        let (l, c, mean) = (topology.bond, topology.half_socket, &topology.alpha_mean);
        let mut outboard = Vec3::ZERO;
        for h in (0..n).rev() {
            self.outboard[h] = outboard;
            outboard += zeta_t[h];
        }
        let total = outboard;
        self.mobility = Vec3::new(1.0 / total.x, 1.0 / total.y, 1.0 / total.z);
        for h in 0..n {
            self.lever[h] = l * self.outboard[h] + c * zeta_t[h];
            self.weight[h] = self.lever[h] - mean[h] * total;
        }
        if self.parallel.is_empty() {
            return;
        }
        for h in 0..n {
            for j in h..n {
                let both = if h == j { c * c * zeta_t[h] + l * l * self.outboard[h] } else { l * c * zeta_t[j] + l * l * self.outboard[j] };
                let sum = both - mean[j] * self.lever[h] - mean[h] * self.lever[j] + (mean[h] * mean[j]) * total;
                (self.parallel[h * n + j], self.parallel[j * n + h]) = (sum.x, sum.x);
                (self.normal[h * n + j], self.normal[j * n + h]) = (sum.y, sum.y);
            }
        }
    }

    /// D_hj's diagonal.
    fn coupling(&self, h: usize, j: usize) -> [f64; 3] {
        let (wh, wj, m) = (self.weight[h], self.weight[j], self.mobility);
        let a = self.parallel[h * self.n + j] - wh.x * wj.x * m.x;
        let b = self.normal[h * self.n + j] - wh.y * wj.y * m.y;
        [a, b, a]
    }
}

/// Dense 3N×3N system with its LU workspace.
pub struct AngularVelocitySystem {
    n: usize,
    /// G = ββᵀ (N×N, row-major): Z_hj = δ_hj ζr + ζt G_hj [(e_h·e_j) I − e_j e_hᵀ].
    gram: Vec<f64>,
    /// Z (column-major, a plain buffer: assembly writes it with direct indexing) and its LU.
    lu: DenseLu,
    /// Right-hand side on input to [`Self::solve`], the solution ω on output.
    rhs: Vec<f64>,
}

impl AngularVelocitySystem {
    /// The system of the chain `topology`, allocated once.
    pub fn new(topology: &ChainTopology) -> Self {
        let n = topology.n;
        AngularVelocitySystem { n, gram: topology.gram(), lu: DenseLu::new(3 * n), rhs: vec![0.0; 3 * n] }
    }

    /// Fill Z from the bead axes: each block below the diagonal once, mirrored above it.
    pub fn assemble_matrix(&mut self, axis: &[Vec3]) {
        let n = self.n;
        let dim = 3 * n;
        let z = &mut self.lu.a[..];
        for j in 0..n {
            let ej = axis[j].to_array();
            for h in j..n {
                let eh = axis[h].to_array();
                let g = ZETA_T * self.gram[h * n + j];
                let c = g * axis[h].dot(axis[j]);
                for s in 0..3 {
                    for r in 0..3 {
                        // Z_hj[r][s] = g (c δ_rs − e_j[r] e_h[s]); Z_jh = Z_hjᵀ.
                        let v = if r == s { c - g * ej[r] * eh[s] } else { -g * ej[r] * eh[s] };
                        z[(3 * j + s) * dim + 3 * h + r] = v;
                        z[(3 * h + r) * dim + 3 * j + s] = v;
                    }
                }
            }
            for r in 0..3 {
                z[(3 * j + r) * dim + 3 * j + r] += ZETA_R;
            }
        }
    }

    /// Fill Z near a resisting wall: per-bead rotational resistances `zeta_r` (diagonals) and the
    /// translational ones summed in `sums`. Each block below the diagonal once, mirrored above it.
    pub fn assemble_matrix_anisotropic(&mut self, axis: &[Vec3], zeta_r: &[Vec3], sums: &ResistanceSums) {
        let n = self.n;
        let dim = 3 * n;
        let z = &mut self.lu.a[..];
        for j in 0..n {
            let cj = axis[j].cross_matrix();
            for h in j..n {
                let ch = axis[h].cross_matrix();
                let d = sums.coupling(h, j);
                for s in 0..3 {
                    for r in 0..3 {
                        // Z_hj[r][s] = Σ_m [e_h]×[m][r] d_m [e_j]×[m][s]; Z_jh = Z_hjᵀ.
                        let v = (0..3).map(|m| ch[m][r] * d[m] * cj[m][s]).sum::<f64>();
                        z[(3 * j + s) * dim + 3 * h + r] = v;
                        z[(3 * h + r) * dim + 3 * j + s] = v;
                    }
                }
            }
            let r = zeta_r[j].to_array();
            for (m, zr) in r.iter().enumerate() {
                z[(3 * j + m) * dim + 3 * j + m] += zr;
            }
        }
    }

    /// Fill t: `drive[k]` = ζt_k U^∞_k + F^p_k, `torque[h]` = ζr_h Ω^∞_h + M^p_h (and, with `sums`,
    /// the centre-of-mass coupling of anisotropic beads).
    /// Σ_k β_hk drive_k = ℓ Σ_{k>h} drive_k + (½ + k2) drive_h − ᾱ_h Σ_k drive_k: O(N) with a suffix sum.
    pub fn assemble_rhs(&mut self, topology: &ChainTopology, axis: &[Vec3], drive: &[Vec3], torque: &[Vec3], sums: Option<&ResistanceSums>) {
        let total = drive.iter().fold(Vec3::ZERO, |a, &d| a + d);
        let mut outboard = Vec3::ZERO; // Σ_{k>h} drive_k
        let col = &mut self.rhs[..];
        for h in (0..self.n).rev() {
            let mut lever = topology.bond * outboard + topology.half_socket * drive[h] - topology.alpha_mean[h] * total;
            if let Some(sums) = sums {
                lever -= total.scaled(sums.mobility).scaled(sums.weight[h]);
            }
            let t = torque[h] + axis[h].cross(lever);
            col[3 * h..3 * h + 3].copy_from_slice(&t.to_array());
            outboard += drive[h];
        }
    }

    /// Factor Z in place (it is overwritten) and solve for ω.
    pub fn solve(&mut self) {
        self.lu.factor();
        self.lu.solve(&mut self.rhs);
    }

    /// The assembled matrix (valid between [`Self::assemble_matrix`] and [`Self::solve`]).
    pub fn matrix(&self) -> MatRef<'_, f64> {
        self.lu.matrix()
    }

    /// Z as a column-major slice (valid between assembly and [`Self::solve`]).
    pub fn matrix_storage(&self) -> &[f64] {
        &self.lu.a
    }

    /// The assembled right-hand side t (before [`Self::solve`]) or ω (after).
    pub fn rhs(&self) -> &[f64] {
        &self.rhs
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::FiberSpec;

    /// The O(N²) sums equal the definitions A_hj = Σ_k β_hk β_jk a_k, wa_h = Σ_k β_hk a_k.
    #[test]
    fn resistance_sums_equal_their_definitions() {
        for (n, k2) in [(2, 0.1), (7, 0.0), (15, 0.1), (40, 0.3)] {
            let topology = ChainTopology::new(&FiberSpec::uniform(n, 0.1, k2, 10.0).validate().unwrap());
            let zeta: Vec<Vec3> = (0..n).map(|k| Vec3::new(3.0 + (k as f64 * 0.7).sin().abs() * 5.0, 3.0 + (k as f64 * 1.3).cos().abs() * 40.0, 0.0)).collect();
            let zeta: Vec<Vec3> = zeta.iter().map(|z| Vec3::new(z.x, z.y, z.x)).collect();
            let mut sums = ResistanceSums::new(n, true);
            sums.update(&topology, &zeta);
            let scale = sums.parallel.iter().chain(&sums.normal).fold(0.0f64, |m, x| m.max(x.abs()));
            for h in 0..n {
                let w = (0..n).fold(Vec3::ZERO, |w, k| w + topology.beta(h, k) * zeta[k]);
                assert!((w - sums.weight[h]).norm() < 1e-12 * (1.0 + w.norm()), "N = {n}, W_{h}");
                for j in 0..n {
                    let a: f64 = (0..n).map(|k| topology.beta(h, k) * topology.beta(j, k) * zeta[k].x).sum();
                    let b: f64 = (0..n).map(|k| topology.beta(h, k) * topology.beta(j, k) * zeta[k].y).sum();
                    assert!((a - sums.parallel[h * n + j]).abs() < 1e-12 * scale, "N = {n}, A_{h}{j}: {a} against {}", sums.parallel[h * n + j]);
                    assert!((b - sums.normal[h * n + j]).abs() < 1e-12 * scale, "N = {n}, B_{h}{j}");
                }
            }
        }
    }
}
