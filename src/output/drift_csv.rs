//! drift.csv (`shearperc drift`): one row per fitted size set, `size_set` (`from` or
//! `window`) then exponents.csv's columns, so that [`super::exponents_csv`] reads it
//! too.

use super::exponents_csv;
use crate::reduce::drift::DriftPoint;

/// drift.csv's text: `size_set` then exponents.csv's columns.
pub fn to_text(points: &[DriftPoint]) -> String {
    let rows: Vec<_> = points.iter().map(|p| p.row.clone()).collect();
    let text = exponents_csv::to_text(&rows);
    let mut lines = text.lines();
    let mut out = String::new();
    if let Some(header) = lines.next() {
        out.push_str("size_set,");
        out.push_str(header);
        out.push('\n');
    }
    for (line, p) in lines.zip(points) {
        out.push_str(p.set.as_str());
        out.push(',');
        out.push_str(line);
        out.push('\n');
    }
    out
}
