//! A symmetric block-tridiagonal matrix factored by block Gaussian elimination: generic in the
//! block size, so the chain's 3×3 hinge-force system and ROS2's 6×6 quasi-definite one share it.

pub type Block<const B: usize> = [[f64; B]; B];

/// A symmetric block-tridiagonal matrix (symmetric diagonal blocks), factored by block Gaussian
/// elimination from the base to the tip (the block Thomas algorithm) on storage allocated once.
pub struct BlockTridiagonal<const B: usize> {
    /// Diagonal blocks A_j on input to [`Self::factor`]; the inverses of the pivots D_j after.
    pub(super) diag: Vec<Block<B>>,
    /// Blocks above the diagonal, U_j = A_{j,j+1} (those below are U_jᵀ).
    pub(super) upper: Vec<Block<B>>,
    /// W_j = D_j⁻¹ U_j, for the back substitution.
    w: Vec<Block<B>>,
}

impl<const B: usize> BlockTridiagonal<B> {
    pub fn new(blocks: usize) -> Self {
        let zero = [[0.0; B]; B];
        BlockTridiagonal { diag: vec![zero; blocks], upper: vec![zero; blocks.saturating_sub(1)], w: vec![zero; blocks.saturating_sub(1)] }
    }

    /// D_0 = A_0, D_{j+1} = A_{j+1} − U_jᵀ D_j⁻¹ U_j. A singular pivot gives non-finite factors,
    /// which the steppers refuse like any non-finite rate.
    pub fn factor(&mut self) {
        for j in 0..self.diag.len() {
            self.diag[j] = inverse(&self.diag[j]);
            if j + 1 < self.diag.len() {
                self.w[j] = product(&self.diag[j], &self.upper[j]);
                // U_jᵀ W_j is symmetric: one triangle, mirrored.
                let (u, w) = (&self.upper[j], &self.w[j]);
                let next = &mut self.diag[j + 1];
                for r in 0..B {
                    for s in r..B {
                        let x = (0..B).map(|m| u[m][r] * w[m][s]).sum::<f64>();
                        next[r][s] -= x;
                        if s != r {
                            next[s][r] -= x;
                        }
                    }
                }
            }
        }
    }

    /// Solve in place with the factors of the last [`Self::factor`]: z_j = D_j⁻¹ (r_j − U_{j−1}ᵀ z_{j−1}),
    /// then x_j = z_j − W_j x_{j+1}.
    // Inlined into the chain's solves, as when it lived in their module. Callgrind, N = 15, per
    // run against the commit before the move: an Euler chain run +0.48 % as a call, +0.13 % inlined
    // (with `factor` inlined too, +0.07 %, but ROS2's 6×6 system then costs +0.6 %).
    #[inline]
    pub fn solve(&self, x: &mut [[f64; B]]) {
        let n = self.diag.len();
        for j in 0..n {
            let mut r = x[j];
            if j > 0 {
                let (u, z) = (&self.upper[j - 1], &x[j - 1]);
                for (s, rs) in r.iter_mut().enumerate() {
                    *rs -= (0..B).map(|m| u[m][s] * z[m]).sum::<f64>();
                }
            }
            x[j] = apply(&self.diag[j], &r);
        }
        for j in (0..n.saturating_sub(1)).rev() {
            let next = apply(&self.w[j], &x[j + 1]);
            for (xs, d) in x[j].iter_mut().zip(next) {
                *xs -= d;
            }
        }
    }
}

fn product<const B: usize>(a: &Block<B>, b: &Block<B>) -> Block<B> {
    let mut c = [[0.0; B]; B];
    for (r, row) in c.iter_mut().enumerate() {
        for (s, x) in row.iter_mut().enumerate() {
            *x = (0..B).map(|m| a[r][m] * b[m][s]).sum();
        }
    }
    c
}

fn apply<const B: usize>(a: &Block<B>, x: &[f64; B]) -> [f64; B] {
    let mut y = [0.0; B];
    for (r, yr) in y.iter_mut().enumerate() {
        *yr = (0..B).map(|m| a[r][m] * x[m]).sum();
    }
    y
}

/// The inverse of a pivot block: by cofactors for 3×3 (the hinge forces' pivots are symmetric
/// positive definite, Schur complements of S), by Gauss–Jordan elimination with partial pivoting
/// otherwise.
fn inverse<const B: usize>(a: &Block<B>) -> Block<B> {
    if B == 3 {
        let m = |r: usize, s: usize| a[r][s];
        let cof = |r0: usize, r1: usize, s0: usize, s1: usize| m(r0, s0) * m(r1, s1) - m(r0, s1) * m(r1, s0);
        // inv[r][s] = cofactor of a[s][r] / det.
        let adj = [
            [cof(1, 2, 1, 2), -cof(0, 2, 1, 2), cof(0, 1, 1, 2)],
            [-cof(1, 2, 0, 2), cof(0, 2, 0, 2), -cof(0, 1, 0, 2)],
            [cof(1, 2, 0, 1), -cof(0, 2, 0, 1), cof(0, 1, 0, 1)],
        ];
        let scale = 1.0 / (m(0, 0) * adj[0][0] + m(0, 1) * adj[1][0] + m(0, 2) * adj[2][0]);
        let mut inv = [[0.0; B]; B];
        for (r, row) in inv.iter_mut().enumerate() {
            for (s, x) in row.iter_mut().enumerate() {
                *x = scale * adj[r][s];
            }
        }
        return inv;
    }
    let mut m = *a;
    let mut inv = [[0.0; B]; B];
    for (i, row) in inv.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for col in 0..B {
        let pivot = (col..B).max_by(|&p, &q| m[p][col].abs().total_cmp(&m[q][col].abs())).unwrap_or(col);
        m.swap(col, pivot);
        inv.swap(col, pivot);
        let scale = 1.0 / m[col][col];
        for s in 0..B {
            m[col][s] *= scale;
            inv[col][s] *= scale;
        }
        for r in 0..B {
            let factor = m[r][col];
            if r != col && factor != 0.0 {
                for s in 0..B {
                    m[r][s] -= factor * m[col][s];
                    inv[r][s] -= factor * inv[col][s];
                }
            }
        }
    }
    inv
}
