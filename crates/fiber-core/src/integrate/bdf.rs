//! Variable-order (1–5), variable-step backward differentiation: the NDF variant of Shampine &
//! Reichelt (1997) in the difference form of SciPy's `BDF` (quasi-constant step size: the history
//! is rescaled when the step changes), with the Newton matrix and the refresh rules of CVODE.
//!
//! The history is the backward differences D_j = ∇^j y_n (j ≤ k + 2) of the interpolating
//! polynomial through the last k + 1 accepted states at spacing h. A step predicts
//! y⁽⁰⁾ = Σ_{j≤k} D_j and solves the implicit formula for the correction d = y_{n+1} − y⁽⁰⁾:
//!
//!   d − c f(y⁽⁰⁾ + d) + ψ = 0,   c = h/α_k,   ψ = Σ_{j=1..k} γ_j D_j / α_k,
//!
//! with γ_j = Σ_{i≤j} 1/i and α_k = (1 − κ_k) γ_k (κ_k the NDF's, 0 for plain BDF), by a
//! simplified Newton iteration whose matrix W = I − c A takes for A the joints' stiffness alone,
//! the Jacobian the Rosenbrock-W methods use ([`Model::shifted_rates`], factored at one state and
//! kept over many steps; as in CVODE, a refactorisation for a new c keeps the Jacobian where the
//! model keeps one, the interacting chain's mobility, until it is old or failed). An approximate A
//! changes how many iterations a step takes, not the
//! order: the method is the implicit formula, and the iteration only has to converge to it. The
//! local error is (κ_k γ_k + 1/(k+1)) d; after k + 1 steps at one order the neighbouring orders'
//! errors (from D_k and D_{k+2}) choose the next order and step.
//!
//! Euler parameters: the history holds them as the formula makes them (unnormalised), and every
//! evaluation, the Newton matrix and the state handed back read them normalised. The rates of a
//! unit quaternion are tangent to the sphere, so the exact flow keeps |q| and the formula moves it
//! only by its truncation error; projecting the history instead would change the polynomial the
//! next step extrapolates and interpolates, breaking the method's order.

use super::{StepStats, MIN_STEP};
use crate::error::{Error, Result};
use crate::model::Model;
use crate::physics::geometry::renormalize;

/// Highest order.
pub(crate) const MAX_ORDER: usize = 5;
/// Rows of the difference array: D_0 … D_{k+2} at the highest order.
const ROWS: usize = MAX_ORDER + 3;
/// The NDF's κ_k (Shampine & Reichelt, Table 1; order 5 is plain BDF, where the NDF loses stability).
const NDF_KAPPA: [f64; MAX_ORDER + 1] = [0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0];
/// Newton iterations a step may take before it is retried (CVODE's maxcor is 3, SciPy's 4).
const NEWTON_MAX_ITERATIONS: usize = 4;
/// Newton converges when the remaining correction is below this fraction of the tolerance.
const NEWTON_TOL: f64 = 0.03;
/// With fixed steps (measuring the formula's order) Newton is taken to round-off (radians).
const FIXED_NEWTON_TOL: f64 = 1e-13;
const FIXED_NEWTON_MAX_ITERATIONS: usize = 40;
/// The iteration diverges when a correction exceeds this multiple of the one before (CVODE's RDIV).
const NEWTON_DIVERGENCE: f64 = 2.0;
/// Step changes: at most ×10 up, ×0.2 down after an error-test failure (SciPy's), ×0.25 after a
/// Newton failure with a fresh matrix (CVODE's ETACF); an increase below ×1.2 is not worth the
/// change of history and matrix.
const MAX_FACTOR: f64 = 10.0;
const MIN_FACTOR: f64 = 0.2;
const NEWTON_FAILURE_FACTOR: f64 = 0.25;
const MIN_INCREASE: f64 = 1.2;
/// The Newton matrix is refactored when c has moved by more than this fraction since it was
/// factored (CVODE's DGMAX), or after this many steps (CVODE's MSBP), or when the iteration fails.
const MAX_C_CHANGE: f64 = 0.3;
const MAX_STEPS_PER_FACTOR: u32 = 20;
/// A refactorisation keeps the Jacobian A (where the model keeps one: the interacting chain's
/// mobility) until it is this many steps old, or a Newton iteration with it failed (CVODE's rule;
/// its MSBJ is 51: on the pole-vault at N = 60, 20, 51 and 100 took the same time, and 20 keeps
/// the steps of a Jacobian formed at every refactorisation, docs/hydrodynamics.md).
const MAX_STEPS_PER_JACOBIAN: u32 = 20;

/// Whether the variable-order method uses the NDF's κ or plain BDF.
const USE_NDF: bool = true;

/// The method's coefficients, per order k.
struct Coefficients {
    gamma: [f64; MAX_ORDER + 1],
    alpha: [f64; MAX_ORDER + 1],
    error: [f64; MAX_ORDER + 1],
}

impl Coefficients {
    fn new(ndf: bool) -> Self {
        let (mut gamma, mut alpha, mut error) = ([0.0; MAX_ORDER + 1], [0.0; MAX_ORDER + 1], [0.0; MAX_ORDER + 1]);
        for k in 0..=MAX_ORDER {
            gamma[k] = (1..=k).map(|i| 1.0 / i as f64).sum();
            let kappa = if ndf { NDF_KAPPA[k] } else { 0.0 };
            alpha[k] = (1.0 - kappa) * gamma[k];
            error[k] = kappa * gamma[k] + 1.0 / (k as f64 + 1.0);
        }
        Coefficients { gamma, alpha, error }
    }
}

/// The matrix R(ρ) of Shampine & Reichelt that re-expresses the differences of a polynomial at
/// spacing h as those at spacing ρh: R_ij = Π_{l=1..i} (l − 1 − ρ j)/l.
fn rescaling(order: usize, factor: f64) -> [[f64; MAX_ORDER + 1]; MAX_ORDER + 1] {
    std::array::from_fn(|i| {
        std::array::from_fn(|j| match (i, j) {
            (_, j) if j > order => 0.0,
            (0, _) => 1.0,
            (_, 0) => 0.0,
            _ => (1..=i).map(|l| (l as f64 - 1.0 - factor * j as f64) / l as f64).product(),
        })
    })
}

/// The Newton matrix W = I − c_W A, factored at one state.
struct Newton {
    /// c at the factorisation.
    c: f64,
    /// The (normalised) state it was factored at: the stage correction reads the orientations there.
    at: Vec<f64>,
    /// Steps taken with it, and with its Jacobian.
    steps: u32,
    jacobian_steps: u32,
    /// The last observed contraction of the iteration (CVODE's crate), 1 after a factorisation.
    rate: f64,
}

/// The last accepted step's interpolating polynomial: D_0 … D_k at spacing `h` (the step's
/// length), ending at `t`.
struct Dense {
    d: Vec<Vec<f64>>,
    order: usize,
    h: f64,
    t: f64,
}

/// How the steps are chosen.
#[derive(Clone, Copy, PartialEq)]
enum Control {
    /// By the local error against a tolerance, the order by its neighbours'.
    Adaptive(f64),
    /// Fixed step and order, Newton converged to round-off: for measuring the formula's order.
    Fixed,
}

/// A BDF integration's history and scratch.
pub(crate) struct Bdf {
    coefficients: Coefficients,
    control: Control,
    /// D_0 … D_{MAX_ORDER+2}.
    d: Vec<Vec<f64>>,
    order: usize,
    /// The step the differences are spaced at: the next one to try.
    pub(crate) h: f64,
    /// Steps accepted at this order and step since either changed.
    equal_steps: usize,
    newton: Option<Newton>,
    /// The state last handed back (normalised): a different one restarts the history.
    handed: Vec<f64>,
    started: bool,
    dense: Dense,
    // Scratch.
    predicted: Vec<f64>,
    psi: Vec<f64>,
    y: Vec<f64>,
    correction: Vec<f64>,
    unit: Vec<f64>,
    rate: Vec<f64>,
    delta: Vec<f64>,
    error: Vec<f64>,
    /// Newton iterations so far (the model counts the factorisations).
    pub(crate) iterations: u64,
}

impl Bdf {
    /// Variable order and step from step `h`, with the error against `tol`.
    pub(crate) fn adaptive(h: f64, tol: f64, len: usize) -> Self {
        Bdf::new(h, Control::Adaptive(tol), len, USE_NDF)
    }

    /// Fixed step `h` and order k from the states y_{n−k} … y_n at spacing h (`history`, oldest
    /// first), plain BDF-k or NDF-k.
    pub(crate) fn fixed(h: f64, history: &[Vec<f64>], ndf: bool) -> Self {
        let k = history.len() - 1;
        assert!((1..=MAX_ORDER).contains(&k), "BDF orders are 1 to {MAX_ORDER}");
        let mut bdf = Bdf::new(h, Control::Fixed, history[0].len(), ndf);
        // ∇^j y_n is the newest of the history differenced j times.
        let mut rows = history.to_vec();
        for j in 0..=k {
            bdf.d[j].copy_from_slice(rows.last().expect("a difference left"));
            rows = rows.windows(2).map(|w| w[1].iter().zip(&w[0]).map(|(a, b)| a - b).collect()).collect();
        }
        bdf.order = k;
        bdf.started = true;
        bdf.handed.copy_from_slice(&history[k]);
        bdf
    }

    fn new(h: f64, control: Control, len: usize, ndf: bool) -> Self {
        let zero = vec![0.0; len];
        Bdf {
            coefficients: Coefficients::new(ndf),
            control,
            d: vec![zero.clone(); ROWS],
            order: 1,
            h,
            equal_steps: 0,
            newton: None,
            handed: zero.clone(),
            started: false,
            dense: Dense { d: vec![zero.clone(); MAX_ORDER + 1], order: 1, h, t: 0.0 },
            predicted: zero.clone(),
            psi: zero.clone(),
            y: zero.clone(),
            correction: zero.clone(),
            unit: zero.clone(),
            rate: zero.clone(),
            delta: zero.clone(),
            error: zero,
            iterations: 0,
        }
    }

    /// The rates at `y` read with unit Euler parameters (`unit` is scratch for them).
    fn evaluate(model: &mut Model, unit: &mut [f64], y: &[f64], rate: &mut [f64]) {
        normalised(unit, y, model.n_beads());
        model.rates(unit, rate);
    }

    /// Start a history at `y`: order 1, D_1 = h f(y).
    fn start(&mut self, model: &mut Model, y: &[f64]) {
        self.d[0].copy_from_slice(y);
        normalised(&mut self.handed, y, model.n_beads());
        Bdf::evaluate(model, &mut self.unit, y, &mut self.rate);
        for (d, f) in self.d[1].iter_mut().zip(&self.rate) {
            *d = self.h * f;
        }
        self.order = 1;
        self.equal_steps = 0;
        self.started = true;
    }

    /// Re-express the history at step `factor`·h.
    fn rescale(&mut self, factor: f64) {
        let k = self.order;
        let r = rescaling(k, factor);
        let u = rescaling(k, 1.0);
        // D ← (R U)ᵀ D over rows 0..=k.
        let ru: [[f64; MAX_ORDER + 1]; MAX_ORDER + 1] = std::array::from_fn(|i| std::array::from_fn(|j| (0..=k).map(|l| r[i][l] * u[l][j]).sum()));
        for c in 0..self.d[0].len() {
            let old: [f64; MAX_ORDER + 1] = std::array::from_fn(|i| if i <= k { self.d[i][c] } else { 0.0 });
            for (j, row) in self.d.iter_mut().enumerate().take(k + 1) {
                row[c] = (0..=k).map(|i| ru[i][j] * old[i]).sum();
            }
        }
        self.h *= factor;
        self.equal_steps = 0;
    }

    /// Factor W = I − c A at the last accepted state (a state of the model, where the prediction
    /// of a first step far beyond 1/ρ need not be one), A evaluated there unless `reuse` and the
    /// model keeps the one it last formed; whether A is this state's.
    fn factor(&mut self, model: &mut Model, c: f64, reuse: bool) -> bool {
        let (mut at, jacobian_steps) = self.newton.take().map_or((Vec::new(), 0), |n| (n.at, n.jacobian_steps));
        at.clear();
        at.extend_from_slice(&self.handed);
        let current = model.factor_shifted(&at, c, reuse);
        let jacobian_steps = if current { 0 } else { jacobian_steps };
        self.newton = Some(Newton { c, at, steps: 0, jacobian_steps, rate: 1.0 });
        current
    }

    /// The Newton iteration from the prediction for the correction `self.correction`, with the
    /// current matrix; whether it converged, and the iterations it took.
    fn iterate(&mut self, model: &mut Model, c: f64) -> (bool, usize) {
        let newton = self.newton.as_mut().expect("a Newton matrix is factored before the iteration");
        // The norm's scale, the target in it, the iterations allowed.
        let (tol, target, max_iterations) = match self.control {
            Control::Adaptive(tol) => (tol, NEWTON_TOL, NEWTON_MAX_ITERATIONS),
            Control::Fixed => (1.0, FIXED_NEWTON_TOL, FIXED_NEWTON_MAX_ITERATIONS),
        };
        // A stale matrix scales the stiff modes' corrections by c/c_W: 2/(1 + c/c_W) balances
        // them against the others' (CVODE).
        let ratio = c / newton.c;
        let scale = if ratio == 1.0 { 1.0 } else { 2.0 / (1.0 + ratio) };
        self.y.copy_from_slice(&self.predicted);
        self.correction.iter_mut().for_each(|d| *d = 0.0);
        let mut previous = f64::NAN;
        for k in 0..max_iterations {
            Bdf::evaluate(model, &mut self.unit, &self.y, &mut self.rate);
            self.iterations += 1;
            if self.rate.iter().any(|f| !f.is_finite()) {
                return (false, k + 1);
            }
            for (((delta, f), psi), d) in self.delta.iter_mut().zip(&self.rate).zip(&self.psi).zip(&self.correction) {
                *delta = c * f - psi - d;
            }
            model.shifted_correction(&newton.at, &mut self.delta);
            if scale != 1.0 {
                self.delta.iter_mut().for_each(|x| *x *= scale);
            }
            let size = model.error_norm(&self.delta, &self.y, tol);
            if k > 0 {
                newton.rate = size / previous;
                if size > NEWTON_DIVERGENCE * previous {
                    return (false, k + 1);
                }
            }
            for ((y, d), delta) in self.y.iter_mut().zip(&mut self.correction).zip(&self.delta) {
                *y += delta;
                *d += delta;
            }
            if !size.is_finite() {
                return (false, k + 1);
            }
            // The first correction is judged by the last step's contraction (CVODE's crate), so a
            // step can converge in one iteration; measuring the formula's order, never.
            let judged = k > 0 || self.control != Control::Fixed;
            if size == 0.0 || (judged && size * newton.rate.min(1.0) <= target) {
                return (true, k + 1);
            }
            previous = size;
        }
        (false, max_iterations)
    }

    /// Advance `y` from `t` by one accepted step; `y` is handed back normalised.
    pub(crate) fn step(&mut self, model: &mut Model, t: &mut f64, y: &mut [f64], stats: &mut StepStats) -> Result<()> {
        if !self.started || y != self.handed.as_slice() {
            self.start(model, y);
        }
        let (step, t0) = (stats.steps + 1, *t);
        let (safety, size) = loop {
            let h = self.h;
            if h < MIN_STEP * (1.0 + t0.abs()) {
                return Err(Error::StepTooSmall { step, t: t0, dt: h });
            }
            let k = self.order;
            let co = &self.coefficients;
            for c in 0..self.predicted.len() {
                let (mut predicted, mut psi) = (0.0, 0.0);
                for j in 0..=k {
                    predicted += self.d[j][c];
                    psi += co.gamma[j] * self.d[j][c];
                }
                self.predicted[c] = predicted;
                self.psi[c] = psi / co.alpha[k];
            }
            let c = h / co.alpha[k];
            let stale = |n: &Newton| (c / n.c - 1.0).abs() > MAX_C_CHANGE || n.steps >= MAX_STEPS_PER_FACTOR;
            // Whether the matrix was factored at this step, and with a fresh Jacobian.
            let (mut fresh, mut current) = (false, false);
            if self.newton.as_ref().is_none_or(stale) {
                let reuse = self.newton.as_ref().is_some_and(|n| n.jacobian_steps < MAX_STEPS_PER_JACOBIAN);
                current = self.factor(model, c, reuse);
                fresh = true;
            }
            let (converged, iterations) = loop {
                let (converged, iterations) = self.iterate(model, c);
                if converged || (fresh && current) {
                    break (converged, iterations);
                }
                // A stale matrix failed: refactor from a fresh Jacobian and try again.
                self.factor(model, c, false);
                (fresh, current) = (true, true);
            };
            if !converged {
                if self.control == Control::Fixed {
                    return Err(Error::NonFinite { step, t: t0, what: "the BDF Newton iteration (did not converge)" });
                }
                stats.rejected += 1;
                self.rescale(NEWTON_FAILURE_FACTOR);
                continue;
            }
            // SciPy's safety: fewer iterations, a bolder step.
            let safety = 0.9 * (2 * NEWTON_MAX_ITERATIONS + 1) as f64 / (2 * NEWTON_MAX_ITERATIONS + iterations) as f64;
            let error_constant = self.coefficients.error[k];
            for (e, d) in self.error.iter_mut().zip(&self.correction) {
                *e = error_constant * d;
            }
            normalised(&mut self.unit, &self.y, model.n_beads());
            let Control::Adaptive(tol) = self.control else {
                if let Err((bead, distance)) = model.wall_check(&self.unit, None) {
                    return Err(Error::ThroughWall { step, t: t0, bead, distance, dt: h });
                }
                break (safety, 0.0);
            };
            // Near a wall a step must keep every bead on the fluid's side, and the beads' gaps are
            // part of the error, relative to themselves.
            let gap_error = match model.wall_check(&self.unit, Some(&self.error)) {
                Ok(gap_error) => gap_error,
                Err(_) => {
                    stats.rejected += 1;
                    self.rescale(NEWTON_FAILURE_FACTOR);
                    continue;
                }
            };
            let size = model.error_norm(&self.error, &self.y, tol).max(gap_error / tol);
            if !size.is_finite() {
                return Err(Error::NonFinite { step, t: t0, what: "the local error estimate" });
            }
            if size > 1.0 {
                stats.rejected += 1;
                self.rescale((safety * size.powf(-1.0 / (k as f64 + 1.0))).max(MIN_FACTOR));
                continue;
            }
            break (safety, size);
        };
        // Accepted: D_{k+2} = d − D_{k+1}, D_{k+1} = d, then D_j += D_{j+1} downwards.
        let k = self.order;
        for (c, d) in self.correction.iter().enumerate() {
            self.d[k + 2][c] = d - self.d[k + 1][c];
            self.d[k + 1][c] = *d;
            for j in (0..=k).rev() {
                self.d[j][c] += self.d[j + 1][c];
            }
        }
        *t = t0 + self.h;
        for (row, d) in self.dense.d.iter_mut().zip(&self.d).take(k + 1) {
            row.copy_from_slice(d);
        }
        (self.dense.order, self.dense.h, self.dense.t) = (k, self.h, *t);
        normalised(y, &self.d[0], model.n_beads());
        self.handed.copy_from_slice(y);
        stats.steps += 1;
        if let Some(newton) = &mut self.newton {
            newton.steps += 1;
            newton.jacobian_steps += 1;
        }
        self.equal_steps += 1;
        if let Control::Adaptive(tol) = self.control {
            if self.equal_steps > k {
                self.choose_order_and_step(model, tol, safety, size);
            }
        }
        Ok(())
    }

    /// After k + 1 equal steps: the order among k − 1, k, k + 1 that allows the longest step, and
    /// that step (SciPy's rule).
    fn choose_order_and_step(&mut self, model: &mut Model, tol: f64, safety: f64, size: f64) {
        let k = self.order;
        let error = &self.coefficients.error;
        let mut size_of = |row: usize, constant: f64| {
            let state = scaled_norm(model, &self.d[row], constant, &self.d[0], tol, &mut self.error);
            // Near a wall the gaps' error, as the step's own test takes it.
            let gaps = model.wall_check(&self.handed, Some(&self.error)).map_or(f64::INFINITY, |gaps| gaps / tol);
            state.max(gaps)
        };
        let lower = if k > 1 { size_of(k, error[k - 1]) } else { f64::INFINITY };
        let higher = if k < MAX_ORDER { size_of(k + 2, error[k + 1]) } else { f64::INFINITY };
        let factor_of = |size: f64, order: usize| if size == 0.0 { f64::INFINITY } else { size.powf(-1.0 / (order as f64 + 1.0)) };
        let candidates = [(k - 1, factor_of(lower, k - 1)), (k, factor_of(size, k)), (k + 1, factor_of(higher, k + 1))];
        let (order, best) = candidates.into_iter().fold((k, 0.0), |best, c| if c.1 > best.1 { c } else { best });
        let factor = (safety * best).min(MAX_FACTOR);
        self.order = order;
        if order == k && (1.0..MIN_INCREASE).contains(&factor) {
            self.equal_steps = 0;
            return;
        }
        self.rescale(factor);
    }

    /// The last accepted step's interpolant: the state at fraction `s` of it, into `out`.
    pub(crate) fn state_at(&self, s: f64, out: &mut [f64]) {
        let dense = &self.dense;
        let time = dense.t - dense.h * (1.0 - s);
        out.copy_from_slice(&dense.d[0]);
        // y(t) = D_0 + Σ_{j=1..k} D_j Π_{i<j} (t − t_{n−i}) / ((i + 1) h).
        let mut product = 1.0;
        for j in 1..=dense.order {
            let i = j - 1;
            product *= (time - (dense.t - i as f64 * dense.h)) / ((i as f64 + 1.0) * dense.h);
            for (o, d) in out.iter_mut().zip(&dense.d[j]) {
                *o += product * d;
            }
        }
    }
}

/// The error norm of `constant`·`row` at state `y`, with `scratch` for the product.
fn scaled_norm(model: &Model, row: &[f64], constant: f64, y: &[f64], tol: f64, scratch: &mut [f64]) -> f64 {
    for (e, d) in scratch.iter_mut().zip(row) {
        *e = constant * d;
    }
    model.error_norm(scratch, y, tol)
}

/// `out` = `y` with unit Euler parameters.
fn normalised(out: &mut [f64], y: &[f64], n: usize) {
    out.copy_from_slice(y);
    renormalize(out, n);
}
