//! nom parsers for the header lines of a LAMMPS text dump frame:
//!
//! ```text
//! ITEM: TIMESTEP
//! 1000
//! ITEM: NUMBER OF ATOMS          (or NUMBER OF ENTRIES for dump local)
//! 256
//! ITEM: BOX BOUNDS xy xz yz pp pp pp   (or BOX BOUNDS pp pp pp)
//! xlo_bound xhi_bound xy
//! ylo_bound yhi_bound xz
//! zlo_bound zhi_bound yz
//! ITEM: ATOMS id type x y        (or ENTRIES c_prl[1] ...)
//! ```

use nom::bytes::complete::tag;
use nom::character::complete::{i64 as integer, space0, space1};
use nom::combinator::{all_consuming, opt, rest};
use nom::number::complete::double;
use nom::sequence::{delimited, preceded};
use nom::{IResult, Parser};

/// The text after `ITEM:` on an item line, trimmed.
pub fn item(line: &str) -> Option<&str> {
    let r: IResult<&str, &str> = preceded((tag("ITEM:"), space0), rest).parse(line);
    r.ok().map(|(_, s)| s.trim_end())
}

/// A line holding one integer.
pub fn integer_line(line: &str) -> Option<i64> {
    let r: IResult<&str, i64> =
        all_consuming(delimited(space0, integer, space0)).parse(line.trim_end());
    r.ok().map(|(_, v)| v)
}

/// A box bounds line: `lo hi` or `lo hi tilt`.
pub fn bounds_line(line: &str) -> Option<(f64, f64, Option<f64>)> {
    let r: IResult<&str, (f64, f64, Option<f64>)> = all_consuming((
        preceded(space0, double),
        preceded(space1, double),
        delimited(space0, opt(preceded(space0, double)), space0),
    ))
    .parse(line.trim_end());
    r.ok().map(|(_, v)| v)
}

/// `BOX BOUNDS [xy xz yz] f f f` → (triclinic, boundary flags for x, y, z).
pub fn box_item(item_text: &str) -> Option<(bool, [String; 3])> {
    let words: Vec<&str> = item_text.split_whitespace().collect();
    if words.len() < 2 || words[0] != "BOX" || words[1] != "BOUNDS" {
        return None;
    }
    let rest = &words[2..];
    let (triclinic, flags) = match rest {
        ["xy", "xz", "yz", f @ ..] => (true, f),
        f => (false, f),
    };
    if flags.len() != 3 {
        return None;
    }
    Some((
        triclinic,
        [
            flags[0].to_string(),
            flags[1].to_string(),
            flags[2].to_string(),
        ],
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_header_lines() {
        assert_eq!(item("ITEM: NUMBER OF ATOMS"), Some("NUMBER OF ATOMS"));
        assert_eq!(item("ATOMS"), None);
        assert_eq!(integer_line(" 1200 "), Some(1200));
        assert_eq!(integer_line("12x"), None);
        assert_eq!(
            bounds_line("-1.5e+01 2.5 0.3"),
            Some((-15.0, 2.5, Some(0.3)))
        );
        assert_eq!(bounds_line("0 10"), Some((0.0, 10.0, None)));
        assert_eq!(bounds_line("0 ten"), None);
        let (tri, flags) = box_item("BOX BOUNDS xy xz yz pp pp pp").unwrap();
        assert!(tri && flags[0] == "pp");
        let (tri, flags) = box_item("BOX BOUNDS pp fm pp").unwrap();
        assert!(!tri && flags[1] == "fm");
    }
}
