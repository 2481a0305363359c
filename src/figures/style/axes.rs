//! Axis ranges, log-log charts, axis titles, frames and panel letters.

use super::*;

/// The whole decades enclosing `[lo, hi]` (both > 0), for a log axis that always
/// shows at least two labelled ticks.
pub(crate) fn decades_around(lo: f64, hi: f64) -> (f64, f64) {
    let a = lo.log10().floor();
    let mut b = hi.log10().ceil();
    if b <= a {
        b = a + 1.0;
    }
    (10f64.powf(a), 10f64.powf(b))
}

/// A log-axis range for data in `[lo, hi]`: padded by 0.15 decade so no point
/// sits on the frame, and widened to whole decades when it would otherwise hold
/// fewer than two labelled decades.
pub(crate) fn log_range(lo: f64, hi: f64) -> (f64, f64) {
    let pad = 10f64.powf(0.15);
    let (a, b) = (lo / pad, hi * pad);
    let decades_inside = (b.log10() - 1e-9).floor() - (a.log10() + 1e-9).ceil() + 1.0;
    if decades_inside >= 2.0 {
        return (a, b);
    }
    let (da, db) = decades_around(lo, hi);
    // Slightly beyond the decades, so their labels are drawn.
    (da.min(a) / 1.02, db.max(b) * 1.02)
}

/// `[lo, hi]` padded by `frac` of its width on both sides (and widened when flat).
pub(crate) fn padded(lo: f64, hi: f64, frac: f64) -> (f64, f64) {
    let w = hi - lo;
    if !positive(w) {
        let c = if lo.is_finite() { lo } else { 0.0 };
        let h = (c.abs() * 0.1).max(1e-3);
        return (c - h, c + h);
    }
    (lo - frac * w, hi + frac * w)
}

/// Minimum and maximum of the finite values (None when there are none).
pub(crate) fn finite_range(values: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
}

/// Result of drawing on backend `DB`.
pub(crate) type DrawResult<DB> =
    std::result::Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A chart on log-log axes.
pub(crate) type LogLogChart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;

/// A log-log chart filling `area` over `x` and `y`, with the margins and label areas of
/// every figure (y tick labels of up to `y_chars` characters); the caller draws the
/// mesh and ticks.
pub(crate) fn log_log_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    theme: &Theme,
    x: (f64, f64),
    y: (f64, f64),
    y_chars: usize,
) -> std::result::Result<LogLogChart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    ChartBuilder::on(area)
        .margin_top((0.5 * theme.text) as i32)
        .margin_right((0.9 * theme.text) as i32)
        .x_label_area_size(theme.x_label_area())
        .y_label_area_size(theme.y_label_area(y_chars))
        .build_cartesian_2d((x.0..x.1).log_scale(), (y.0..y.1).log_scale())
}

/// Pixel rectangle `(x0, y0, x1, y1)` of a chart's plotting area, in the
/// coordinates of the root drawing area.
pub(crate) type PixelRect = (i32, i32, i32, i32);

/// The pixel rectangle of a plotting area.
pub(crate) fn pixel_rect<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
    area: &DrawingArea<DB, CT>,
) -> PixelRect {
    let (x, y) = area.get_pixel_range();
    (x.start, y.start, x.end, y.end)
}

/// Axis titles of a panel whose chart fills `area`: `x` centred at the bottom of
/// the area, `y` rotated at its left edge, each the first of its alternatives that
/// fits beside the plot (a long descriptive title, then a short symbol).
pub(crate) fn axis_titles<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    area: PixelRect,
    plot: PixelRect,
    x: &[&str],
    y: &[&str],
    px: f64,
) -> DrawResult<DB> {
    let (x0, y0, x1, y1) = plot;
    let fits = |alts: &[&str], room: i32| -> String {
        alts.iter()
            .find(|t| rich_width(root, t, px) <= 0.96 * room as f64)
            .or(alts.last())
            .map(|t| t.to_string())
            .unwrap_or_default()
    };
    rich(
        root,
        &fits(x, x1 - x0),
        ((x0 + x1) / 2, (area.3 as f64 - 0.75 * px) as i32),
        px,
        false,
        &BLACK,
    )?;
    rich(
        root,
        &fits(y, y1 - y0),
        ((area.0 as f64 + 0.7 * px) as i32, (y0 + y1) / 2),
        px,
        true,
        &BLACK,
    )
}

/// A black frame around a plotting area (plotters draws only the left and bottom axes).
pub(crate) fn frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    plot: PixelRect,
) -> DrawResult<DB> {
    let (x0, y0, x1, y1) = plot;
    root.draw(&Rectangle::new(
        [(x0, y0), (x1 - 1, y1 - 1)],
        BLACK.stroke_width(2),
    ))
}

/// Panel letter ("A", "B", ...) at the upper-left corner of a panel's area,
/// left of the y tick labels.
pub(crate) fn panel_letter<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    area: PixelRect,
    letter: &str,
    theme: &Theme,
) -> DrawResult<DB> {
    let style = font(theme.text * 1.15).pos(Pos::new(HPos::Left, VPos::Top));
    root.draw(&Text::new(
        letter.to_string(),
        (area.0 + (0.15 * theme.text) as i32, area.1),
        style,
    ))
}
