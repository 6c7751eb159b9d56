//! Where [`super::krylov`]'s conjugate gradients start: the hinge forces of the past solves,
//! extrapolated along the path the configurations took.
//!
//! The forces are a smooth function of the configuration. The new configuration is written, in
//! least squares, as the last one plus a combination of its differences from the last few distinct
//! ones (x − x₀ ≈ Σ cᵢ (x₀ − xᵢ)), and the forces are taken with the same combination
//! (f ≈ f₀ + Σ cᵢ (f₀ − fᵢ)). A stepper's predictor extrapolates the state by a polynomial through
//! past states, so its prediction lies (nearly) in their span and the start is the forces'
//! extrapolation by the same polynomial: its error shrinks with the steps as the predictor's does.
//! A Newton iterate, within round-off of the last solve's configuration, starts from its forces.

use crate::math::Vec3;

/// Past distinct configurations kept: a BDF of order 5 extrapolates through 6 states. Measured
/// (docs/hydrodynamics.md): the iterations of a new step's first solve at depths 1 (the secant) to 5.
pub const DEPTH: usize = 3;
/// A configuration has moved on from the last solve's when its beads have moved by more than
/// this RMS (σ): far above a Newton correction at any tolerance, far below a step.
const MOVED: f64 = 1e-6;
/// A past difference that adds less than this fraction of its length to the span of the newer
/// ones is left out of the fit (the path is locally a lower-order curve).
const INDEPENDENT: f64 = 1e-9;
/// A fit whose coefficients sum in magnitude beyond this extrapolates too far to be trusted: the
/// start is then the last forces.
const MAX_WEIGHT: f64 = 50.0;

/// A solve's configuration and hinge forces.
struct Solved {
    position: Vec<Vec3>,
    f: Vec<f64>,
}

impl Solved {
    fn new(n: usize, hinges: usize) -> Self {
        Solved { position: vec![Vec3::ZERO; n], f: vec![0.0; hinges] }
    }
}

/// The past solves and the fit's scratch, allocated once per fiber.
pub(super) struct Path {
    /// The last solve.
    last: Option<Solved>,
    /// The last solve at each of the distinct configurations before it, newest first.
    past: Vec<Solved>,
    /// The differences x₀ − xᵢ made orthonormal (modified Gram–Schmidt), and R of that QR.
    basis: Vec<Vec<f64>>,
    r: [[f64; DEPTH]; DEPTH],
    kept: [bool; DEPTH],
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn flat(position: &[Vec3]) -> impl Iterator<Item = f64> + '_ {
    position.iter().flat_map(|p| p.to_array())
}

impl Path {
    pub(super) fn new(n: usize) -> Self {
        Path { last: None, past: Vec::with_capacity(DEPTH), basis: vec![vec![0.0; 3 * n]; DEPTH], r: [[0.0; DEPTH]; DEPTH], kept: [false; DEPTH] }
    }

    /// The start for beads at `position` into `f`: zero before any solve.
    pub(super) fn start(&mut self, position: &[Vec3], f: &mut [f64]) {
        let Some(last) = &self.last else { return f.fill(0.0) };
        f.copy_from_slice(&last.f);
        let m = self.past.len();
        // QR of the differences dᵢ = x₀ − xᵢ, newest first, those adding nothing new left out.
        for i in 0..m {
            let q = &mut self.basis[i];
            for (q, (l, p)) in q.iter_mut().zip(flat(&last.position).zip(flat(&self.past[i].position))) {
                *q = l - p;
            }
            let length = dot(q, q).sqrt();
            let (done, rest) = self.basis.split_at_mut(i);
            let q = &mut rest[0];
            for j in (0..i).filter(|&j| self.kept[j]) {
                let r = dot(&done[j], q);
                q.iter_mut().zip(&done[j]).for_each(|(q, b)| *q -= r * b);
                self.r[j][i] = r;
            }
            let norm = dot(q, q).sqrt();
            self.kept[i] = norm > INDEPENDENT * length;
            if self.kept[i] {
                q.iter_mut().for_each(|q| *q /= norm);
                self.r[i][i] = norm;
            }
        }
        // c from R c = Qᵀ (x − x₀), back substitution over the kept columns.
        let mut c = [0.0; DEPTH];
        for i in (0..m).rev().filter(|&i| self.kept[i]) {
            let target: f64 = self.basis[i].iter().zip(flat(position).zip(flat(&last.position))).map(|(q, (p, l))| q * (p - l)).sum();
            let known: f64 = (i + 1..m).filter(|&j| self.kept[j]).map(|j| self.r[i][j] * c[j]).sum();
            c[i] = (target - known) / self.r[i][i];
        }
        if c.iter().map(|c| c.abs()).sum::<f64>() > MAX_WEIGHT {
            return;
        }
        for (past, c) in self.past.iter().zip(c).filter(|(_, c)| *c != 0.0) {
            for ((f, l), p) in f.iter_mut().zip(&last.f).zip(&past.f) {
                *f += c * (l - p);
            }
        }
    }

    /// Keep the forces `f` of the solve at `position`; the last solve joins the past when the
    /// configuration has moved on from it (more than round-off and a Newton correction).
    pub(super) fn remember(&mut self, position: &[Vec3], f: &[f64]) {
        let n = position.len();
        let mut last = match self.last.take() {
            None => Solved::new(n, f.len()),
            Some(mut last) => {
                let shift: f64 = position.iter().zip(&last.position).map(|(p, l)| (*p - *l).dot(*p - *l)).sum();
                if shift > MOVED * MOVED * n as f64 {
                    // The oldest's storage becomes the new last's.
                    if self.past.len() < DEPTH {
                        self.past.push(Solved::new(n, f.len()));
                    }
                    self.past.rotate_right(1);
                    std::mem::swap(&mut last, &mut self.past[0]);
                }
                last
            }
        };
        last.position.copy_from_slice(position);
        last.f.copy_from_slice(f);
        self.last = Some(last);
    }

    /// Forget the past: the next solve starts from zero forces.
    pub(super) fn forget(&mut self) {
        self.last = None;
        self.past.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Beads on a curve quadratic in t (two independent directions), and forces quadratic in t.
    fn at(t: f64) -> (Vec<Vec3>, Vec<f64>) {
        let position = (0..5).map(|k| Vec3::new(k as f64 + 0.3 * t, 0.2 * t * t - 0.1 * k as f64 * t, 0.05 * k as f64 * t * t)).collect();
        let f = (0..6).map(|j| 1.0 + j as f64 - 0.7 * t + 0.25 * (j as f64 + 1.0) * t * t).collect();
        (position, f)
    }

    fn start_after(times: &[f64], new: f64) -> Vec<f64> {
        let mut path = Path::new(5);
        for &t in times {
            let (position, f) = at(t);
            path.remember(&position, &f);
        }
        let mut start = vec![0.0; 6];
        path.start(&at(new).0, &mut start);
        start
    }

    #[test]
    fn a_quadratic_path_s_forces_are_extrapolated_exactly() {
        // Uneven steps, as an adaptive stepper takes them.
        let start = start_after(&[0.0, 0.5, 1.7, 2.0], 2.6);
        let want = at(2.6).1;
        for (s, w) in start.iter().zip(&want) {
            assert!((s - w).abs() < 1e-10 * w.abs(), "{s} against {w}");
        }
        // The secant alone (two solves) misses the curvature: the test can fail.
        let secant = start_after(&[1.7, 2.0], 2.6);
        assert!(secant.iter().zip(&want).any(|(s, w)| (s - w).abs() > 1e-3));
    }

    #[test]
    fn a_newton_iterate_starts_from_the_last_forces_and_a_first_solve_from_zero() {
        assert!(start_after(&[], 1.0).iter().all(|f| *f == 0.0));
        let (mut position, f) = at(2.0);
        let mut path = Path::new(5);
        for t in [0.0, 1.0] {
            let (p, g) = at(t);
            path.remember(&p, &g);
        }
        path.remember(&position, &f);
        // A Newton correction moves the beads by far less than a step: that solve and the one
        // after it start within the correction's share of the forces' change.
        position[2].x += 1e-9;
        let mut start = vec![0.0; 6];
        path.start(&position, &mut start);
        assert!(start.iter().zip(&f).all(|(s, f)| (s - f).abs() < 1e-7));
        path.remember(&position, &f);
        assert_eq!(path.past.len(), 2, "an iterate at the same configuration does not join the past");
    }

    #[test]
    fn a_straight_path_extrapolates_along_its_line() {
        // Positions on a line (every past difference parallel), forces linear in t.
        let line = |t: f64| -> (Vec<Vec3>, Vec<f64>) { ((0..3).map(|k| Vec3::new(k as f64 + t, 0.0, 0.0)).collect(), vec![2.0 * t, 1.0 - t]) };
        let mut path = Path::new(3);
        for t in [0.0, 0.4, 1.0, 1.5] {
            let (p, f) = line(t);
            path.remember(&p, &f);
        }
        let mut start = vec![0.0; 2];
        path.start(&line(2.2).0, &mut start);
        assert!((start[0] - 4.4).abs() < 1e-12 && (start[1] + 1.2).abs() < 1e-12, "{start:?}");
    }
}
