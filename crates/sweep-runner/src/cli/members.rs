//! `fibersweep table` for a sweep with members (`ensemble = K`: a `seed` axis): one answer per
//! cell from its members. The cell's statistical arrow is the members' mean drift rate judged by
//! the sweep's drift rule with the standard error of that mean, shown with how many members drift
//! that way (`↑ 7/8`); beside it the mean rate ± its error and, when the members measured it, the
//! mean largest Lyapunov exponent and the verdict: chaotic (C) when the exponent of the runs'
//! second halves is positive beyond `z` errors and beyond twice what a neutral orbit gives there
//! (its separation grows linearly: 2 ln 2/T), regular (R) otherwise.

use crate::job::Status;
use crate::results::row::JobRow;
use fiber_core::{Drift, DriftRule, Flow};

/// Twice the growth a neutral orbit's separation makes over the second half of a run (ln 2 each):
/// the second half's exponent must exceed 2 ln 2/T by this factor to read as chaos.
const NEUTRAL_LATE: f64 = 2.0;

/// A cell's members that completed (ok, or unconverged as single trajectories: the ensemble is
/// their answer), by flow.
fn members<'a>(rows: &[&'a JobRow], k_bend: f64, c0: f64, flow: Flow) -> Vec<&'a JobRow> {
    rows.iter()
        .copied()
        .filter(|r| {
            r.number("k_bend") == k_bend
                && r.number("c0") == c0
                && r.param("flow") == &fiber_core::params::Value::Choice(flow.name())
                && r.outcome.status != Status::Failed
        })
        .collect()
}

/// Mean and standard error of the mean of finite values (NaN error for fewer than two).
fn mean_and_error(values: impl Iterator<Item = f64>) -> (f64, f64, usize) {
    let v: Vec<f64> = values.filter(|x| x.is_finite()).collect();
    let k = v.len() as f64;
    let mean = v.iter().sum::<f64>() / k;
    let error = if v.len() > 1 { (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (k - 1.0) / k).sqrt() } else { f64::NAN };
    (mean, error, v.len())
}

/// The cells' answers for one group (the rows of every member), k(B)* across and C0 down.
pub fn print(group: &str, rows: &[&JobRow], rule: &DriftRule) {
    let mut k_bends: Vec<f64> = rows.iter().map(|r| r.number("k_bend")).collect();
    k_bends.sort_by(f64::total_cmp);
    k_bends.dedup();
    let mut c0s: Vec<f64> = rows.iter().map(|r| r.number("c0")).collect();
    c0s.sort_by(|a, b| b.total_cmp(a));
    c0s.dedup();
    let flows: Vec<Flow> = [Flow::Simple, Flow::Parabolic, Flow::Quiescent]
        .into_iter()
        .filter(|f| rows.iter().any(|r| r.param("flow") == &fiber_core::params::Value::Choice(f.name())))
        .collect();
    println!();
    println!(
        "Ensembles: each cell's members (perturbed starts, one per seed) as one answer{}",
        if group.is_empty() { String::new() } else { format!(", {group}") }
    );
    println!(
        "the arrow of the members' mean drift rate (its standard error from their spread), members drifting that way / members; the mean rate ± its error; \
         the largest Lyapunov exponent, over the run and over its second half (± error), C chaotic (the second half's above {} errors and above twice a neutral orbit's, 2·2 ln 2/T) or R regular",
        rule.z
    );
    for flow in flows {
        println!("{} flow:", flow.name());
        println!("{:<10}{}", "C0\\k(B)*", k_bends.iter().map(|k| format!("{:<56}", k)).collect::<String>());
        for &c in &c0s {
            let mut line = format!("{:<10}", if c.is_infinite() { "∞".to_string() } else { c.to_string() });
            for &k in &k_bends {
                let cell = members(rows, k, c, flow);
                if cell.is_empty() {
                    line += &format!("{:<56}", "-");
                    continue;
                }
                let drifts: Vec<Drift> = cell
                    .iter()
                    .map(|r| Drift { arrow: r.outcome.drift.arrow(), rate: r.outcome.drift_rate, rate_stderr: r.outcome.drift_rate_stderr })
                    .collect();
                let e = rule.over_members(&drifts);
                let (lyapunov, _, measured) = mean_and_error(cell.iter().map(|r| r.outcome.lyapunov_exponent));
                let (late, late_error, _) = mean_and_error(cell.iter().map(|r| r.outcome.lyapunov_late));
                let (t_end, _, _) = mean_and_error(cell.iter().map(|r| r.outcome.t_end));
                // A neutral orbit's second half grows by ln 2 (linear separation): 2 ln 2/T.
                let chaotic = late > rule.z * late_error && late > NEUTRAL_LATE * (2.0 * 2f64.ln() / t_end);
                let chaos = match measured {
                    0 => String::new(),
                    _ => format!(" λ₁ {lyapunov:.3}, late {late:.3}±{late_error:.3} {}", if chaotic { "C" } else { "R" }),
                };
                let text = format!("{} {}/{} {:+.2}±{:.2}{chaos}", e.mean.arrow.symbol(), e.agreeing(), cell.len(), e.mean.rate, e.mean.rate_stderr);
                line += &format!("{text:<56}");
            }
            println!("{line}");
        }
    }
}
