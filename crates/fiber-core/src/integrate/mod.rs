//! Time integration of ẏ = f(y). A [`Stepper`] advances the state by one step (fixed, or chosen
//! by an error estimate when a tolerance is set), renormalises the Euler parameters, counts its
//! work, and refuses a step it cannot follow with the step and time in the error.
//!
//! Methods: explicit Runge–Kutta ([`explicit`]: Euler, Heun, RK4, Bogacki–Shampine 3(2)) and a
//! linearly implicit Rosenbrock-W method for stiff fibers ([`rosenbrock`]).
//!
//! Layer: above [`crate::model`], which is all a method sees of the problem (rates, the solve
//! with Z + γhK, the error norm, the wall check); no method names a solver.

mod explicit;
mod rosenbrock;

use crate::error::{Error, Result};
use crate::model::Model;
use crate::params::Integrator;
use crate::physics::geometry::renormalize;
use serde::Serialize;

impl Integrator {
    /// Order of the solution.
    pub fn order(self) -> u32 {
        match self {
            Integrator::Euler => 1,
            Integrator::Heun | Integrator::Ros2 => 2,
            Integrator::Bs32 => 3,
            Integrator::Rk4 => 4,
        }
    }
    /// Whether the method has an embedded error estimate (so `tol` can choose its steps).
    pub fn has_error_estimate(self) -> bool {
        matches!(self, Integrator::Bs32 | Integrator::Ros2)
    }
    /// Whether it must have `tol` (its whole point is adaptivity).
    pub fn needs_tolerance(self) -> bool {
        self == Integrator::Bs32
    }
}

/// Work counters of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct StepStats {
    /// Accepted steps.
    pub steps: u64,
    /// Steps tried and rejected by the error estimate.
    pub rejected: u64,
    /// Solves of Z ω = t (or of the Rosenbrock matrix), i.e. LU factorisations.
    pub solves: u64,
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
    /// Work done so far.
    pub stats: StepStats,
}

/// A method's scratch.
enum Method {
    /// An explicit Runge–Kutta tableau; fixed steps watch for the signature of instability.
    Explicit {
        tableau: &'static explicit::Tableau,
        work: explicit::Work,
        watch: Option<InstabilityWatch>,
    },
    Rosenbrock(rosenbrock::Work),
}

impl Stepper {
    /// A stepper of `integrator` from step `dt`, adaptive with `tol`, for states of `state_len`.
    pub fn new(integrator: Integrator, dt: f64, tol: Option<f64>, state_len: usize) -> Self {
        let method = match explicit::tableau(integrator) {
            Some(tableau) => Method::Explicit { tableau, work: explicit::Work::new(state_len), watch: tol.is_none().then(|| InstabilityWatch::new(state_len)) },
            None => Method::Rosenbrock(rosenbrock::Work::new(state_len)),
        };
        Stepper { integrator, dt, tol, method, stats: StepStats::default() }
    }

    /// ẏ at the current state if the method has it at no extra cost (explicit methods evaluate
    /// it first thing; first-same-as-last methods have it from the previous step). Observers use
    /// it for cubic interpolation between steps.
    pub fn rate_at_state(&mut self, model: &mut Model, y: &[f64]) -> Option<&[f64]> {
        match &mut self.method {
            Method::Explicit { work, .. } => {
                work.ensure_rate(model, y);
                Some(work.rate())
            }
            Method::Rosenbrock(_) => None,
        }
    }

    /// Advance `y` from `t` by one accepted step; on success `t` is the new time.
    pub fn step(&mut self, model: &mut Model, t: &mut f64, y: &mut [f64]) -> Result<()> {
        let n = model.n_beads();
        loop {
            let step = self.stats.steps + 1;
            let h = self.dt;
            let norm = match &mut self.method {
                Method::Rosenbrock(work) => {
                    work.step(model, y, h, self.tol.is_some());
                    check_rate(work.first_rate(), n, h, step, *t)?;
                    self.tol.map(|tol| model.error_norm(work.error(), y, tol))
                }
                Method::Explicit { tableau, work, watch } => {
                    work.ensure_rate(model, y);
                    check_rate(work.rate(), n, h, step, *t)?;
                    if let Some(watch) = watch {
                        watch.check(work.rate(), n, h, step, *t)?;
                    }
                    work.step(model, y, h, tableau, self.tol.is_some());
                    self.tol.map(|tol| model.error_norm(work.error(), y, tol))
                }
            };
            self.stats.solves = model.solves();
            let (proposal, err) = self.proposal();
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
                self.accept(y, n);
                *t += h;
                return Ok(());
            };
            let p = if self.integrator == Integrator::Ros2 { 1 } else { 2 };
            if !norm.is_finite() {
                return Err(Error::NonFinite { step, t: *t, what: "the local error estimate" });
            }
            self.dt = next_step(h, norm, p);
            if norm <= 1.0 {
                self.accept(y, n);
                *t += h;
                return Ok(());
            }
            self.stats.rejected += 1;
            if self.dt < MIN_STEP * (1.0 + t.abs()) {
                return Err(Error::StepTooSmall { step, t: *t, dt: self.dt });
            }
        }
    }

    /// The state the last step proposed, and its local error estimate (valid when adaptive).
    fn proposal(&self) -> (&[f64], &[f64]) {
        match &self.method {
            Method::Rosenbrock(work) => (work.proposal(), work.error()),
            Method::Explicit { work, .. } => (work.proposal(), work.error()),
        }
    }

    /// Take the proposed state as the new one.
    fn accept(&mut self, y: &mut [f64], n: usize) {
        match &mut self.method {
            Method::Rosenbrock(work) => y.copy_from_slice(work.proposal()),
            Method::Explicit { work, .. } => work.accept(y),
        }
        renormalize(y, n);
        self.stats.steps += 1;
    }
}
