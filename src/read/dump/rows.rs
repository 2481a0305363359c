//! Fast scanning of a frame's rows: whitespace-separated numbers, only the wanted
//! columns converted, the others skipped without conversion, and every row's fields
//! counted against the header's column line. This is the hot loop of the whole
//! analysis, so it works on bytes, finds field ends eight bytes at a time, and
//! allocates nothing per row.
//!
//! Numbers are read exactly as `str::parse::<f64>` reads them (correctly rounded):
//! plain integers (atom ids) and short decimals such as LAMMPS' `%.9g` output take
//! exact fast paths (below); everything else goes to fast-float2.

/// A problem at one row of a frame body.
#[derive(Debug, PartialEq)]
pub struct RowError {
    /// 0-based row index within the body.
    pub row: usize,
    /// What was wrong.
    pub message: String,
}

/// 10^k for k = 0..=22: every one is exactly representable in an f64.
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Whether the eight bytes of `v` are all ASCII digits.
#[inline]
fn is_8digits(v: u64) -> bool {
    let a = v.wrapping_add(0x4646_4646_4646_4646);
    let b = v.wrapping_sub(0x3030_3030_3030_3030);
    (a | b) & HIGHS == 0
}

/// The value of eight ASCII digits loaded little-endian (first digit lowest), in three
/// multiplications (the SWAR step of fast_float and simdjson).
#[inline]
fn parse_8digits(v: u64) -> u64 {
    const MASK: u64 = 0x0000_00FF_0000_00FF;
    const MUL1: u64 = 0x000F_4240_0000_0064; // 100 + (1000000 << 32)
    const MUL2: u64 = 0x0000_2710_0000_0001; // 1 + (10000 << 32)
    let v = v.wrapping_sub(0x3030_3030_3030_3030);
    let v = v.wrapping_mul(10).wrapping_add(v >> 8);
    (v & MASK)
        .wrapping_mul(MUL1)
        .wrapping_add(((v >> 16) & MASK).wrapping_mul(MUL2))
        >> 32
}

/// The digits of `s` from `i` on appended to `m`: (index after them, new m), or None
/// when m would overflow a u64.
#[inline]
fn digits(s: &[u8], mut i: usize, mut m: u64) -> Option<(usize, u64)> {
    while let Some(chunk) = s.get(i..).and_then(|t| t.first_chunk::<8>()) {
        let v = u64::from_le_bytes(*chunk);
        if !is_8digits(v) {
            break;
        }
        m = m.checked_mul(100_000_000)?.checked_add(parse_8digits(v))?;
        i += 8;
    }
    while let Some(&b) = s.get(i) {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        m = m.checked_mul(10)?.checked_add(d as u64)?;
        i += 1;
    }
    Some((i, m))
}

/// The exact fast path for a decimal `[+-]?D+(.D+)?([eE][+-]?D+)?` whose digits, as
/// an integer m, are at most 2^53: m and a power of ten 10^k with |k| <= 22 are both
/// exact f64s, so one IEEE multiplication or division gives the correctly rounded
/// value (Clinger's fast path), the same number every correct parser gives. None when
/// the field is not of that shape or out of that range (the caller then asks
/// fast-float2, which also decides what is not a number).
#[inline]
fn parse_short_decimal(field: &[u8]) -> Option<f64> {
    let (negative, s) = match field.first()? {
        b'-' => (true, &field[1..]),
        b'+' => (false, &field[1..]),
        _ => (false, field),
    };
    let (mut i, mut m) = digits(s, 0, 0)?;
    if i == 0 {
        return None;
    }
    let mut exp10: i64 = 0;
    if s.get(i) == Some(&b'.') {
        let start = i + 1;
        (i, m) = digits(s, start, m)?;
        if i == start {
            return None;
        }
        exp10 -= (i - start) as i64;
    }
    if matches!(s.get(i), Some(b'e' | b'E')) {
        i += 1;
        let exp_negative = match s.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let start = i;
        let mut e: i64 = 0;
        while let Some(&b) = s.get(i) {
            let d = b.wrapping_sub(b'0');
            if d > 9 || i - start >= 4 {
                break;
            }
            e = e * 10 + d as i64;
            i += 1;
        }
        if i == start {
            return None;
        }
        exp10 += if exp_negative { -e } else { e };
    }
    if i != s.len() || m > 1 << 53 || !(-22..=22).contains(&exp10) {
        return None;
    }
    let v = m as f64;
    let v = if exp10 < 0 {
        v / POW10[(-exp10) as usize]
    } else {
        v * POW10[exp10 as usize]
    };
    Some(if negative { -v } else { v })
}

/// Parse one field: a fast path for plain non-negative integers (atom ids), the exact
/// short-decimal path, else fast-float2 (which also reads `nan`/`inf`; the caller
/// decides what is valid).
#[inline]
fn parse_field(field: &[u8]) -> Option<f64> {
    if !field.is_empty() && field.len() <= 15 && field.iter().all(u8::is_ascii_digit) {
        let mut v = 0u64;
        for &b in field {
            v = v * 10 + (b - b'0') as u64;
        }
        return Some(v as f64);
    }
    parse_short_decimal(field).or_else(|| fast_float2::parse::<f64, _>(field).ok())
}

/// `len` (1..=8) ASCII digits at `body[at..at + len]`, read as one word when 8 bytes
/// are there to load: the digits shifted to the word's top, '0's below them (leading
/// zeros), so [`parse_8digits`] reads them at once. None when they are not all digits
/// or the word would run past the body.
#[inline(always)]
fn digits_word(body: &[u8], at: usize, len: usize) -> Option<u64> {
    debug_assert!((1..=8).contains(&len));
    let word = body.get(at..at + 8)?;
    let w = u64::from_le_bytes(word.try_into().ok()?);
    let shift = 8 * (8 - len) as u32;
    // the field's bytes, moved up; below them '0' bytes (shift 0: no room for any)
    let low_zeros = 0x3030_3030_3030_3030u64
        .checked_shr(64 - shift)
        .unwrap_or(0);
    let v = w.checked_shl(shift).unwrap_or(0) | low_zeros;
    is_8digits(v).then(|| parse_8digits(v))
}

/// The field `body[start..end]` as a number: [`parse_field`]'s value, bit for bit,
/// with word-at-a-time paths for what LAMMPS writes most: ids (up to 8 digits) and
/// `[-]I.F` decimals (up to 8 integer and 16 fraction digits, no exponent), which go
/// through the same exact product as [`parse_short_decimal`]. Everything else goes to
/// [`parse_field`].
#[inline(always)]
fn parse_known(body: &[u8], start: usize, end: usize) -> Option<f64> {
    let len = end - start;
    if (1..=8).contains(&len) {
        if let Some(v) = digits_word(body, start, len) {
            return Some(v as f64);
        }
    }
    if let Some(v) = decimal_words(body, start, end) {
        return Some(v);
    }
    parse_field(&body[start..end])
}

/// The index of the first '.' in `window` (at most 9 bytes), by one word when 8 bytes
/// are there: a zero byte of `w ^ '.'s` flagged by `(x - 0x01..) & !x & 0x80..` (the
/// lowest flag is always a true one). memchr's vectorised dispatch cost ~70
/// instructions a call on these few bytes, 7% of a whole analysis of a lattice dump.
#[inline(always)]
fn point_in(window: &[u8]) -> Option<usize> {
    if let Some(chunk) = window.first_chunk::<8>() {
        let x = u64::from_le_bytes(*chunk) ^ (ONES * b'.' as u64);
        let flagged = x.wrapping_sub(ONES) & !x & HIGHS;
        if flagged != 0 {
            return Some((flagged.trailing_zeros() / 8) as usize);
        }
        return (window.get(8) == Some(&b'.')).then_some(8);
    }
    window.iter().position(|&b| b == b'.')
}

/// `[-]I.F` with 1..=8 digits I and 1..=19 digits F, by words; None otherwise. Up to
/// 2^53 the digits as an integer m give the exact product of [`parse_short_decimal`];
/// above (the 17 significant digits of a shortest round-trip f64, e.g. Rust's or
/// Python's `repr`), the field goes straight to fast-float2 (Eisel-Lemire), not
/// through [`parse_field`]'s paths that would each reject it first.
#[inline(always)]
fn decimal_words(body: &[u8], start: usize, end: usize) -> Option<f64> {
    let negative = body.get(start) == Some(&b'-');
    let int_start = start + negative as usize;
    // the point within the first 9 bytes of the digits
    let window = body.get(int_start..end.min(int_start + 9))?;
    let int_len = point_in(window)?;
    let frac_start = int_start + int_len + 1;
    let frac_len = end.checked_sub(frac_start)?;
    if int_len == 0 || !(1..=19).contains(&frac_len) {
        return None;
    }
    let int = digits_word(body, int_start, int_len)?;
    let m = if frac_len <= 8 {
        int * POW10_U64[frac_len] + digits_word(body, frac_start, frac_len)?
    } else if frac_len <= 16 {
        let high = digits_word(body, frac_start, 8)?;
        let low = digits_word(body, frac_start + 8, frac_len - 8)?;
        int.checked_mul(POW10_U64[frac_len])?
            .checked_add(high * POW10_U64[frac_len - 8] + low)?
    } else {
        // 17..=19 fraction digits: all digits (checked here, so that fast-float2 gets
        // only a well-formed decimal), and the value from fast-float2 when m is not exact
        let high = digits_word(body, frac_start, 8)?;
        let mid = digits_word(body, frac_start + 8, 8)?;
        let low = digits_word(body, frac_start + 16, frac_len - 16)?;
        let frac = (high * 100_000_000 + mid)
            .checked_mul(POW10_U64[frac_len - 16])?
            .checked_add(low)?;
        match int
            .checked_mul(POW10_U64[frac_len])
            .and_then(|i| i.checked_add(frac))
        {
            Some(m) if m <= 1 << 53 => m,
            _ => return fast_float2::parse::<f64, _>(&body[start..end]).ok(),
        }
    };
    if m > 1 << 53 {
        return None;
    }
    let v = m as f64 / POW10[frac_len];
    Some(if negative { -v } else { v })
}

/// 10^k for k = 0..=19 as integers.
const POW10_U64: [u64; 20] = [
    1,
    10,
    100,
    1_000,
    10_000,
    100_000,
    1_000_000,
    10_000_000,
    100_000_000,
    1_000_000_000,
    10_000_000_000,
    100_000_000_000,
    1_000_000_000_000,
    10_000_000_000_000,
    100_000_000_000_000,
    1_000_000_000_000_000,
    10_000_000_000_000_000,
    100_000_000_000_000_000,
    1_000_000_000_000_000_000,
    10_000_000_000_000_000_000,
];

/// Bytes between fields (a newline ends the row).
#[inline]
fn is_blank(b: u8) -> bool {
    b == b' ' || b == b'\t' || b == b'\r'
}

/// A byte that ends a field.
#[inline]
fn ends_field(b: u8) -> bool {
    is_blank(b) || b == b'\n'
}

const ONES: u64 = 0x0101_0101_0101_0101;
const HIGHS: u64 = 0x8080_8080_8080_8080;

/// The end of the field starting at `i` (the index of its first blank or newline, or
/// the body's end). Eight bytes at a time: a byte <= 0x20 is flagged by
/// `(w - 0x21..) & !w & 0x80..` (the lowest flagged byte is always a true one, since a
/// borrow only runs upwards from one), and checked to be a separator (a stray control
/// byte stays inside the field, as the byte-wise test had it).
#[inline]
fn field_end(body: &[u8], mut i: usize) -> usize {
    while let Some(chunk) = body.get(i..).and_then(|s| s.first_chunk::<8>()) {
        let w = u64::from_le_bytes(*chunk);
        let flagged = w.wrapping_sub(0x21 * ONES) & !w & HIGHS;
        if flagged == 0 {
            i += 8;
            continue;
        }
        let k = i + (flagged.trailing_zeros() / 8) as usize;
        if ends_field(body[k]) {
            return k;
        }
        i = k + 1;
    }
    while i < body.len() && !ends_field(body[i]) {
        i += 1;
    }
    i
}

/// Parse `n_rows` rows of `n_cols` fields from `body`, writing the fields listed in
/// `wanted` (column indices, any order) into `out[k]` for `wanted[k]`.
///
/// Every row must hold exactly `n_cols` fields (the header's column count): a row
/// with a field more or less is an error naming the row and both counts. Fields not
/// wanted are counted and skipped, never converted.
///
/// Fields are found 64 bytes at a time (`scan_blocks`); a body that this does not
/// read cleanly (a bad row, a last row without its newline) is read again field by
/// field, which gives the same numbers and names what is wrong.
pub fn scan(
    body: &[u8],
    n_rows: usize,
    n_cols: usize,
    wanted: &[usize],
    out: &mut [Vec<f64>],
) -> Result<(), RowError> {
    debug_assert_eq!(wanted.len(), out.len());
    let slot = column_slots(n_cols, wanted);
    let empty = |out: &mut [Vec<f64>]| {
        for o in out.iter_mut() {
            o.clear();
            o.reserve(n_rows);
        }
    };
    empty(out);
    if scan_blocks(body, n_rows, n_cols, &slot, out).is_some() {
        return Ok(());
    }
    empty(out);
    scan_fieldwise(body, n_rows, n_cols, &slot, out)
}

/// `slot[c]`: which output receives column `c` (`usize::MAX`: none), for every column a
/// row has or `wanted` names.
fn column_slots(n_cols: usize, wanted: &[usize]) -> Vec<usize> {
    let mut slot = vec![usize::MAX; n_cols.max(wanted.iter().map(|&c| c + 1).max().unwrap_or(0))];
    for (k, &c) in wanted.iter().enumerate() {
        slot[c] = k;
    }
    slot
}

/// Bit `j` set where `block[j]` separates fields (a blank or a newline), and where it
/// is a newline. SSE2 (every x86_64) compares 16 bytes at once.
#[inline]
fn separators(block: &[u8; 64]) -> (u64, u64) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{
            __m128i, _mm_cmpeq_epi8, _mm_loadu_si128, _mm_movemask_epi8, _mm_or_si128,
            _mm_set1_epi8,
        };
        // SAFETY: SSE2 is part of the x86_64 baseline, so these intrinsics always run;
        // each load reads bytes 16q..16q+16 of the 64-byte array (no alignment needed).
        unsafe {
            let (space, tab, cr, nl) = (
                _mm_set1_epi8(b' ' as i8),
                _mm_set1_epi8(b'\t' as i8),
                _mm_set1_epi8(b'\r' as i8),
                _mm_set1_epi8(b'\n' as i8),
            );
            let (mut sep, mut newline) = (0u64, 0u64);
            for q in 0..4 {
                let v = _mm_loadu_si128(block.as_ptr().add(16 * q) as *const __m128i);
                let n = _mm_cmpeq_epi8(v, nl);
                let blank = _mm_or_si128(
                    _mm_or_si128(_mm_cmpeq_epi8(v, space), _mm_cmpeq_epi8(v, tab)),
                    _mm_cmpeq_epi8(v, cr),
                );
                let n_bits = _mm_movemask_epi8(n) as u16 as u64;
                let s_bits = _mm_movemask_epi8(_mm_or_si128(blank, n)) as u16 as u64;
                newline |= n_bits << (16 * q);
                sep |= s_bits << (16 * q);
            }
            (sep, newline)
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let (mut sep, mut newline) = (0u64, 0u64);
        for (j, &b) in block.iter().enumerate() {
            sep |= (ends_field(b) as u64) << j;
            newline |= ((b == b'\n') as u64) << j;
        }
        (sep, newline)
    }
}

/// [`scan`]'s fast path: the body's separators 64 bytes at a time, and from their bit
/// masks where every field starts and ends, so a byte is looked at once to find the
/// fields; each wanted field is then read by [`parse_known`] (bit for bit
/// [`parse_field`], as field by field). Fields go to `out[slot[c]]` for column `c`
/// ([`column_slots`]); `out` starts empty. `Some` only when all `n_rows` rows end in a
/// newline, each with `n_cols` fields, and every wanted field is a number; `None`
/// leaves `out` to be emptied and refilled.
fn scan_blocks(
    body: &[u8],
    n_rows: usize,
    n_cols: usize,
    slot: &[usize],
    out: &mut [Vec<f64>],
) -> Option<()> {
    if n_rows == 0 {
        return Some(());
    }
    let (mut row, mut col, mut field_start) = (0usize, 0usize, 0usize);
    // whether the byte before the block separates: the body starts as after a newline
    let mut sep_before = 1u64;
    let mut padded = [b' '; 64];
    for (b, chunk) in body.chunks(64).enumerate() {
        let block: &[u8; 64] = match chunk.try_into() {
            Ok(full) => full,
            Err(_) => {
                // the last, short block: blanks after the body end its last field
                padded[..chunk.len()].copy_from_slice(chunk);
                &padded
            }
        };
        let (sep, newline) = separators(block);
        let shifted = (sep << 1) | sep_before;
        let starts = !sep & shifted;
        let ends = sep & !shifted;
        sep_before = sep >> 63;
        let mut events = starts | ends | newline;
        while events != 0 {
            let j = events.trailing_zeros();
            let bit = 1u64 << j;
            events &= events - 1;
            let at = b * 64 + j as usize;
            if starts & bit != 0 {
                field_start = at;
                continue;
            }
            if ends & bit != 0 {
                // a field ends here (at the padding past the body's end, too)
                let k = *slot.get(col)?;
                if k != usize::MAX {
                    out[k].push(parse_known(body, field_start, at.min(body.len()))?);
                }
                col += 1;
            }
            if newline & bit != 0 {
                if col != n_cols {
                    return None;
                }
                row += 1;
                if row == n_rows {
                    return Some(());
                }
                col = 0;
            }
        }
    }
    None // fewer newlines than rows: let the field-by-field scan decide
}

/// [`scan`] one field after another: the reference for [`scan_blocks`], and what
/// names a bad row.
fn scan_fieldwise(
    body: &[u8],
    n_rows: usize,
    n_cols: usize,
    slot: &[usize],
    out: &mut [Vec<f64>],
) -> Result<(), RowError> {
    let mut i = 0usize;
    for row in 0..n_rows {
        let row_start = i;
        let mut col = 0usize;
        loop {
            while i < body.len() && is_blank(body[i]) {
                i += 1;
            }
            if i >= body.len() || body[i] == b'\n' {
                break;
            }
            let start = i;
            i = field_end(body, i);
            if let Some(&k) = slot.get(col).filter(|&&k| k != usize::MAX) {
                let field = &body[start..i];
                match parse_field(field) {
                    Some(v) => out[k].push(v),
                    None if body[row_start..].starts_with(b"ITEM:") => {
                        return Err(header_as_row(body, row_start, row, n_rows))
                    }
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
        }
        if col != n_cols && body[row_start..].starts_with(b"ITEM:") {
            return Err(header_as_row(body, row_start, row, n_rows));
        }
        if col != n_cols {
            return Err(RowError {
                row,
                message: format!("row has {col} fields, the header names {n_cols} columns"),
            });
        }
        // past the newline
        i += 1;
    }
    Ok(())
}

/// A frame header met where a row should be: the header's row count is too large.
fn header_as_row(body: &[u8], start: usize, row: usize, n_rows: usize) -> RowError {
    let end = memchr::memchr(b'\n', &body[start..]).map_or(body.len(), |k| start + k);
    RowError {
        row,
        message: format!(
            "found '{}', a frame header, as row {} of the {n_rows} rows the header announced \
             (is that count wrong?)",
            String::from_utf8_lossy(&body[start..end]),
            row + 1
        ),
    }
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
        // A header where a row should be: the row count was too large.
        let e = scan(b"1 2\nITEM: TIMESTEP\n", 2, 2, &[1], &mut out).unwrap_err();
        assert_eq!(e.row, 1);
        assert!(e
            .message
            .contains("'ITEM: TIMESTEP', a frame header, as row 2 of the 2 rows"));
        // A middle row missing a wanted column is caught too.
        let e = scan(b"1 2 3\n1\n1 2 3\n", 3, 3, &[1], &mut out).unwrap_err();
        assert_eq!(e.row, 1);
        assert!(e.message.contains("1 fields"));
        // A middle row with a field more is caught too (issue 13: it was accepted).
        let e = scan(b"1 2 3\n1 2 3 4\n1 2 3\n", 3, 3, &[0], &mut out).unwrap_err();
        assert_eq!(e.row, 1);
        assert!(e.message.contains("4 fields") && e.message.contains("3 columns"));
        // Ids take the integer fast path; other numbers fast-float.
        let mut two = vec![Vec::new(), Vec::new()];
        scan(b"123456789 2.5e-3\n7 -0.5\n", 2, 2, &[0, 1], &mut two).unwrap();
        assert_eq!(two, vec![vec![123456789.0, 7.0], vec![2.5e-3, -0.5]]);
    }

    /// Tabs, carriage returns, trailing blanks and fields longer than a word split as
    /// single spaces do; a stray control byte stays inside its field (and is then not
    /// a number).
    #[test]
    fn fields_split_on_blanks_only() {
        let body = b"12345678901234 \t-0.000123456789e+02  7\r\n\t1 2.5 3 \n";
        let mut out = vec![Vec::new(), Vec::new(), Vec::new()];
        scan(body, 2, 3, &[0, 1, 2], &mut out).unwrap();
        assert_eq!(out[0], vec![12345678901234.0, 1.0]);
        assert_eq!(out[1], vec![-0.0123456789, 2.5]);
        assert_eq!(out[2], vec![7.0, 3.0]);
        let e = scan(b"1 0.5\x0b7 3\n", 1, 3, &[1], &mut out[..1]).unwrap_err();
        assert!(e.message.contains("column 2"), "{}", e.message);
        let e = scan(b"1 2 3", 1, 2, &[0], &mut out[..1]).unwrap_err();
        assert!(e.message.contains("3 fields"), "{}", e.message);
    }

    /// The fast paths read every number as the standard library's correctly rounded
    /// parser does (an independent implementation), bit for bit, and refuse what it
    /// refuses.
    #[test]
    fn numbers_read_as_the_standard_parser_reads_them() {
        for s in [
            "0",
            "-0",
            "-0.0",
            "+1.5",
            "1e22",
            "1e23",
            "9007199254740993",
            "0.1",
            "1.",
            ".5",
            "5e",
            "e5",
            "-",
            "",
            "1e-05",
            "2.22507385850720138e-308",
            "1.7976931348623157e308",
            "0.0190419075",
            "-5.0000000000000000e-01",
            "nan",
            "inf",
            "-infinity",
            "1_0",
            "0x10",
            "12345678901234567890123",
            "123456789012345678.9",
            "9.999999999999999999e22",
        ] {
            let ours = parse_field(s.as_bytes());
            let std = s.parse::<f64>().ok();
            match (ours, std) {
                (Some(a), Some(b)) => assert!(
                    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                    "{s}: {a} vs {b}"
                ),
                (None, None) => {}
                (a, b) => {
                    // fast-float2 alone may accept or refuse forms std spells otherwise
                    // ("1.", ".5"); the fast path itself never decides those
                    assert_eq!(
                        parse_short_decimal(s.as_bytes()),
                        None,
                        "{s}: {a:?} vs {b:?}"
                    )
                }
            }
        }
    }

    #[test]
    fn long_decimals_by_words_read_as_std() {
        // what parse_known's word paths see: up to 8 integer and 19 fraction digits,
        // the 17 significant digits of a shortest round-trip f64 among them (above
        // 2^53 as an integer: fast-float2; below: the exact product), signs, and short
        // fields that leave fewer than 8 bytes to load
        use rand::{Rng, SeedableRng};
        let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
        let mut long = 0;
        for _ in 0..20_000 {
            let v: f64 = rng.random::<f64>() * 10f64.powi(rng.random_range(-3..8));
            for s in [
                format!("{v}"),
                format!("-{v}"),
                format!("{v:.17}"),
                format!("{v:.19}"),
                format!("{v:.2}"),
            ] {
                for pad in ["        \n", "\n"] {
                    let body = format!("{s}{pad}");
                    let ours = parse_known(body.as_bytes(), 0, s.len());
                    let std = s.parse::<f64>().ok();
                    assert_eq!(ours.map(f64::to_bits), std.map(f64::to_bits), "{s:?}");
                }
                long += usize::from(s.split('.').nth(1).is_some_and(|f| f.len() >= 17));
            }
        }
        assert!(long > 20_000, "{long}");
        assert_eq!(point_in(b"12345678."), Some(8));
        assert_eq!(point_in(b"123456789"), None);
        assert_eq!(point_in(b"1.5"), Some(1));
        assert_eq!(point_in(b"0.1234567"), Some(1));
    }

    #[test]
    fn eight_digits_at_once() {
        for text in ["00000000", "12345678", "99999999", "00000001", "10000000"] {
            let v = u64::from_le_bytes(text.as_bytes().try_into().unwrap());
            assert!(is_8digits(v));
            assert_eq!(parse_8digits(v), text.parse::<u64>().unwrap());
        }
        for text in ["1234567.", "/2345678", ":2345678", "1234567 ", "-1234567"] {
            let v = u64::from_le_bytes(text.as_bytes().try_into().unwrap());
            assert!(!is_8digits(v), "{text}");
        }
    }

    /// What `scan` must give: each row split on blanks, every wanted field read by
    /// `parse_field` alone (the reference for the in-place fast path).
    fn scan_by_fields(body: &[u8], n_cols: usize, wanted: &[usize]) -> Option<Vec<Vec<f64>>> {
        let mut out = vec![Vec::new(); wanted.len()];
        for line in body.split(|&b| b == b'\n').filter(|l| !l.is_empty()) {
            let fields: Vec<&[u8]> = line
                .split(|&b| is_blank(b))
                .filter(|f| !f.is_empty())
                .collect();
            if fields.len() != n_cols {
                return None;
            }
            for (k, &c) in wanted.iter().enumerate() {
                out[k].push(parse_field(fields[c])?);
            }
        }
        Some(out)
    }

    proptest::proptest! {
        /// Random decimals as LAMMPS' %g and %.Ng, and as printed by Rust, read back to the
        /// same bits as the standard library reads them.
        #[test]
        fn random_decimals_match_std(
            mantissa in 0u64..=u64::MAX,
            digits in 1usize..=20,
            exp in -40i32..=40,
            negative in proptest::bool::ANY,
            form in 0u8..3,
        ) {
            let m = mantissa % 10u64.pow(digits.min(19) as u32);
            let sign = if negative { "-" } else { "" };
            let text = match form {
                0 => format!("{sign}{m}e{exp}"),
                1 => {
                    let t = m.to_string();
                    let cut = (t.len() / 2).max(1);
                    format!("{sign}{}.{}0e{exp:+03}", &t[..cut], &t[cut..])
                }
                _ => {
                    let v = f64::from_bits(mantissa);
                    let v = if v.is_finite() { v } else { m as f64 };
                    format!("{}", if negative { -v } else { v })
                }
            };
            let std = text.parse::<f64>().ok();
            let ours = parse_field(text.as_bytes());
            proptest::prop_assert_eq!(ours.map(f64::to_bits), std.map(f64::to_bits), "{}", text);
        }

        /// Rows of numbers in LAMMPS' and other spellings, with stray bytes, read by
        /// `scan` exactly as field by field through `parse_field` (or refused by both).
        #[test]
        fn scan_reads_rows_as_field_by_field(
            cells in proptest::collection::vec((0u64..=u64::MAX, 0u8..8, -30i32..30), 6..400),
            garbage in proptest::option::weighted(0.3, (0usize..400, 8u8..11)),
            wanted_mask in 1u8..8,
            gaps in proptest::collection::vec(0u8..4, 400),
        ) {
            let n_cols = 3;
            let mut body = Vec::new();
            for (k, &(m, form, e)) in cells.iter().enumerate() {
                // at most one cell is not a number (forms 8-10), so most bodies parse
                let form = match garbage {
                    Some((at, bad)) if at == k => bad,
                    _ => form,
                };
                let text = match form {
                    0 => (m % 100_000).to_string(),
                    1 => m.to_string(),
                    2 => format!("{}.{}", m % 1000, m % 1_000_000_007),
                    3 => format!("-{}e{e}", m % 10_000_000),
                    4 => format!("{:e}", f64::from_bits(m).abs().min(1e300)),
                    5 => format!("0.{:09}", m % 1_000_000_000),
                    6 => format!("-{}.{:012}", m % 100_000_000, m % 1_000_000_000_007),
                    7 => format!("{}", f64::from_bits(m).abs().min(1e300) * if m % 2 == 0 { 1.0 } else { -1.0 }),
                    8 => format!("{}x", m % 100),
                    9 => format!("{}\x0b{}", m % 10, m % 7),
                    _ => format!("{}.", m % 100),
                };
                body.extend_from_slice(text.as_bytes());
                let sep: &[u8] = if k % n_cols == n_cols - 1 {
                    [&b"\n"[..], b" \n", b"\r\n", b"\t\n"][gaps[k] as usize]
                } else {
                    [&b" "[..], b"  ", b"\t", b" \t "][gaps[k] as usize]
                };
                body.extend_from_slice(sep);
            }
            let rows = cells.len() / n_cols;
            let body = {
                // whole rows only
                let mut cut = 0;
                for (k, nl) in memchr::memchr_iter(b'\n', &body).enumerate() {
                    if k + 1 == rows {
                        cut = nl + 1;
                    }
                }
                &body[..cut]
            };
            let wanted: Vec<usize> = (0..n_cols).filter(|c| wanted_mask & (1 << c) != 0).collect();
            let mut out = vec![Vec::new(); wanted.len()];
            let ours = scan(body, rows, n_cols, &wanted, &mut out).ok().map(|_| out);
            let reference = scan_by_fields(body, n_cols, &wanted);
            let bits = |v: &Option<Vec<Vec<f64>>>| {
                v.as_ref().map(|o| o.iter().map(|c| c.iter().map(|x| x.to_bits()).collect::<Vec<_>>()).collect::<Vec<_>>())
            };
            proptest::prop_assert_eq!(bits(&ours), bits(&reference));
            // the 64-byte block path itself: it reads every body that parses (whose rows
            // all end in a newline, as here), with the same numbers
            let mut blocks = vec![Vec::new(); wanted.len()];
            let slot = column_slots(n_cols, &wanted);
            let fast = scan_blocks(body, rows, n_cols, &slot, &mut blocks).map(|_| blocks);
            proptest::prop_assert_eq!(bits(&fast), bits(&reference));
        }
    }
}
