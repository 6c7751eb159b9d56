//! What both tables of `fibersweep table` read off rows: a row's flow, a C0 as the tables print
//! it, and the grid of cells the rows fill.

use crate::results::row::JobRow;
use fiber_core::params::Value;
use fiber_core::Flow;

/// A row's flow.
pub fn flow_of(row: &JobRow) -> Option<Flow> {
    match row.param("flow") {
        Value::Choice(name) => Flow::from_name(name),
        _ => None,
    }
}

/// C0 as the tables print it (∞ for a start along the flow).
pub fn c0_text(c0: f64) -> String {
    if c0.is_infinite() {
        "∞".into()
    } else {
        c0.to_string()
    }
}

/// A table's columns (k(B)*, ascending) and rows (C0, descending) among `rows`.
pub fn grid<'a>(rows: impl Iterator<Item = &'a JobRow> + Clone) -> (Vec<f64>, Vec<f64>) {
    let mut k_bends: Vec<f64> = rows.clone().map(|r| r.number("k_bend")).collect();
    k_bends.sort_by(f64::total_cmp);
    k_bends.dedup();
    let mut c0s: Vec<f64> = rows.map(|r| r.number("c0")).collect();
    c0s.sort_by(|a, b| b.total_cmp(a));
    c0s.dedup();
    (k_bends, c0s)
}
