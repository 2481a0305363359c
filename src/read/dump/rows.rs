//! Fast scanning of a frame's rows: whitespace-separated numbers, only the wanted
//! columns parsed (fast-float2), the others skipped. This is the hot loop of the
//! whole analysis, so it works on bytes and allocates nothing per row.

/// A problem at one row of a frame body.
#[derive(Debug, PartialEq)]
pub struct RowError {
    /// 0-based row index within the body.
    pub row: usize,
    /// What was wrong.
    pub message: String,
}

/// Parse one field: a fast path for plain non-negative integers (atom ids), else
/// fast-float2 (which also reads `nan`/`inf`; the caller decides what is valid).
#[inline]
fn parse_field(field: &[u8]) -> Option<f64> {
    if !field.is_empty() && field.len() <= 15 && field.iter().all(u8::is_ascii_digit) {
        let mut v = 0u64;
        for &b in field {
            v = v * 10 + (b - b'0') as u64;
        }
        return Some(v as f64);
    }
    fast_float2::parse::<f64, _>(field).ok()
}

#[inline]
fn is_blank(b: u8) -> bool {
    b == b' ' || b == b'\t' || b == b'\r'
}

/// Parse `n_rows` rows of `n_cols` fields from `body`, writing the fields listed in
/// `wanted` (column indices, any order) into `out[k]` for `wanted[k]`.
///
/// Every row must hold all wanted columns. The full field count is checked on the
/// first and the last row of the body; on the rows between, the columns after the
/// last wanted one are skipped with one memchr to the newline (they are never read).
pub fn scan(
    body: &[u8],
    n_rows: usize,
    n_cols: usize,
    wanted: &[usize],
    out: &mut [Vec<f64>],
) -> Result<(), RowError> {
    debug_assert_eq!(wanted.len(), out.len());
    let last_wanted = wanted.iter().copied().max().unwrap_or(0);
    // slot[c] = which output receives column c.
    let mut slot = vec![usize::MAX; last_wanted + 1];
    for (k, &c) in wanted.iter().enumerate() {
        slot[c] = k;
    }
    for o in out.iter_mut() {
        o.clear();
        o.reserve(n_rows);
    }
    let mut pos = 0usize;
    for row in 0..n_rows {
        let check_all = row == 0 || row + 1 == n_rows;
        let mut i = pos;
        let mut col = 0usize;
        let line_end;
        loop {
            while i < body.len() && is_blank(body[i]) {
                i += 1;
            }
            if i >= body.len() || body[i] == b'\n' {
                line_end = i;
                break;
            }
            let start = i;
            while i < body.len() && !is_blank(body[i]) && body[i] != b'\n' {
                i += 1;
            }
            if col <= last_wanted && slot[col] != usize::MAX {
                let field = &body[start..i];
                match parse_field(field) {
                    Some(v) => out[slot[col]].push(v),
                    None => {
                        return Err(RowError {
                            row,
                            message: format!(
                                "column {} is '{}', expected a number",
                                col + 1,
                                String::from_utf8_lossy(field)
                            ),
                        })
                    }
                }
            }
            col += 1;
            if col > last_wanted && !check_all {
                line_end = memchr::memchr(b'\n', &body[i..]).map_or(body.len(), |e| i + e);
                break;
            }
        }
        if col <= last_wanted || (check_all && col != n_cols) {
            return Err(RowError {
                row,
                message: format!("row has {col} fields, the header names {n_cols} columns"),
            });
        }
        pos = line_end + 1;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scans_wanted_columns_only() {
        let body = b"1 2 0.5 3.25\n2 1 0.7 -1e-3\n";
        let mut out = vec![Vec::new(), Vec::new()];
        scan(body, 2, 4, &[3, 0], &mut out).unwrap();
        assert_eq!(out[0], vec![3.25, -1e-3]);
        assert_eq!(out[1], vec![1.0, 2.0]);
    }

    #[test]
    fn reports_bad_rows() {
        let mut out = vec![Vec::new()];
        let e = scan(b"1 2\n1 x\n", 2, 2, &[1], &mut out).unwrap_err();
        assert_eq!(e.row, 1);
        assert!(e.message.contains("'x'"));
        let e = scan(b"1 2\n1 2 3\n", 2, 2, &[1], &mut out).unwrap_err();
        assert!(e.message.contains("3 fields"));
        // A middle row missing a wanted column is caught too.
        let e = scan(b"1 2 3\n1\n1 2 3\n", 3, 3, &[1], &mut out).unwrap_err();
        assert_eq!(e.row, 1);
        assert!(e.message.contains("1 fields"));
        // Ids take the integer fast path; other numbers fast-float.
        let mut two = vec![Vec::new(), Vec::new()];
        scan(b"123456789 2.5e-3\n7 -0.5\n", 2, 2, &[0, 1], &mut two).unwrap();
        assert_eq!(two, vec![vec![123456789.0, 7.0], vec![2.5e-3, -0.5]]);
    }
}
