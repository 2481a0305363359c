//! Legends: markers, swatches, rows and strips.

use super::*;

/// An entry of a legend strip.
pub(crate) enum Swatch {
    /// Marker and line of a data series.
    Series(RGBColor, Marker),
    /// Marker with an error bar (points drawn without a connecting line).
    Point(RGBColor, Marker),
    /// A dashed horizontal reference line.
    Dashed(RGBColor),
    /// A shaded band with a dashed centre line.
    Band(RGBColor),
    /// Short solid strokes of one or several colours (network links).
    Lines(Vec<RGBColor>),
    /// A fitted curve: solid line over its shaded error region.
    Fit(RGBColor),
    /// No swatch: the label alone (a heading).
    Text,
}

/// Marker shapes.
#[derive(Clone, Copy)]
pub(crate) enum Marker {
    Circle,
    Triangle,
    Square,
    Diamond,
}

/// Draw one marker of radius `r` px centred on `at` (backend pixels).
pub(crate) fn marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    m: Marker,
    at: (i32, i32),
    r: i32,
    colour: &RGBColor,
) -> DrawResult<DB> {
    let style = colour.filled();
    let (x, y) = at;
    match m {
        Marker::Circle => area.draw(&Circle::new(at, r, style)),
        Marker::Triangle => area.draw(&Polygon::new(
            vec![
                (x, y - r),
                (x - r, y + (r * 3) / 4),
                (x + r, y + (r * 3) / 4),
            ],
            style,
        )),
        Marker::Square => {
            let h = (r as f64 * 0.85) as i32;
            area.draw(&Rectangle::new([(x - h, y - h), (x + h, y + h)], style))
        }
        Marker::Diamond => area.draw(&Polygon::new(
            vec![(x, y - r), (x + r, y), (x, y + r), (x - r, y)],
            style,
        )),
    }
}

/// Width of a legend swatch: none for a heading, a marker's for points, a
/// short stroke otherwise.
pub(crate) fn swatch_width(swatch: &Swatch, px: f64) -> f64 {
    match swatch {
        Swatch::Text => 0.0,
        Swatch::Point(..) => 0.8 * px,
        _ => 2.2 * px,
    }
}

pub(crate) fn entry_widths<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &[(Swatch, String)],
    px: f64,
) -> Vec<f64> {
    entries
        .iter()
        .map(|(swatch, label)| {
            let sw = swatch_width(swatch, px);
            let gap = if sw > 0.0 { 0.4 * px } else { 0.0 };
            sw + gap + rich_width(root, label, px)
        })
        .collect()
}

/// Split legend entries into rows that fit `width` pixels.
pub(crate) fn legend_rows<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &[(Swatch, String)],
    width: i32,
    theme: &Theme,
) -> Vec<std::ops::Range<usize>> {
    let widths = entry_widths(root, entries, theme.text);
    let spacing = 1.3 * theme.text;
    let room = width as f64 - 2.0 * theme.text;
    let mut rows = Vec::new();
    let (mut start, mut used) = (0, 0.0);
    for (i, w) in widths.iter().enumerate() {
        let add = if i == start { *w } else { spacing + w };
        if i > start && used + add > room {
            rows.push(start..i);
            start = i;
            used = *w;
        } else {
            used += add;
        }
    }
    if start < entries.len() {
        rows.push(start..entries.len());
    }
    rows
}

/// Height of a [`legend`] of these entries in `width` pixels.
pub(crate) fn legend_height<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &[(Swatch, String)],
    width: i32,
    theme: &Theme,
) -> i32 {
    (legend_rows(root, entries, width, theme).len() as f64 * 1.5 * theme.text + 0.5 * theme.text)
        as i32
}

/// A legend of centred rows (wrapped to fit) starting at `y_top`.
pub(crate) fn legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &[(Swatch, String)],
    x_range: (i32, i32),
    y_top: i32,
    theme: &Theme,
) -> DrawResult<DB> {
    for (k, row) in legend_rows(root, entries, x_range.1 - x_range.0, theme)
        .into_iter()
        .enumerate()
    {
        let y = y_top + ((k as f64 + 0.5) * 1.5 * theme.text + 0.25 * theme.text) as i32;
        legend_strip(root, &entries[row], x_range, y, theme)?;
    }
    Ok(())
}

/// One legend entry's swatch between `sx0` and `sx1` at height `y`: a line with its
/// marker, a point with its error bar, a dashed line, a band, a fit's band and line,
/// or a row of coloured lines (nothing for text alone).
fn draw_swatch<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    swatch: &Swatch,
    (sx0, sx1): (i32, i32),
    y: i32,
    theme: &Theme,
) -> DrawResult<DB> {
    let px = theme.text;
    let r = (0.3 * px) as i32;
    match swatch {
        Swatch::Series(c, m) => {
            root.draw(&PathElement::new(
                vec![(sx0, y), (sx1, y)],
                c.stroke_width(theme.line),
            ))?;
            marker(root, *m, ((sx0 + sx1) / 2, y), r, c)?;
        }
        Swatch::Point(c, m) => {
            let mid = (sx0 + sx1) / 2;
            let bar = (0.45 * px) as i32;
            error_bar(
                root,
                mid,
                (y + bar, y - bar),
                r,
                c.stroke_width(theme.line.max(2)),
            )?;
            marker(root, *m, (mid, y), r, c)?;
        }
        Swatch::Dashed(c) => dashed(root, (sx0, y), (sx1, y), c, theme.line + 1)?,
        Swatch::Band(c) => {
            root.draw(&Rectangle::new(
                [(sx0, y - (0.4 * px) as i32), (sx1, y + (0.4 * px) as i32)],
                c.mix(0.55).filled(),
            ))?;
            dashed(root, (sx0, y), (sx1, y), &BLACK, theme.line)?;
        }
        Swatch::Fit(c) => {
            root.draw(&Rectangle::new(
                [(sx0, y - (0.4 * px) as i32), (sx1, y + (0.4 * px) as i32)],
                c.mix(0.25).filled(),
            ))?;
            root.draw(&PathElement::new(
                vec![(sx0, y), (sx1, y)],
                c.stroke_width(theme.line),
            ))?;
        }
        Swatch::Text => {}
        Swatch::Lines(colours) => {
            let k = colours.len().max(1) as f64;
            let step = (sx1 - sx0) as f64 / k;
            for (i, c) in colours.iter().enumerate() {
                let a = sx0 + (i as f64 * step) as i32;
                let b = sx0 + ((i as f64 + 0.8) * step) as i32;
                root.draw(&PathElement::new(
                    vec![(a, y), (b, y)],
                    c.stroke_width(theme.line * 3),
                ))?;
            }
        }
    }
    Ok(())
}

/// A horizontal legend strip centred in `(x0..x1, y)`: swatches and rich labels.
pub(crate) fn legend_strip<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    entries: &[(Swatch, String)],
    x_range: (i32, i32),
    y: i32,
    theme: &Theme,
) -> DrawResult<DB> {
    let px = theme.text;
    let gap = 0.4 * px;
    let spacing = 1.3 * px;
    let widths = entry_widths(root, entries, px);
    let total: f64 =
        widths.iter().sum::<f64>() + spacing * (entries.len().saturating_sub(1)) as f64;
    let mut x = (x_range.0 + x_range.1) as f64 / 2.0 - total / 2.0;
    for ((swatch, label), w) in entries.iter().zip(&widths) {
        let swatch_w = match swatch {
            Swatch::Text => -gap,
            _ => swatch_width(swatch, px),
        };
        let (sx0, sx1) = (x as i32, (x + swatch_w) as i32);
        draw_swatch(root, swatch, (sx0, sx1), y, theme)?;
        rich(
            root,
            label,
            ((x + swatch_w + gap + (w - swatch_w - gap) / 2.0) as i32, y),
            px,
            false,
            &BLACK,
        )?;
        x += w + spacing;
    }
    Ok(())
}
