//! `fibersweep table` for a sweep with members (`ensemble = K`: a `seed` axis): one answer per
//! cell from its members. The cell's statistical arrow is the members' mean drift rate judged by
//! the sweep's drift rule with the standard error of that mean, shown with how many members drift
//! that way (`↑ 7/8`); beside it the mean rate ± its error and, when the members measured it, the
//! mean largest Lyapunov exponent and the verdict: chaotic (C) when the exponent of the runs'
//! second halves is positive beyond `z` errors and beyond twice what a neutral orbit gives there
//! (its separation grows linearly: 2 ln 2/T), regular (R) otherwise.

use crate::cli::cells::{c0_text, flow_of, grid};
use crate::job::Status;
use crate::results::row::JobRow;
use fiber_core::{mean_and_stderr, Drift, DriftRule, Flow};

/// Twice the growth a neutral orbit's separation makes over the second half of a run (ln 2 each):
/// the second half's exponent must exceed 2 ln 2/T by this factor to read as chaos.
const NEUTRAL_LATE: f64 = 2.0;

/// A cell's members that completed (ok, or unconverged as single trajectories: the ensemble is
/// their answer), by flow.
fn members<'a>(rows: &[&'a JobRow], k_bend: f64, c0: f64, flow: Flow) -> Vec<&'a JobRow> {
    rows.iter()
        .copied()
        .filter(|r| r.number("k_bend") == k_bend && r.number("c0") == c0 && flow_of(r) == Some(flow) && r.outcome.status != Status::Failed)
        .collect()
}

/// The cells' answers for one group (the rows of every member), k(B)* across and C0 down.
pub fn print(group: &str, rows: &[&JobRow], rule: &DriftRule) {
    let (k_bends, c0s) = grid(rows.iter().copied());
    let flows: Vec<Flow> = Flow::ALL.iter().copied().filter(|f| rows.iter().any(|r| flow_of(r) == Some(*f))).collect();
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
            let mut line = format!("{:<10}", c0_text(c));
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
                let (lyapunov, _) = mean_and_stderr(cell.iter().map(|r| r.outcome.lyapunov_exponent));
                let (late, late_error) = mean_and_stderr(cell.iter().map(|r| r.outcome.lyapunov_late));
                let (t_end, _) = mean_and_stderr(cell.iter().map(|r| r.outcome.t_end));
                // A neutral orbit's second half grows by ln 2 (linear separation): 2 ln 2/T.
                let chaotic = late > rule.z * late_error && late > NEUTRAL_LATE * (2.0 * 2f64.ln() / t_end);
                // No member measured it: the mean of no values is NaN.
                let chaos = match lyapunov.is_nan() {
                    true => String::new(),
                    false => format!(" λ₁ {lyapunov:.3}, late {late:.3}±{late_error:.3} {}", if chaotic { "C" } else { "R" }),
                };
                let text = format!("{} {}/{} {:+.2}±{:.2}{chaos}", e.mean.arrow.symbol(), e.agreeing(), cell.len(), e.mean.rate, e.mean.rate_stderr);
                line += &format!("{text:<56}");
            }
            println!("{line}");
        }
    }
}
