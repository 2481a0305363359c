//! drift.csv (`shearperc drift`): one row per fitted size set, `size_set` (`from` or
//! `window`) then exponents.csv's columns, so that [`super::exponents_csv`] reads it
//! too. The one writer ([`to_text`]) and the one reader ([`read`]).

use super::exponents_csv;
use crate::error::{Error, Result};
use crate::reduce::drift::{DriftPoint, SizeSet};
use std::path::Path;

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

/// The points of a drift.csv: each row's `size_set` (`from` or `window`) and its
/// exponents (read by [`exponents_csv::parse`], which finds columns by name).
pub fn read(path: &Path) -> Result<Vec<DriftPoint>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let rows = exponents_csv::parse(&text).map_err(|m| Error::input(path, m))?;
    let lines = text.lines().filter(|l| !l.trim().is_empty()).skip(1);
    rows.into_iter()
        .zip(lines)
        .enumerate()
        .map(|(k, (row, line))| {
            let set = match line.split(',').next() {
                Some("from") => SizeSet::From,
                Some("window") => SizeSet::Window,
                other => {
                    return Err(Error::input(
                        path,
                        format!(
                            "line {}: size_set {other:?}: expected `from` or `window`",
                            k + 2
                        ),
                    ))
                }
            };
            Ok(DriftPoint { set, row })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reduce::scaling::exponents::ExponentsRow;

    #[test]
    fn points_read_back_as_written_and_a_bad_set_names_its_line() {
        let point = |set, nu| DriftPoint {
            set,
            row: ExponentsRow {
                rate: 1e-3,
                nu,
                n_min: 2048,
                ..ExponentsRow::default()
            },
        };
        let points = [point(SizeSet::From, 1.5), point(SizeSet::Window, 1.25)];
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("drift.csv");
        std::fs::write(&path, to_text(&points)).unwrap();
        let back = read(&path).unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!((back[0].set, back[0].row.nu), (SizeSet::From, 1.5));
        assert_eq!((back[1].set, back[1].row.n_min), (SizeSet::Window, 2048));
        let text = to_text(&points).replacen("\nwindow,", "\ntail,", 1);
        std::fs::write(&path, text).unwrap();
        let err = read(&path).unwrap_err().to_string();
        assert!(err.contains("line 3: size_set Some(\"tail\")"), "{err}");
    }
}
