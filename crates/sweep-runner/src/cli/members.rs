//! `fibersweep table` for a sweep with members (`ensemble = K`: a `seed` axis): one answer per
//! cell from its members ([`EnsembleRow`], what `/ensembles` stores): the statistical arrow with
//! how many members drift that way (`↑ 7/8`), the mean rate ± its error, the mean largest Lyapunov
//! exponent over the run and over its second half, and the regime (R regular, C chaotic, U
//! undecided). With more than one group (another axis, such as `tol`), whether each cell's answer
//! is the same in every group: statistical convergence when the axis is the tolerance.

use crate::cli::cells::{c0_text, flow_of, grid};
use crate::results::ensemble::{cells, EnsembleRow};
use crate::results::row::JobRow;
use fiber_core::{DriftRule, Flow};

/// A cell's members and their answer, where the cell is k(B)*, C0 and a flow.
struct Cell {
    k_bend: f64,
    c0: f64,
    flow: Option<Flow>,
    answer: EnsembleRow,
}

fn answers(rows: &[&JobRow], rule: &DriftRule) -> Vec<Cell> {
    cells(rows)
        .into_iter()
        .map(|members| Cell {
            k_bend: members[0].number("k_bend"),
            c0: members[0].number("c0"),
            flow: flow_of(members[0]),
            answer: EnsembleRow::of(&members, rule),
        })
        .collect()
}

/// One cell as the table prints it.
fn text(cell: &Cell) -> String {
    let e = &cell.answer;
    // No member measured it: the mean of no values is NaN.
    let chaos = match e.lyapunov_exponent.is_nan() {
        true => String::new(),
        false => format!(" λ₁ {:.3}, late {:.3}±{:.3}", e.lyapunov_exponent, e.lyapunov_late, e.lyapunov_late_stderr),
    };
    let failed = if e.failed > 0 { format!(" ({} failed)", e.failed) } else { String::new() };
    // Every member reached the plane (or the axis) to stay: ↑⁹⁰ (↓⁰), as Table II marks one run.
    let reached = match (e.members > 0 && e.drift_reached == e.members, e.drift.arrow()) {
        (true, fiber_core::Arrow::Up) => "⁹⁰",
        (true, fiber_core::Arrow::Down) => "⁰",
        _ => "",
    };
    format!("{}{reached} {}/{} {:+.2}±{:.2}{chaos} {}{failed}", e.drift.symbol(), e.agreeing(), e.members, e.drift_rate, e.drift_rate_stderr, e.regime.letter())
}

/// Every group's table, then (with more than one group) whether each cell's answer is the same
/// in all of them.
pub fn print(groups: &[(String, Vec<&JobRow>)], rule: &DriftRule) {
    let per_group: Vec<Vec<Cell>> = groups.iter().map(|(_, rows)| answers(rows, rule)).collect();
    for ((group, rows), cells) in groups.iter().zip(&per_group) {
        print_group(group, rows, cells, rule);
    }
    if groups.len() > 1 {
        print_agreement(groups, &per_group, rule);
    }
}

/// The cells' answers for one group (the rows of every member), k(B)* across and C0 down.
fn print_group(group: &str, rows: &[&JobRow], cells: &[Cell], rule: &DriftRule) {
    let (k_bends, c0s) = grid(rows.iter().copied());
    let flows: Vec<Flow> = Flow::ALL.iter().copied().filter(|f| cells.iter().any(|c| c.flow == Some(*f))).collect();
    println!();
    println!(
        "Ensembles: each cell's members (perturbed starts, one per seed) as one answer{}",
        if group.is_empty() { String::new() } else { format!(", {group}") }
    );
    println!(
        "the arrow of the members' mean drift rate (its standard error from their spread), members drifting that way / members; the mean rate ± its error; \
         the largest Lyapunov exponent, over the run and over its second half (± error); C chaotic (the second half's above {} errors and above twice a neutral orbit's, 2·2 ln 2/T), \
         R regular (not chaotic, the members agreeing: each with the statistical arrow, or each rate within z of its own error, or min_rate, of their mean; none unconverged), U undecided",
        rule.z
    );
    for flow in flows {
        println!("{} flow:", flow.name());
        println!("{:<10}{}", "C0\\k(B)*", k_bends.iter().map(|k| format!("{:<56}", k)).collect::<String>());
        for &c in &c0s {
            let mut line = format!("{:<10}", c0_text(c));
            for &k in &k_bends {
                let entry = cells.iter().find(|cell| cell.k_bend == k && cell.c0 == c && cell.flow == Some(flow)).map_or("-".into(), text);
                line += &format!("{entry:<56}");
            }
            println!("{line}");
        }
    }
}

/// Each cell's answer across the groups (e.g. `tol = 1e-6` and `1e-7`): the same when the
/// statistical arrows agree and the mean rates differ by at most `z` of their combined errors (or
/// by less than the drift rule's `min_rate`, below which it sees no drift). A cell missing from a
/// group is left out.
fn print_agreement(groups: &[(String, Vec<&JobRow>)], per_group: &[Vec<Cell>], rule: &DriftRule) {
    let (mut same, mut differ) = (0, Vec::new());
    for cell in &per_group[0] {
        let others: Vec<&Cell> =
            per_group[1..].iter().filter_map(|g| g.iter().find(|o| o.k_bend == cell.k_bend && o.c0 == cell.c0 && o.flow == cell.flow)).collect();
        if others.len() + 1 < groups.len() {
            continue;
        }
        let agrees = |o: &&Cell| {
            let (a, b) = (&cell.answer, &o.answer);
            let allowed = (rule.z * a.drift_rate_stderr.hypot(b.drift_rate_stderr)).max(rule.min_rate);
            a.drift == b.drift && (a.drift_rate - b.drift_rate).abs() <= allowed
        };
        match others.iter().all(agrees) {
            true => same += 1,
            false => differ.push(format!(
                "k(B)* = {}, C0 = {} {}: {}",
                cell.k_bend,
                c0_text(cell.c0),
                cell.flow.map_or("", Flow::name),
                std::iter::once(cell).chain(others).map(text).collect::<Vec<_>>().join(" | ")
            )),
        }
    }
    let names: Vec<&str> = groups.iter().map(|(name, _)| name.as_str()).collect();
    println!();
    println!(
        "the same answer in every group ({}: the arrow, and the mean rates within {} combined errors or {}°/rotation): {same} of {} cells{}",
        names.join(" | "),
        rule.z,
        rule.min_rate,
        same + differ.len(),
        if differ.is_empty() { String::new() } else { format!("; differ: {}", differ.join("; ")) }
    );
}
