//! Text with sub- and superscripts (`P_{inf}`, `N^{1/2}`), measured and drawn.

use super::*;

/// A piece of a [`rich`] title: text at baseline level 0, subscript -1, superscript +1.
pub(crate) struct Piece {
    text: String,
    level: i8,
    /// Draw an over-dot (a time derivative, as in the shear rate): the combining
    /// dot U+0307 is not positioned by the glyph renderer, so we draw it.
    dot: bool,
}

impl Piece {
    fn new(level: i8) -> Piece {
        Piece {
            text: String::new(),
            level,
            dot: false,
        }
    }
}

/// Parse `P_{s}`, `N^{1/2ν}`, `f_t` (single character) and `γ\u{307}` (dotted) into pieces.
pub(crate) fn parse_rich(s: &str) -> Vec<Piece> {
    let mut out = vec![Piece::new(0)];
    let mut chars = s.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '_' || c == '^' {
            let level = if c == '_' { -1 } else { 1 };
            let mut piece = Piece::new(level);
            if chars.peek() == Some(&'{') {
                chars.next();
                for d in chars.by_ref() {
                    if d == '}' {
                        break;
                    }
                    piece.text.push(d);
                }
            } else if let Some(d) = chars.next() {
                piece.text.push(d);
            }
            out.push(piece);
            out.push(Piece::new(0));
        } else if c == '\u{0307}' {
            let last = out.last_mut().expect("non-empty");
            if let Some(base) = last.text.pop() {
                let level = last.level;
                out.push(Piece {
                    text: base.to_string(),
                    level,
                    dot: true,
                });
                out.push(Piece::new(level));
            }
        } else {
            out.last_mut().expect("non-empty").text.push(c);
        }
    }
    out.retain(|p| !p.text.is_empty());
    out
}

/// Draw a title with `_{sub}` and `^{sup}` markup centred on `centre`, upright or
/// (when `vertical`) reading bottom to top, as y-axis titles do.
pub(crate) fn rich<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &str,
    centre: (i32, i32),
    px: f64,
    vertical: bool,
    colour: &RGBColor,
) -> DrawResult<DB> {
    let pieces = parse_rich(s);
    let size_of = |p: &Piece| if p.level == 0 { px } else { px * 0.7 };
    let widths: Vec<f64> = pieces
        .iter()
        .map(|p| {
            area.estimate_text_size(&p.text, &font(size_of(p)))
                .map(|(w, _)| w as f64)
                .unwrap_or(0.0)
        })
        .collect();
    let total: f64 = widths.iter().sum();
    let mut along = -total / 2.0;
    for (p, w) in pieces.iter().zip(&widths) {
        // Offsets of the piece's centre from the title's centre line, in the text frame.
        let shift = match p.level {
            -1 => 0.32 * px,
            1 => -0.38 * px,
            _ => 0.0,
        };
        let mid = along + w / 2.0;
        let (x, y, transform) = if vertical {
            (
                centre.0 as f64 + shift,
                centre.1 as f64 - mid,
                FontTransform::Rotate270,
            )
        } else {
            (
                centre.0 as f64 + mid,
                centre.1 as f64 + shift,
                FontTransform::None,
            )
        };
        let style = font(size_of(p))
            .color(colour)
            .transform(transform)
            .pos(Pos::new(HPos::Center, VPos::Center));
        area.draw(&Text::new(p.text.clone(), (x as i32, y as i32), style))?;
        if p.dot {
            let size = size_of(p);
            let lift = 0.40 * size;
            let r = ((0.055 * size).round() as i32).max(2);
            let at = if vertical {
                ((x - lift) as i32, (y - 0.06 * size) as i32)
            } else {
                ((x + 0.06 * size) as i32, (y - lift) as i32)
            };
            area.draw(&Circle::new(at, r, colour.filled()))?;
        }
        along += w;
    }
    Ok(())
}

/// Width in pixels of a [`rich`] title.
pub(crate) fn rich_width<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &str,
    px: f64,
) -> f64 {
    parse_rich(s)
        .iter()
        .map(|p| {
            let size = if p.level == 0 { px } else { px * 0.7 };
            area.estimate_text_size(&p.text, &font(size))
                .map(|(w, _)| w as f64)
                .unwrap_or(0.0)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rich_titles_parse() {
        let p = parse_rich("P_{s} N^{1/2ν}x_t");
        let t: Vec<(&str, i8)> = p.iter().map(|p| (p.text.as_str(), p.level)).collect();
        assert_eq!(
            t,
            vec![
                ("P", 0),
                ("s", -1),
                (" N", 0),
                ("1/2ν", 1),
                ("x", 0),
                ("t", -1)
            ]
        );
    }
}
