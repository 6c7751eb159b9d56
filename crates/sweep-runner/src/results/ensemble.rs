//! The answer of each ensemble (`[sweep] ensemble = K`: the members of a cell are jobs whose
//! parameters differ only in `seed`), as the `/ensembles` rows store it and `fibersweep table`
//! prints it: how many members drift each way and end in each class, the members' mean drift rate
//! judged by the sweep's drift rule with the standard error of that mean (the statistical arrow),
//! the means of their time averages and Lyapunov exponents, and the regime.
//!
//! The regime: **chaotic** when the members' exponent over the second half of their runs is
//! positive beyond `z` errors and beyond twice what a neutral orbit gives there (its separation
//! grows linearly, by ln 2 over the second half: 2 ln 2/T); **regular** when not, the members agree
//! (each drifts the way of the statistical arrow, or each one's drift rate is within what its own
//! fit resolves of the members' mean: `z` of its error, or `min_rate`) and none is unconverged as a
//! trajectory; **undecided** otherwise (members that disagree without measured chaos: more members
//! or longer runs are needed).

use super::outcome::DriftCode;
use super::row::JobRow;
use crate::job::Status;
use fiber_core::params::PARAMS;
use fiber_core::{mean_and_stderr, Arrow, Class, Drift, DriftRule};
use hdf5::H5Type;
use std::collections::HashMap;

/// What an ensemble's members say together (results-schema/README.md, `/ensembles`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[repr(u8)]
pub enum Regime {
    /// Neither: the members disagree, or some are unconverged, without measured chaos (code 0).
    #[default]
    Undecided = 0,
    /// Not chaotic, the members agree (each gives the statistical arrow, or each rate is within `z`
    /// of its error, or `min_rate`, of their mean) and converged, where checked (code 1).
    Regular = 1,
    /// The second half's exponent is positive beyond its error and a neutral orbit's (code 2).
    Chaotic = 2,
}

impl Regime {
    /// Every regime, by code.
    pub const ALL: [Regime; 3] = [Regime::Undecided, Regime::Regular, Regime::Chaotic];

    /// `undecided`, `regular` or `chaotic`: the results file's and the readers' label.
    pub fn label(self) -> &'static str {
        match self {
            Regime::Undecided => "undecided",
            Regime::Regular => "regular",
            Regime::Chaotic => "chaotic",
        }
    }

    /// R, C or U, as the tables print it.
    pub fn letter(self) -> &'static str {
        match self {
            Regime::Undecided => "U",
            Regime::Regular => "R",
            Regime::Chaotic => "C",
        }
    }
}

// SAFETY: a `repr(u8)` enum, described as an unsigned enum of size 1 whose members are its codes.
unsafe impl H5Type for Regime {
    fn type_descriptor() -> hdf5::types::TypeDescriptor {
        super::outcome::enum_of_byte(false, Regime::ALL.iter().map(|r| (r.label(), *r as u8 as i64)))
    }
}

/// The second half's exponent must exceed a neutral orbit's (2 ln 2/T) by this factor to be chaos.
const NEUTRAL_LATE: f64 = 2.0;

/// One `/ensembles` row: a cell of the sweep and its members' answer.
#[derive(H5Type, Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct EnsembleRow {
    /// The cell's member with the smallest seed: its parameters, but `seed`, are the cell's.
    pub job_id: u64,
    /// Members that completed (ok or unconverged as trajectories).
    pub members: u32,
    /// Members that failed (not counted anywhere else).
    pub failed: u32,
    /// Members unconverged as trajectories (their finer run moved the answer).
    pub unconverged: u32,
    /// The statistical arrow: the mean rate judged with its standard error.
    pub drift: DriftCode,
    /// Regular, chaotic or undecided.
    pub regime: Regime,
    /// Members drifting ↑, ×, ↓ (each member by its own arrow).
    pub drift_up: u32,
    /// Members with no drift.
    pub drift_none: u32,
    /// Members drifting ↓.
    pub drift_down: u32,
    /// Members whose λxz reached 90° or 0° to stay.
    pub drift_reached: u32,
    /// Members whose last half rotation is of each class (rigid, 1, 2, 3A, 3B, 3C1, 3C2).
    pub class_rigid: u32,
    /// In class 1.
    pub class_1: u32,
    /// In class 2.
    pub class_2: u32,
    /// In class 3A.
    pub class_3a: u32,
    /// In class 3B.
    pub class_3b: u32,
    /// In class 3C1.
    pub class_3c1: u32,
    /// In class 3C2.
    pub class_3c2: u32,
    /// The members' mean drift rate, degrees per rotation.
    pub drift_rate: f64,
    /// Its standard error (the members' spread over √members).
    pub drift_rate_stderr: f64,
    /// The mean of the members' time averages of λxz, degrees.
    pub lambda_mean: f64,
    /// Its standard error.
    pub lambda_mean_stderr: f64,
    /// The mean of the members' time averages of the apparent orbit constant.
    pub orbit_constant_mean: f64,
    /// Its standard error.
    pub orbit_constant_stderr: f64,
    /// The members' mean largest Lyapunov exponent, γ̇ (NaN when not measured).
    pub lyapunov_exponent: f64,
    /// Its standard error.
    pub lyapunov_stderr: f64,
    /// The members' mean exponent over the second half of their runs.
    pub lyapunov_late: f64,
    /// Its standard error.
    pub lyapunov_late_stderr: f64,
    /// The mean of the members' η_p (`stress` = on; NaN when off), πησ³ per fiber.
    pub eta_p_mean: f64,
    /// Its standard error (the members' spread over √members).
    pub eta_p_stderr: f64,
    /// The same for N1/γ̇.
    pub n1_mean: f64,
    /// Its standard error.
    pub n1_stderr: f64,
    /// The same for N2/γ̇.
    pub n2_mean: f64,
    /// Its standard error.
    pub n2_stderr: f64,
}

impl EnsembleRow {
    fn class_mut(&mut self, class: Class) -> &mut u32 {
        match class {
            Class::Rigid => &mut self.class_rigid,
            Class::FlexibleSpin => &mut self.class_1,
            Class::SpinRotation => &mut self.class_2,
            Class::Springy => &mut self.class_3a,
            Class::UTurn => &mut self.class_3b,
            Class::SLoopTurn => &mut self.class_3c1,
            Class::PureSTurn => &mut self.class_3c2,
        }
    }

    /// Members drifting the way of the statistical arrow.
    pub fn agreeing(&self) -> u32 {
        match self.drift.arrow() {
            Arrow::Up => self.drift_up,
            Arrow::None => self.drift_none,
            Arrow::Down => self.drift_down,
        }
    }

    /// The answer of one cell's members (every one of them, failed ones included).
    pub fn of(members: &[&JobRow], rule: &DriftRule) -> EnsembleRow {
        let done: Vec<&JobRow> = members.iter().copied().filter(|r| r.outcome.status != Status::Failed).collect();
        let drifts: Vec<Drift> = done
            .iter()
            .map(|r| Drift {
                arrow: r.outcome.drift.arrow(),
                rate: r.outcome.drift_rate,
                rate_stderr: r.outcome.drift_rate_stderr,
                reached: r.outcome.reached(),
            })
            .collect();
        let ensemble = rule.over_members(&drifts);
        let mean = |field: fn(&JobRow) -> f64| mean_and_stderr(done.iter().map(|r| field(r)));
        let (lambda_mean, lambda_mean_stderr) = mean(|r| r.outcome.lambda_mean);
        let (orbit_constant_mean, orbit_constant_stderr) = mean(|r| r.outcome.orbit_constant_mean);
        let (lyapunov_exponent, lyapunov_stderr) = mean(|r| r.outcome.lyapunov_exponent);
        let (lyapunov_late, lyapunov_late_stderr) = mean(|r| r.outcome.lyapunov_late);
        let ((eta_p_mean, eta_p_stderr), (n1_mean, n1_stderr), (n2_mean, n2_stderr)) =
            (mean(|r| r.outcome.eta_p_mean), mean(|r| r.outcome.n1_mean), mean(|r| r.outcome.n2_mean));
        let (t_end, _) = mean(|r| r.outcome.t_end);
        let unconverged = done.iter().filter(|r| r.outcome.status == Status::Unconverged).count() as u32;
        let chaotic = lyapunov_late > rule.z * lyapunov_late_stderr && lyapunov_late > NEUTRAL_LATE * (2.0 * 2f64.ln() / t_end);
        // Members agree when each gives the statistical arrow, or when none's own fit can tell its
        // rate from the members' mean.
        let same_arrow = drifts.iter().all(|d| d.arrow == ensemble.mean.arrow);
        let within_fits = drifts.iter().all(|d| (d.rate - ensemble.mean.rate).abs() <= (rule.z * d.rate_stderr).max(rule.min_rate));
        let agree = same_arrow || within_fits;
        let regime = match (chaotic, agree && unconverged == 0 && !done.is_empty()) {
            (true, _) => Regime::Chaotic,
            (false, true) => Regime::Regular,
            (false, false) => Regime::Undecided,
        };
        let mut row = EnsembleRow {
            job_id: members.iter().min_by(|a, b| a.number("seed").total_cmp(&b.number("seed"))).map_or(0, |r| r.job_id),
            members: done.len() as u32,
            failed: (members.len() - done.len()) as u32,
            unconverged,
            drift: DriftCode::of(ensemble.mean.arrow),
            regime,
            drift_up: ensemble.up as u32,
            drift_none: ensemble.none as u32,
            drift_down: ensemble.down as u32,
            drift_reached: ensemble.reached as u32,
            drift_rate: ensemble.mean.rate,
            drift_rate_stderr: ensemble.mean.rate_stderr,
            lambda_mean,
            lambda_mean_stderr,
            orbit_constant_mean,
            orbit_constant_stderr,
            lyapunov_exponent,
            lyapunov_stderr,
            lyapunov_late,
            lyapunov_late_stderr,
            eta_p_mean,
            eta_p_stderr,
            n1_mean,
            n1_stderr,
            n2_mean,
            n2_stderr,
            ..EnsembleRow::default()
        };
        for class in done.iter().filter_map(|r| r.outcome.class_last.class()) {
            *row.class_mut(class) += 1;
        }
        row
    }
}

/// The rows' cells (rows whose parameters differ only in `seed`), in the order of their first
/// job id, each with its members in job-id order.
pub fn cells<'a>(rows: &[&'a JobRow]) -> Vec<Vec<&'a JobRow>> {
    let seed = PARAMS.iter().position(|p| p.key == "seed").expect("seed is a parameter");
    let mut sorted = rows.to_vec();
    sorted.sort_by_key(|r| r.job_id);
    let mut index: HashMap<String, usize> = HashMap::new();
    let mut cells: Vec<Vec<&JobRow>> = Vec::new();
    for row in sorted {
        // Debug prints every number so that it reads back the same: equal keys, equal values.
        let key = format!("{:?}", row.params.iter().enumerate().filter(|(i, _)| *i != seed).map(|(_, v)| v).collect::<Vec<_>>());
        match index.get(&key) {
            Some(&i) => cells[i].push(row),
            None => {
                index.insert(key, cells.len());
                cells.push(vec![row]);
            }
        }
    }
    cells
}

/// The `/ensembles` rows of a file's rows: one per cell.
pub fn summarise(rows: &[JobRow], rule: &DriftRule) -> Vec<EnsembleRow> {
    cells(&rows.iter().collect::<Vec<_>>()).iter().map(|members| EnsembleRow::of(members, rule)).collect()
}

#[cfg(test)]
mod tests {
    use super::super::outcome::ClassCode;
    use super::*;
    use fiber_core::params::Value;

    const RULE: DriftRule = DriftRule { min_rate: 0.05, z: 3.0, reach: 0.01 };

    /// A member of the cell k(B)* = `k_bend`: its seed, arrow, rate and second-half exponent.
    fn member(k_bend: f64, seed: usize, arrow: Arrow, rate: f64, late: f64) -> JobRow {
        let mut row = JobRow::zeroed();
        let at = |key: &str| PARAMS.iter().position(|p| p.key == key).unwrap();
        row.params[at("k_bend")] = Value::Number(k_bend);
        row.params[at("seed")] = Value::Count(seed);
        row.job_id = 100 - seed as u64 + k_bend as u64;
        let o = &mut row.outcome;
        (o.drift, o.drift_rate, o.drift_rate_stderr, o.t_end) = (DriftCode::of(arrow), rate, 0.01, 800.0);
        (o.lyapunov_exponent, o.lyapunov_late, o.lambda_mean) = (late + 0.004, late, 40.0 + seed as f64);
        o.class_last = ClassCode::of(Some(if seed.is_multiple_of(2) { Class::UTurn } else { Class::Springy }));
        row
    }

    #[test]
    fn members_are_grouped_by_everything_but_the_seed() {
        let rows: Vec<JobRow> = (0..3).flat_map(|s| [member(10.0, s, Arrow::Up, 1.0, 0.0), member(20.0, s, Arrow::Up, 1.0, 0.0)]).collect();
        let cells = cells(&rows.iter().collect::<Vec<_>>());
        assert_eq!(cells.len(), 2);
        for cell in &cells {
            assert_eq!(cell.len(), 3);
            assert!(cell.iter().all(|r| r.number("k_bend") == cell[0].number("k_bend")));
        }
        // The representative is the smallest seed, whatever the ids.
        let summary = summarise(&rows, &RULE);
        assert_eq!(summary.iter().map(|e| e.job_id).collect::<Vec<_>>(), vec![110, 120]);
    }

    #[test]
    fn an_ensemble_counts_its_members_and_judges_their_mean() {
        // Rates 1.0, 1.2, 0.8, 1.0, each fitted to ±0.1: mean 1.0, error √(0.08/3/4) = 0.0816; ↑
        // by 12 errors; every member within 3 of its errors of the mean.
        let mut rows: Vec<JobRow> = [1.0, 1.2, 0.8, 1.0].iter().enumerate().map(|(s, r)| member(10.0, s, Arrow::Up, *r, 0.0017)).collect();
        rows.iter_mut().for_each(|r| r.outcome.drift_rate_stderr = 0.1);
        let e = EnsembleRow::of(&rows.iter().collect::<Vec<_>>(), &RULE);
        assert_eq!((e.members, e.drift_up, e.drift_none, e.drift_down, e.agreeing()), (4, 4, 0, 0, 4));
        assert_eq!(e.drift.arrow(), Arrow::Up);
        assert!((e.drift_rate - 1.0).abs() < 1e-12 && (e.drift_rate_stderr - (0.08f64 / 12.0).sqrt()).abs() < 1e-12);
        assert_eq!((e.class_3b, e.class_3a, e.class_rigid), (2, 2, 0));
        assert!((e.lambda_mean - 41.5).abs() < 1e-12);
        // The members' stress means (η_p 10, 11, 12, 13): their mean, and its error from their spread.
        rows.iter_mut().enumerate().for_each(|(s, r)| (r.outcome.eta_p_mean, r.outcome.n1_mean) = (10.0 + s as f64, 0.5));
        let e = EnsembleRow::of(&rows.iter().collect::<Vec<_>>(), &RULE);
        assert!((e.eta_p_mean - 11.5).abs() < 1e-12 && (e.eta_p_stderr - (5.0f64 / 12.0).sqrt()).abs() < 1e-12, "{} ± {}", e.eta_p_mean, e.eta_p_stderr);
        assert_eq!((e.n1_mean, e.n1_stderr), (0.5, 0.0));
        // A second half at a neutral orbit's 2 ln 2/T = 0.0017: regular, not chaotic.
        assert_eq!(e.regime, Regime::Regular);
        // The same rates fitted to ±0.01 differ beyond what the fits allow, but every member
        // drifts ↑ as their mean does: they agree on the answer.
        rows.iter_mut().for_each(|r| r.outcome.drift_rate_stderr = 0.01);
        assert_eq!(EnsembleRow::of(&rows.iter().collect::<Vec<_>>(), &RULE).regime, Regime::Regular);
    }

    #[test]
    fn the_regime_is_chaotic_only_beyond_the_error_and_a_neutral_orbit() {
        let cell = |lates: [f64; 4], arrows: [Arrow; 4]| {
            let rows: Vec<JobRow> = (0..4).map(|s| member(10.0, s, arrows[s], 0.5 * arrows[s] as i8 as f64, lates[s])).collect();
            EnsembleRow::of(&rows.iter().collect::<Vec<_>>(), &RULE)
        };
        let mixed = [Arrow::Up, Arrow::Down, Arrow::Up, Arrow::None];
        // 0.05 ± 0.004: beyond 3 errors and beyond twice 0.0017.
        let chaotic = cell([0.045, 0.05, 0.055, 0.05], mixed);
        assert_eq!((chaotic.regime, chaotic.drift_up, chaotic.drift_down, chaotic.drift_none), (Regime::Chaotic, 2, 1, 1));
        // Positive beyond its error but within twice a neutral orbit's second half: not chaos.
        assert_eq!(cell([0.0030, 0.0031, 0.0032, 0.0031], mixed).regime, Regime::Undecided);
        // Large but not beyond 3 errors.
        assert_eq!(cell([0.0, 0.1, 0.0, 0.0], mixed).regime, Regime::Undecided);
        // Not chaotic and the members agree: regular; one unconverged member makes it undecided.
        assert_eq!(cell([0.001; 4], [Arrow::Down; 4]).regime, Regime::Regular);
        // Rates −1.0 … −1.3, each fitted to ±0.01 and each read × (as if the drift rule had not
        // seen them): neither the same arrow as their mean nor within their fits.
        let spread = |stderr: f64| {
            let mut rows: Vec<JobRow> = (0..4).map(|s| member(10.0, s, Arrow::None, -1.0 - 0.1 * s as f64, 0.001)).collect();
            rows.iter_mut().for_each(|r| r.outcome.drift_rate_stderr = stderr);
            EnsembleRow::of(&rows.iter().collect::<Vec<_>>(), &RULE)
        };
        assert_eq!(spread(0.01).regime, Regime::Undecided);
        // The same rates each fitted to ±0.5 (every member × on its own): they agree, and their
        // mean −1.15 ± 0.065 is the answer, ↓, that no single member could give.
        let e = spread(0.5);
        assert_eq!((e.drift.arrow(), e.drift_none, e.agreeing(), e.regime), (Arrow::Down, 4, 0, Regime::Regular));
        let mut rows: Vec<JobRow> = (0..4).map(|s| member(10.0, s, Arrow::Down, -0.5, 0.001)).collect();
        rows[2].outcome.status = Status::Unconverged;
        let e = EnsembleRow::of(&rows.iter().collect::<Vec<_>>(), &RULE);
        assert_eq!((e.regime, e.unconverged, e.members), (Regime::Undecided, 1, 4));
        // A failed member counts as failed only.
        rows[2].outcome.status = Status::Failed;
        let e = EnsembleRow::of(&rows.iter().collect::<Vec<_>>(), &RULE);
        assert_eq!((e.regime, e.failed, e.members, e.drift_down), (Regime::Regular, 1, 3, 3));
    }
}
