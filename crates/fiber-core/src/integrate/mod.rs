//! Time integration of ẏ = f(y). A [`Stepper`] advances the state by one step (fixed, or chosen
//! by an error estimate when a tolerance is set), renormalises the Euler parameters, counts its
//! work, and refuses a step it cannot follow with the step and time in the error.
//!
//! Methods: explicit Runge–Kutta ([`explicit`]: Euler, Heun, RK4, Bogacki–Shampine 3(2)) and
//! linearly implicit Rosenbrock-W methods for stiff fibers ([`rosenbrock`]: ROS2, ROS34PW2). After
//! each step the stepper offers an [`Interpolant`] of it (the crossings are located on it).
//!
//! Layer: above [`crate::model`], which is all a method sees of the problem (rates, the solve
//! with Z + γhK, the error norm, the wall check); no method names a solver.

mod bdf;
mod explicit;
mod rosenbrock;

use crate::error::{Error, Result};
use crate::model::Model;
use crate::params::Integrator;
use crate::physics::geometry::renormalize;
use crate::solve::Unconverged;
use serde::Serialize;

impl Integrator {
    /// Order of the solution.
    pub fn order(self) -> u32 {
        match self {
            Integrator::Euler => 1,
            Integrator::Heun | Integrator::Ros2 => 2,
            Integrator::Bs32 | Integrator::Ros34pw2 => 3,
            Integrator::Rk4 => 4,
            // The highest; the order varies from 1 with the step.
            Integrator::Bdf => bdf::MAX_ORDER as u32,
            Integrator::Auto => unreachable!("`auto` is resolved to a method when the run is validated"),
        }
    }
    /// Whether the method has an embedded error estimate (so `tol` can choose its steps).
    pub fn has_error_estimate(self) -> bool {
        matches!(self, Integrator::Bs32 | Integrator::Ros2 | Integrator::Ros34pw2 | Integrator::Bdf)
    }
    /// Whether the joints' stiffness is taken implicitly (the step is not bound by it).
    pub fn is_stiffness_aware(self) -> bool {
        matches!(self, Integrator::Ros2 | Integrator::Ros34pw2 | Integrator::Bdf)
    }
    /// Whether it must have `tol` (its whole point is adaptivity).
    pub fn needs_tolerance(self) -> bool {
        matches!(self, Integrator::Bs32 | Integrator::Bdf)
    }
}

/// Work counters of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct StepStats {
    /// Accepted steps.
    pub steps: u64,
    /// Steps tried and rejected by the error estimate.
    pub rejected: u64,
    /// Solves of Z ω = t and factorisations of a stiffness-aware method's matrix: `evaluations` +
    /// `factorizations`, the cost of a run.
    pub solves: u64,
    /// Evaluations of the rates (each one solve of Z ω = t).
    pub evaluations: u64,
    /// Factorisations of Z + γhK (Rosenbrock stages, the BDF Newton matrix).
    pub factorizations: u64,
    /// Newton iterations (BDF; 0 for the other methods).
    pub newton_iterations: u64,
    /// Conjugate-gradient iterations (`solver` = krylov: one product M x each; 0 otherwise).
    pub krylov_iterations: u64,
    /// Factorisations of that solver's preconditioner (the interacting chain's G).
    pub preconditioner_factorizations: u64,
}

/// Largest rotation (radians) a joint may make in one step. Far above what an accurate step does
/// (|Ω|·dt ≲ 0.02 in the paper's runs) and far below the O(1) rotations of an unstable one.
pub const MAX_JOINT_ROTATION_PER_STEP: f64 = 0.25;

/// Consecutive steps of growing, sign-alternating change in the joint rates after which a fixed
/// explicit step is declared unstable. Above its stability limit an explicit method amplifies the
/// fastest elastic mode by |R(−ρ dt)| > 1 each step with alternating sign; a resolved solution
/// changes smoothly (successive changes point the same way), and a stable oscillation decays.
const GROWING_ALTERNATIONS: u32 = 8;

/// Changes in the joint rates below this fraction of the whole rate, or turning a joint by less
/// than `ROUND_OFF_ROTATION` radians per step, are round-off, not a mode.
const ROUND_OFF: f64 = 1e-10;
const ROUND_OFF_ROTATION: f64 = 1e-12;

/// Smallest step an adaptive run may take, relative to 1 + t.
const MIN_STEP: f64 = 1e-12;

/// Watches the rate at the start of each fixed explicit step for the signature of instability.
struct InstabilityWatch {
    previous_rate: Vec<f64>,
    previous_change: Vec<f64>,
    growing_alternations: u32,
    started: bool,
}

impl InstabilityWatch {
    fn new(len: usize) -> Self {
        InstabilityWatch { previous_rate: vec![0.0; len], previous_change: vec![0.0; len], growing_alternations: 0, started: false }
    }

    fn check(&mut self, rate: &[f64], n: usize, dt: f64, step: u64, t: f64) -> Result<()> {
        if self.started {
            let (mut change2, mut previous2, mut dot) = (0.0, 0.0, 0.0);
            let joints = 4..4 * n;
            for ((r, previous_rate), previous_change) in
                rate[joints.clone()].iter().zip(&self.previous_rate[joints.clone()]).zip(&mut self.previous_change[joints])
            {
                let d = r - previous_rate;
                change2 += d * d;
                previous2 += *previous_change * *previous_change;
                dot += d * *previous_change;
                *previous_change = d;
            }
            let scale = rate.iter().map(|r| r * r).sum::<f64>().sqrt();
            let floor = ROUND_OFF * scale + ROUND_OFF_ROTATION / dt;
            let oscillating = dot < 0.0 && change2 > previous2 && change2 > floor * floor;
            self.growing_alternations = if oscillating { self.growing_alternations + 1 } else { 0 };
            if self.growing_alternations >= GROWING_ALTERNATIONS {
                let norm = |b: usize| self.previous_change[4 * b..4 * b + 4].iter().map(|c| c * c).sum::<f64>();
                let joint = (1..n).max_by(|&a, &b| norm(a).total_cmp(&norm(b))).unwrap_or(1);
                let rotation = joint_rotation(rate, joint, dt);
                return Err(Error::Unstable { step, t, joint: joint - 1, rotation, growth: (change2 / previous2).sqrt(), dt });
            }
        }
        self.started = true;
        self.previous_rate.copy_from_slice(rate);
        Ok(())
    }
}

/// Rotation of joint `b − 1` (bead b relative to b−1) in one step: |q̇| = |Ω|/2 for a unit quaternion.
fn joint_rotation(rate: &[f64], b: usize, dt: f64) -> f64 {
    2.0 * dt * rate[4 * b..4 * b + 4].iter().map(|c| c * c).sum::<f64>().sqrt()
}

/// Refuse a non-finite rate and a joint rotation no step can follow.
fn check_rate(rate: &[f64], n: usize, dt: f64, step: u64, t: f64) -> Result<()> {
    if rate.iter().any(|r| !r.is_finite()) {
        return Err(Error::NonFinite { step, t, what: "the solution of Z ω = t" });
    }
    for b in 1..n {
        let rotation = joint_rotation(rate, b, dt);
        if rotation > MAX_JOINT_ROTATION_PER_STEP {
            return Err(Error::Unstable { step, t, joint: b - 1, rotation, growth: f64::NAN, dt });
        }
    }
    Ok(())
}

/// `stage` = y + h Σ_j a_j k_j over the nonzero a_j: where a stage of an explicit Runge–Kutta or a
/// Rosenbrock method evaluates the rates.
fn stage_state(stage: &mut [f64], y: &[f64], h: f64, a: &[f64], k: &[Vec<f64>]) {
    stage.copy_from_slice(y);
    for (a, k) in a.iter().zip(k) {
        if *a != 0.0 {
            for (s, k) in stage.iter_mut().zip(k) {
                *s += h * a * k;
            }
        }
    }
}

/// The next step size from an error norm (≤ 1 accepted) for an estimate of order `p` (local error
/// O(h^{p+1})): the classic controller with safety 0.9, growth at most 5×, shrink at most 5×.
fn next_step(h: f64, norm: f64, p: u32) -> f64 {
    let factor = if norm == 0.0 { 5.0 } else { 0.9 * norm.powf(-1.0 / (p as f64 + 1.0)) };
    h * factor.clamp(0.2, 5.0)
}

/// Advances a state, holding the integrator's scratch vectors.
pub struct Stepper {
    /// The method.
    pub integrator: Integrator,
    /// The current step size (the fixed one, or the adaptive one to try next).
    pub dt: f64,
    /// Tolerance of the error norm ([`Model::error_norm`]); `None`: fixed steps.
    pub tol: Option<f64>,
    method: Method,
    /// The state the last accepted step started from, and (explicit methods) its rate.
    start: Vec<f64>,
    start_rate: Vec<f64>,
    /// Length of the last accepted step, as the difference of its end times; `None` before one.
    last_step: Option<f64>,
    /// Work done so far.
    pub stats: StepStats,
}

/// A method's scratch.
enum Method {
    /// A one-step method: its steps proposed, checked and accepted by [`Stepper::step`].
    OneStep(Box<OneStep>),
    /// Variable-order BDF, which keeps its own history and accepts its own steps.
    Bdf(Box<bdf::Bdf>),
}

/// A one-step method's scratch.
enum OneStep {
    /// An explicit Runge–Kutta tableau; fixed steps watch for the signature of instability.
    Explicit {
        tableau: &'static explicit::Tableau,
        work: explicit::Work,
        watch: Option<InstabilityWatch>,
    },
    Rosenbrock {
        tableau: &'static rosenbrock::Tableau,
        work: rosenbrock::Work,
    },
}

impl OneStep {
    /// The state the last step proposed, and its local error estimate (valid when adaptive).
    fn proposal(&self) -> (&[f64], &[f64]) {
        match self {
            OneStep::Rosenbrock { work, .. } => (work.proposal(), work.error()),
            OneStep::Explicit { work, .. } => (work.proposal(), work.error()),
        }
    }

    /// Take the proposed state as the new one, its Euler parameters renormalised.
    fn accept(&mut self, y: &mut [f64], n: usize) {
        match self {
            OneStep::Rosenbrock { work, .. } => y.copy_from_slice(work.proposal()),
            OneStep::Explicit { work, .. } => work.accept(y),
        }
        renormalize(y, n);
    }
}

/// The model's work counters into `stats`.
fn count(stats: &mut StepStats, model: &Model) {
    stats.solves = model.solves();
    stats.factorizations = model.factorizations();
    stats.evaluations = model.evaluations();
    let krylov = model.krylov_work();
    (stats.krylov_iterations, stats.preconditioner_factorizations) = (krylov.iterations, krylov.factorizations);
}

/// The trajectory through the last accepted step, between its two end states.
pub struct Interpolant<'a>(Through<'a>);

enum Through<'a> {
    /// The cubic Hermite interpolant of the ends' states and rates (error O(h⁴)).
    Hermite { y0: &'a [f64], f0: &'a [f64], y1: &'a [f64], f1: &'a [f64], h: f64 },
    /// The method's own dense output from its stages.
    Stages { tableau: &'static rosenbrock::Tableau, y0: &'a [f64], k: &'a [Vec<f64>], h: f64 },
    /// BDF's interpolating polynomial through its last states.
    Polynomial(&'a bdf::Bdf),
}

impl Interpolant<'_> {
    /// The state at fraction `s` ∈ [0, 1] of the step, into `out` (Euler parameters not normalised).
    pub fn state_at(&self, s: f64, out: &mut [f64]) {
        match self.0 {
            Through::Hermite { y0, f0, y1, f1, h } => {
                let (s2, s3) = (s * s, s * s * s);
                let (h00, h10, h01, h11) = (2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, 3.0 * s2 - 2.0 * s3, s3 - s2);
                for i in 0..out.len() {
                    out[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i];
                }
            }
            Through::Stages { tableau, y0, k, h } => rosenbrock::dense_state(tableau, y0, h, k, s, out),
            Through::Polynomial(bdf) => bdf.state_at(s, out),
        }
    }
}

impl Stepper {
    /// A stepper of `integrator` from step `dt`, adaptive with `tol`, for states of `state_len`.
    pub fn new(integrator: Integrator, dt: f64, tol: Option<f64>, state_len: usize) -> Self {
        let method = match integrator {
            Integrator::Ros2 => Method::OneStep(Box::new(OneStep::Rosenbrock { tableau: &rosenbrock::ROS2, work: rosenbrock::Work::new(state_len) })),
            Integrator::Ros34pw2 => Method::OneStep(Box::new(OneStep::Rosenbrock { tableau: &rosenbrock::ROS34PW2, work: rosenbrock::Work::new(state_len) })),
            Integrator::Bdf => Method::Bdf(Box::new(bdf::Bdf::adaptive(dt, tol.expect("bdf runs with `tol` (checked when the run is validated)"), state_len))),
            Integrator::Auto => unreachable!("`auto` is resolved to a method when the run is validated"),
            explicit => Method::OneStep(Box::new(OneStep::Explicit {
                tableau: explicit::tableau(explicit),
                work: explicit::Work::new(state_len),
                watch: tol.is_none().then(|| InstabilityWatch::new(state_len)),
            })),
        };
        Stepper { integrator, dt, tol, method, start: vec![0.0; state_len], start_rate: vec![0.0; state_len], last_step: None, stats: StepStats::default() }
    }

    /// A stepper that takes the steps it is given (`dt`, set before each), with neither error
    /// control nor the fixed-step instability watch: the twin of a Lyapunov estimate, which steps
    /// exactly as its reference did so that their truncation errors cancel in the separation.
    pub fn follower(integrator: Integrator, state_len: usize) -> Self {
        let mut stepper = Stepper::new(integrator, 0.0, None, state_len);
        if let Method::OneStep(one_step) = &mut stepper.method {
            if let OneStep::Explicit { watch, .. } = one_step.as_mut() {
                *watch = None;
            }
        }
        stepper
    }

    /// The trajectory through the last accepted step, which ended at `y`, if the method can
    /// interpolate it: explicit methods by their rates at both ends (the one at `y` is the next
    /// step's first stage, or its first-same-as-last stage), ROS34PW2 by its dense output. `None`
    /// before the first step and for ROS2 (observers then interpolate linearly).
    pub fn interpolant<'a>(&'a mut self, model: &mut Model, y: &'a [f64]) -> Option<Interpolant<'a>> {
        let h = self.last_step?;
        match &mut self.method {
            Method::OneStep(one_step) => match one_step.as_mut() {
                OneStep::Explicit { work, .. } => {
                    work.ensure_rate(model, y);
                    Some(Interpolant(Through::Hermite { y0: &self.start, f0: &self.start_rate, y1: y, f1: work.rate(), h }))
                }
                OneStep::Rosenbrock { tableau, work } => {
                    rosenbrock::has_dense_output(tableau).then(|| Interpolant(Through::Stages { tableau, y0: &self.start, k: work.stages(), h }))
                }
            },
            Method::Bdf(bdf) => Some(Interpolant(Through::Polynomial(bdf))),
        }
    }

    /// Advance `y` from `t` by one accepted step; on success `t` is the new time. A step that
    /// fails after a solve did not converge fails with that reason, whatever its NaN became in the
    /// method; one that recovered from it (an adaptive step retried smaller) owes none.
    pub fn step(&mut self, model: &mut Model, t: &mut f64, y: &mut [f64]) -> Result<()> {
        let (step, t0) = (self.stats.steps + 1, *t);
        model.clear_solve_failure();
        let stepped = self.try_step(model, t, y);
        match (stepped, model.solve_failure()) {
            (Err(_), Some(Unconverged { iterations, residual, tolerance })) => Err(Error::Unconverged { step, t: t0, iterations, residual, tolerance }),
            (stepped, _) => stepped,
        }
    }

    fn try_step(&mut self, model: &mut Model, t: &mut f64, y: &mut [f64]) -> Result<()> {
        let n = model.n_beads();
        let t0 = *t;
        let method = match &mut self.method {
            Method::Bdf(bdf) => {
                let stepped = bdf.step(model, t, y, &mut self.stats);
                self.dt = bdf.h;
                count(&mut self.stats, model);
                self.stats.newton_iterations = bdf.iterations;
                self.last_step = Some(*t - t0);
                return stepped;
            }
            Method::OneStep(method) => method.as_mut(),
        };
        self.start.copy_from_slice(y);
        loop {
            let step = self.stats.steps + 1;
            let h = self.dt;
            let norm = match method {
                OneStep::Rosenbrock { tableau, work } => {
                    work.step(model, y, h, tableau, self.tol.is_some());
                    // A stiff mode relaxes in one step (L-stability): only a non-finite step is refused.
                    if work.proposal().iter().any(|x| !x.is_finite()) {
                        return Err(Error::NonFinite { step, t: *t, what: "the Rosenbrock step" });
                    }
                    self.tol.map(|tol| model.error_norm(work.error(), y, tol))
                }
                OneStep::Explicit { tableau, work, watch } => {
                    work.ensure_rate(model, y);
                    check_rate(work.rate(), n, h, step, *t)?;
                    if let Some(watch) = watch {
                        watch.check(work.rate(), n, h, step, *t)?;
                    }
                    self.start_rate.copy_from_slice(work.rate());
                    work.step(model, y, h, tableau, self.tol.is_some());
                    self.tol.map(|tol| model.error_norm(work.error(), y, tol))
                }
            };
            count(&mut self.stats, model);
            let (proposal, err) = method.proposal();
            // Near a wall a proposal must keep every bead centre on the fluid's side, and for an
            // adaptive step the beads' gaps are part of the error, relative to themselves.
            let gap_error = match model.wall_check(proposal, norm.map(|_| err)) {
                Ok(gap_error) => gap_error,
                Err((bead, distance)) if self.tol.is_none() => return Err(Error::ThroughWall { step, t: *t, bead, distance, dt: h }),
                Err(_) => {
                    // Not a state of the model: retry smaller.
                    self.dt = 0.25 * h;
                    self.stats.rejected += 1;
                    if self.dt < MIN_STEP * (1.0 + t.abs()) {
                        return Err(Error::StepTooSmall { step, t: *t, dt: self.dt });
                    }
                    continue;
                }
            };
            let norm = norm.zip(self.tol).map(|(norm, tol)| norm.max(gap_error / tol));
            let Some(norm) = norm else {
                method.accept(y, n);
                self.stats.steps += 1;
                *t += h;
                self.last_step = Some(*t - t0);
                return Ok(());
            };
            // The embedded solution is one order lower.
            let p = self.integrator.order() - 1;
            if !norm.is_finite() {
                return Err(Error::NonFinite { step, t: *t, what: "the local error estimate" });
            }
            self.dt = next_step(h, norm, p);
            if norm <= 1.0 {
                method.accept(y, n);
                self.stats.steps += 1;
                *t += h;
                self.last_step = Some(*t - t0);
                return Ok(());
            }
            self.stats.rejected += 1;
            if self.dt < MIN_STEP * (1.0 + t.abs()) {
                return Err(Error::StepTooSmall { step, t: *t, dt: self.dt });
            }
        }
    }
}

/// Fixed-step, fixed-order BDF-k (`ndf`: NDF-k) from the k + 1 states y_{n−k} … y_n at spacing
/// `h` (oldest first), `steps` steps, each Newton iteration taken to round-off: the state at the
/// end. For measuring the formula's order; runs use [`Integrator::Bdf`].
pub fn fixed_order_bdf(model: &mut Model, history: &[Vec<f64>], h: f64, steps: usize, ndf: bool) -> Result<Vec<f64>> {
    let mut bdf = bdf::Bdf::fixed(h, history, ndf);
    let (mut t, mut y, mut stats) = (0.0, history[history.len() - 1].clone(), StepStats::default());
    for _ in 0..steps {
        bdf.step(model, &mut t, &mut y, &mut stats)?;
    }
    Ok(y)
}
