//! Z ω = t in O(N): the chain solved for its hinge forces (`solver = "chain"`).
//!
//! Without bead–bead hydrodynamic interactions each bead k only feels its own resistance, diagonal
//! tensors ζt_k and ζr_k (isotropic, or the wall's). In maximal coordinates (bead velocities v_k,
//! angular velocities ω_k, hinge forces f_j) the instant is local: hinge j sits at +a e_j from bead
//! j (a = ½ + k1) and at −b e_{j+1} from bead j+1 (b = ½ + k2), and f_j pushes bead j+1 and pulls
//! bead j, so with the drive g_v,k = ζt_k U^∞_k + F^p_k and g_ω,k = ζr_k Ω^∞_k + M^p_k,
//!
//!   ζt_k v_k = g_v,k + f_{k−1} − f_k,
//!   ζr_k ω_k = g_ω,k − b e_k × f_{k−1} − a e_k × f_k,            (f_{−1} = f_{N−1} = 0)
//!   v_{j+1} − v_j + a e_j × ω_j + b e_{j+1} × ω_{j+1} = 0         (the hinge points move together).
//!
//! Eliminating v and ω (T_k = ζt_k⁻¹, X_k = \[e_k\]× ζr_k⁻¹ \[e_k\]×ᵀ) leaves N − 1 hinge forces in a
//! symmetric positive definite block-tridiagonal system S f = r with 3×3 blocks
//!
//!   S_jj = T_j + T_{j+1} + a² X_j + b² X_{j+1},   S_{j,j+1} = S_{j+1,j} = ab X_{j+1} − T_{j+1},
//!   r_j = T_j g_v,j − T_{j+1} g_v,j+1 − a e_j × ζr_j⁻¹ g_ω,j − b e_{j+1} × ζr_{j+1}⁻¹ g_ω,j+1,
//!
//! solved by block elimination ([`BlockTridiagonal`]); ω follows bead by bead. It is the same
//! instant as the dense Z (a Schur complement of the same equations): `tests/chain.rs` holds both
//! to 1e-12.
//!
//! ROS2 solves with Z + γhK ([`crate::integrate::rosenbrock`]), where the joint stiffness K couples
//! ω_j and ω_{j+1}, so ω cannot be eliminated bead by bead. Keeping (ω_k, f_k) as the unknowns of
//! block k gives a symmetric quasi-definite block-tridiagonal system with 6×6 blocks
//! ([`StiffChainSystem`]); quasi-definite matrices factor stably in any order without pivoting
//! across blocks (Vanderbei 1995).

use super::block_tridiagonal::{Block, BlockTridiagonal};
use crate::math::Vec3;

/// X = [e]× diag(m) [e]×ᵀ: what a torque's lever does through a bead's rotational mobility m.
fn lever_mobility(e: Vec3, m: Vec3) -> Block<3> {
    let (xy, xz, yz) = (-m.z * e.x * e.y, -m.y * e.x * e.z, -m.x * e.y * e.z);
    [[m.y * e.z * e.z + m.z * e.y * e.y, xy, xz], [xy, m.x * e.z * e.z + m.z * e.x * e.x, yz], [xz, yz, m.x * e.y * e.y + m.y * e.x * e.x]]
}

fn inverse_diagonal(z: Vec3) -> Vec3 {
    Vec3::new(1.0 / z.x, 1.0 / z.y, 1.0 / z.z)
}

fn vec3(x: [f64; 3]) -> Vec3 {
    Vec3::new(x[0], x[1], x[2])
}

/// The beads' mobilities (T_k = ζt_k⁻¹, ζr_k⁻¹) and the hinge levers, shared by both systems.
struct Chain {
    /// a = ½ + k1 (centre to outboard hinge) and b = ½ + k2 (centre to inboard hinge).
    a: f64,
    b: f64,
    translation: Vec<Vec3>,
    rotation: Vec<Vec3>,
}

impl Chain {
    fn new(n: usize, half_ball: f64, half_socket: f64) -> Self {
        Chain { a: half_ball, b: half_socket, translation: vec![Vec3::ZERO; n], rotation: vec![Vec3::ZERO; n] }
    }

    fn update(&mut self, zeta_t: &[Vec3], zeta_r: &[Vec3]) {
        for ((t, r), (zt, zr)) in self.translation.iter_mut().zip(&mut self.rotation).zip(zeta_t.iter().zip(zeta_r)) {
            (*t, *r) = (inverse_diagonal(*zt), inverse_diagonal(*zr));
        }
    }

    /// T_j g_v,j − T_{j+1} g_v,j+1: what the drive does to hinge j's relative velocity (no drive: 0).
    #[inline]
    fn drive_mismatch(&self, drive: Option<&[Vec3]>, j: usize) -> Vec3 {
        drive.map_or(Vec3::ZERO, |g| g[j].scaled(self.translation[j]) - g[j + 1].scaled(self.translation[j + 1]))
    }
}

/// Z ω = t of one evaluation through the hinge forces (3×3 blocks).
pub struct ChainSystem {
    chain: Chain,
    forces: BlockTridiagonal<3>,
    rhs: Vec<[f64; 3]>,
    /// ω of every bead after [`Self::solve`], 3N.
    omega: Vec<f64>,
}

impl ChainSystem {
    /// The system of N beads with resistances `zeta_t`, `zeta_r` (diagonals).
    pub fn new(half_ball: f64, half_socket: f64, zeta_t: &[Vec3], zeta_r: &[Vec3]) -> Self {
        let n = zeta_t.len();
        let joints = n - 1;
        let mut chain = Chain::new(n, half_ball, half_socket);
        chain.update(zeta_t, zeta_r);
        ChainSystem { chain, forces: BlockTridiagonal::new(joints), rhs: vec![[0.0; 3]; joints], omega: vec![0.0; 3 * n] }
    }

    /// New bead resistances (near a resisting wall they change with every configuration).
    pub fn set_resistances(&mut self, zeta_t: &[Vec3], zeta_r: &[Vec3]) {
        self.chain.update(zeta_t, zeta_r);
    }

    /// Assemble and factor S for the bead axes.
    pub fn factor(&mut self, axis: &[Vec3]) {
        let Chain { a, b, translation, rotation } = &self.chain;
        let lever = |k: usize| lever_mobility(axis[k], rotation[k]);
        let mut inboard = lever(0);
        for j in 0..axis.len() - 1 {
            // Hinge j joins bead j (inboard) and bead j+1 (outboard).
            let outboard = lever(j + 1);
            let (t, t_next) = (translation[j].to_array(), translation[j + 1].to_array());
            let mut diag = [[0.0; 3]; 3];
            let mut upper = [[0.0; 3]; 3];
            for r in 0..3 {
                for s in 0..3 {
                    diag[r][s] = a * a * inboard[r][s] + b * b * outboard[r][s];
                    upper[r][s] = a * b * outboard[r][s];
                }
                diag[r][r] += t[r] + t_next[r];
                upper[r][r] -= t_next[r];
            }
            self.forces.diag[j] = diag;
            if let Some(u) = self.forces.upper.get_mut(j) {
                *u = upper;
            }
            inboard = outboard;
        }
        self.forces.factor();
    }

    /// Solve for ω with the factors of the last [`Self::factor`], given each bead's drive
    /// (ζt U^∞ + F^p) and torque (ζr Ω^∞ + M^p).
    pub fn solve(&mut self, axis: &[Vec3], drive: &[Vec3], torque: &[Vec3]) {
        let Chain { a, b, rotation, .. } = &self.chain;
        let turn = |k: usize| axis[k].cross(torque[k].scaled(rotation[k]));
        let mut inboard = turn(0);
        for (j, r) in self.rhs.iter_mut().enumerate() {
            let outboard = turn(j + 1);
            *r = (self.chain.drive_mismatch(Some(drive), j) - *a * inboard - *b * outboard).to_array();
            inboard = outboard;
        }
        self.forces.solve(&mut self.rhs);
        let mut inboard = Vec3::ZERO; // f_{k−1}
        for (k, w) in self.omega.chunks_exact_mut(3).enumerate() {
            let outboard = self.rhs.get(k).map_or(Vec3::ZERO, |f| vec3(*f));
            let omega = (torque[k] - axis[k].cross(*b * inboard + *a * outboard)).scaled(rotation[k]);
            w.copy_from_slice(&omega.to_array());
            inboard = outboard;
        }
    }

    /// ω of every bead (3N) after [`Self::solve`].
    pub fn omega(&self) -> &[f64] {
        &self.omega
    }
}

/// (Z + K) ω = t through the hinge forces, for a joint stiffness K (3×3 per joint, acting on the
/// relative rotation ω_{j+1} − ω_j): unknowns (ω_k, f_k) per bead, 6×6 blocks (see the module
/// notes; the last bead's f is padding, f_{N−1} = 0).
pub struct StiffChainSystem {
    chain: Chain,
    system: BlockTridiagonal<6>,
    rhs: Vec<[f64; 6]>,
    omega: Vec<f64>,
}

impl StiffChainSystem {
    pub fn new(n: usize, half_ball: f64, half_socket: f64) -> Self {
        StiffChainSystem { chain: Chain::new(n, half_ball, half_socket), system: BlockTridiagonal::new(n), rhs: vec![[0.0; 6]; n], omega: vec![0.0; 3 * n] }
    }

    /// Assemble and factor for the bead axes and resistances (diagonals) and the joints'
    /// stiffness blocks `stiffness[j]`.
    pub fn factor(&mut self, axis: &[Vec3], zeta_t: &[Vec3], zeta_r: &[Vec3], stiffness: &[Block<3>]) {
        self.chain.update(zeta_t, zeta_r);
        let n = axis.len();
        let Chain { a, b, translation, .. } = &self.chain;
        for k in 0..n {
            let d = &mut self.system.diag[k];
            *d = [[0.0; 6]; 6];
            let zr = zeta_r[k].to_array();
            for r in 0..3 {
                d[r][r] = zr[r];
                for s in 0..3 {
                    let joints = [k.checked_sub(1), (k + 1 < n).then_some(k)];
                    d[r][s] += joints.iter().flatten().map(|&j| stiffness[j][r][s]).sum::<f64>();
                }
            }
            if k + 1 == n {
                for (r, row) in d.iter_mut().enumerate().skip(3) {
                    row[r] = -1.0;
                }
                continue;
            }
            let lever = axis[k].cross_matrix();
            let (t, t_next) = (translation[k].to_array(), translation[k + 1].to_array());
            let outboard = axis[k + 1].cross_matrix();
            let u = &mut self.system.upper[k];
            *u = [[0.0; 6]; 6];
            for r in 0..3 {
                for s in 0..3 {
                    d[r][3 + s] = a * lever[r][s];
                    d[3 + r][s] = -a * lever[r][s];
                    u[r][s] = -stiffness[k][r][s];
                    u[3 + r][s] = -b * outboard[r][s];
                }
                d[3 + r][3 + r] = -(t[r] + t_next[r]);
                if k + 2 < n {
                    u[3 + r][3 + r] = t_next[r];
                }
            }
        }
        self.system.factor();
    }

    /// Solve for ω with the factors of the last [`Self::factor`], given each bead's drive
    /// (`None`: no forces) and torque.
    pub fn solve(&mut self, drive: Option<&[Vec3]>, torque: &[Vec3]) {
        let n = torque.len();
        for (k, x) in self.rhs.iter_mut().enumerate() {
            let mismatch = if k + 1 < n { self.chain.drive_mismatch(drive, k) } else { Vec3::ZERO };
            let (t, m) = (torque[k].to_array(), (-mismatch).to_array());
            *x = [t[0], t[1], t[2], m[0], m[1], m[2]];
        }
        self.system.solve(&mut self.rhs);
        for (w, x) in self.omega.chunks_exact_mut(3).zip(&self.rhs) {
            w.copy_from_slice(&x[..3]);
        }
    }

    /// ω of every bead (3N) after [`Self::solve`].
    pub fn omega(&self) -> &[f64] {
        &self.omega
    }
}
