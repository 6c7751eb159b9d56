//! Explicit Runge–Kutta methods as Butcher tableaux, run by one routine.

use super::{stage_state, Integrator};
use crate::model::Model;

/// A Butcher tableau; `error` holds b − b̂ of an embedded pair. `fsal`: the last stage is
/// evaluated at the new state, so it is the next step's first rate.
pub(crate) struct Tableau {
    a: &'static [&'static [f64]],
    b: &'static [f64],
    error: Option<&'static [f64]>,
    fsal: bool,
}

const EULER: Tableau = Tableau { a: &[&[]], b: &[1.0], error: None, fsal: false };
const HEUN: Tableau = Tableau { a: &[&[], &[1.0]], b: &[0.5, 0.5], error: None, fsal: false };
const RK4: Tableau = Tableau { a: &[&[], &[0.5], &[0.0, 0.5], &[0.0, 0.0, 1.0]], b: &[1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0], error: None, fsal: false };
/// Bogacki & Shampine (1989): third-order solution, second-order embedded one b̂ = (7/24, 1/4, 1/3, 1/8).
const BS32: Tableau = Tableau {
    a: &[&[], &[0.5], &[0.0, 0.75], &[2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0]],
    b: &[2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0, 0.0],
    error: Some(&[2.0 / 9.0 - 7.0 / 24.0, 1.0 / 3.0 - 0.25, 4.0 / 9.0 - 1.0 / 3.0, -0.125]),
    fsal: true,
};

/// The tableau of an explicit method.
pub(crate) fn tableau(method: Integrator) -> &'static Tableau {
    match method {
        Integrator::Euler => &EULER,
        Integrator::Heun => &HEUN,
        Integrator::Rk4 => &RK4,
        Integrator::Bs32 => &BS32,
        Integrator::Ros2 | Integrator::Ros34pw2 | Integrator::Bdf | Integrator::Auto => unreachable!("{} is not explicit Runge–Kutta", method.name()),
    }
}

/// Stage rates and the proposed state.
pub(crate) struct Work {
    k: [Vec<f64>; 4],
    /// k[0] = f(y) of the current state.
    rate_valid: bool,
    stage: Vec<f64>,
    proposal: Vec<f64>,
    error: Vec<f64>,
    /// Set by an FSAL step: k[last] = f(proposal), to become k[0] if the proposal is accepted.
    fsal_pending: Option<usize>,
}

impl Work {
    pub(crate) fn new(len: usize) -> Self {
        Work {
            k: std::array::from_fn(|_| vec![0.0; len]),
            rate_valid: false,
            stage: vec![0.0; len],
            proposal: vec![0.0; len],
            error: vec![0.0; len],
            fsal_pending: None,
        }
    }

    pub(crate) fn ensure_rate(&mut self, model: &mut Model, y: &[f64]) {
        if !self.rate_valid {
            model.rates(y, &mut self.k[0]);
            self.rate_valid = true;
        }
    }

    pub(crate) fn rate(&self) -> &[f64] {
        &self.k[0]
    }

    pub(crate) fn error(&self) -> &[f64] {
        &self.error
    }

    /// The state the last step proposed.
    pub(crate) fn proposal(&self) -> &[f64] {
        &self.proposal
    }

    /// Propose y + h Σ b_i k_i (and the error estimate h Σ e_i k_i); k[0] must be valid.
    pub(crate) fn step(&mut self, model: &mut Model, y: &[f64], h: f64, tableau: &Tableau, estimate: bool) {
        for (i, row) in tableau.a.iter().enumerate().skip(1) {
            stage_state(&mut self.stage, y, h, row, &self.k);
            model.rates(&self.stage, &mut self.k[i]);
        }
        let stages = tableau.b.len();
        self.proposal.copy_from_slice(y);
        for (i, b) in tableau.b.iter().enumerate() {
            if *b != 0.0 {
                for (p, k) in self.proposal.iter_mut().zip(&self.k[i]) {
                    *p += h * b * k;
                }
            }
        }
        if estimate {
            let e = tableau.error.expect("an adaptive run uses a method with an error estimate");
            self.error.iter_mut().for_each(|x| *x = 0.0);
            for (i, c) in e.iter().enumerate() {
                for (x, k) in self.error.iter_mut().zip(&self.k[i]) {
                    *x += h * c * k;
                }
            }
        }
        self.fsal_pending = tableau.fsal.then_some(stages - 1);
    }

    /// Accept the proposal into `y`; the rate at the new state is known only for FSAL methods.
    pub(crate) fn accept(&mut self, y: &mut [f64]) {
        y.copy_from_slice(&self.proposal);
        match self.fsal_pending.take() {
            Some(last) => {
                self.k.swap(0, last);
                self.rate_valid = true;
            }
            None => self.rate_valid = false,
        }
    }
}
