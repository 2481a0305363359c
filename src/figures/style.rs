//! The look shared by every figure: the embedded font, sizes that stay legible at
//! print size, palettes, tick formats, titles with sub- and superscripts, and the
//! one place that turns a drawing into a PNG and an SVG file.

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontTransform;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Font family every text element uses (registered from the embedded bytes).
pub(crate) const FONT: &str = "sans-serif";

/// DejaVu Sans 2.37, see `assets/README` for its origin and license.
static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Register the embedded font with plotters' `ab_glyph` renderer, once.
pub(crate) fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(Error::Invalid(
            "the embedded font assets/DejaVuSans.ttf could not be parsed".into(),
        ))
    }
}

/// Font sizes of one figure, scaled with its width so that a figure printed at
/// the width of a page column keeps ~9 pt text (28 px at 1600 px wide or more).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Theme {
    /// Axis titles, legends, panel letters (px).
    pub text: f64,
    /// Tick labels (px).
    pub tick: f64,
    /// Inset text (px).
    pub small: f64,
    /// Line width of data curves (px).
    pub line: u32,
}

impl Theme {
    /// Sizes for a figure `width` pixels wide: 35 px text (which plotters renders
    /// with a ~28 px em) up to 2100 px, then 1.7% of the width.
    pub fn for_width(width: u32) -> Theme {
        let text = (0.0168 * width as f64).max(35.0);
        Theme {
            text,
            tick: text * 0.9,
            small: text * 0.8,
            line: ((text / 14.0).round() as u32).max(2),
        }
    }

    /// Height of the tick-label row under an x axis plus the axis title (px).
    pub fn x_label_area(&self) -> i32 {
        (1.5 * self.tick + 1.9 * self.text) as i32
    }

    /// Width of the tick-label column left of a y axis, for labels of up to
    /// `chars` characters, plus the axis title (px).
    pub fn y_label_area(&self, chars: usize) -> i32 {
        (chars.max(1) as f64 * 0.5 * self.tick + 0.5 * self.text + 1.5 * self.text) as i32
    }
}

/// One colour per system size (Matplotlib's tab10 order, which prints and
/// projects well and stays distinguishable for the common colour deficiencies).
pub(crate) fn size_colour(index: usize) -> RGBColor {
    TAB10[index % TAB10.len()]
}

/// Matplotlib's tab10 palette.
pub(crate) const TAB10: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Colour of the shaded rigidity-percolation band.
pub(crate) const BAND: RGBColor = RGBColor(190, 190, 190);
/// Colour of the random-percolation reference line.
pub(crate) const RANDOM_PERC: RGBColor = RGBColor(200, 60, 40);
/// Colour of measured exponents.
pub(crate) const DATA: RGBColor = RGBColor(31, 80, 160);

/// Text style of `px` pixels.
pub(crate) fn font(px: f64) -> TextStyle<'static> {
    (FONT, px).into_font().color(&BLACK)
}

/// Format a tick value compactly: at most `digits` significant digits, no
/// trailing zeros, scientific notation for very small or large magnitudes.
pub(crate) fn fmt_tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e4).contains(&a) {
        return fmt_power(v);
    }
    let s = format!("{:.4}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    if s == "-0" {
        "0".into()
    } else {
        s.replace('-', "\u{2212}")
    }
}

/// Decimals that print every tick of a linear axis over `[lo, hi]` with about
/// `n` ticks alike (plotters steps by 1, 2 or 5 times a power of ten).
pub(crate) fn tick_decimals(lo: f64, hi: f64, n: usize) -> usize {
    let raw = ((hi - lo).abs() / n.max(1) as f64).max(1e-12);
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * 10f64.powf(raw.log10().floor()))
        .find(|s| *s >= raw * 0.999)
        .unwrap_or(raw);
    (-step.log10().floor()).max(0.0) as usize
}

/// A tick label with `decimals` fixed decimals (a true minus sign).
pub(crate) fn fmt_fixed(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    let zero = s
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.');
    if zero {
        s.trim_start_matches('-').to_string()
    } else {
        s.replace('-', "\u{2212}")
    }
}

/// Longest tick label of a linear axis over `[lo, hi]` printed with `decimals`.
pub(crate) fn label_chars(lo: f64, hi: f64, decimals: usize) -> usize {
    [lo, hi, (lo + hi) / 2.0]
        .iter()
        .map(|v| fmt_fixed(*v, decimals).chars().count())
        .max()
        .unwrap_or(1)
}

/// `v` with `digits` significant digits (scientific outside 1e-4..1e5).
pub(crate) fn fmt_sig(v: f64, digits: usize) -> String {
    let a = v.abs();
    if a == 0.0 {
        return "0".into();
    }
    let s = if (1e-4..1e5).contains(&a) {
        let d = (digits as i32 - 1 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.d$}")
    } else {
        format!("{v:.*e}", digits.saturating_sub(1))
    };
    s.replace('-', "\u{2212}")
}

/// True for a finite, strictly positive value (NaN is not).
pub(crate) fn positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

/// Decimals that show an error's first significant digit (two when it is 1).
fn error_decimals(err: f64) -> i32 {
    let mut d = -err.log10().floor() as i32;
    if err * 10f64.powi(d) < 2.0 {
        d += 1;
    }
    d.max(0)
}

/// `1.21 ± 0.01`: value and error rounded to the error's significant digit
/// (the value alone when the error is unknown).
pub(crate) fn fmt_plus_minus(v: f64, err: f64) -> String {
    if !positive(err) {
        return fmt_tick(v);
    }
    let d = error_decimals(err) as usize;
    format!("{v:.d$} \u{00B1} {err:.d$}")
}

/// `0.027(4)`: value with its standard error in units of the last digit.
pub(crate) fn fmt_paren(v: f64, err: f64) -> String {
    if !positive(err) {
        return fmt_tick(v);
    }
    let d = error_decimals(err);
    let digits = (err * 10f64.powi(d)).round() as i64;
    format!("{v:.*}({digits})", d as usize)
}

/// Exponent of `v` when it is a power of ten (to 1e-6 relative), else None.
pub(crate) fn decade(v: f64) -> Option<i32> {
    if v <= 0.0 {
        return None;
    }
    let e = v.log10().round();
    ((v / 10f64.powf(e)) - 1.0)
        .abs()
        .lt(&1e-6)
        .then_some(e as i32)
}

fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '\u{207B}',
            '0' => '\u{2070}',
            '1' => '\u{00B9}',
            '2' => '\u{00B2}',
            '3' => '\u{00B3}',
            d => char::from_u32(0x2070 + d.to_digit(10).unwrap_or(0)).unwrap_or(d),
        })
        .collect()
}

/// `10⁻⁵` for powers of ten, `3×10⁻⁵` otherwise.
pub(crate) fn fmt_power(v: f64) -> String {
    if let Some(e) = decade(v) {
        return format!("10{}", superscript(e));
    }
    let e = v.abs().log10().floor() as i32;
    let m = v / 10f64.powi(e);
    format!("{}\u{00D7}10{}", fmt_tick(m), superscript(e))
}

/// Tick label on a log axis: decades only (the others stay as unlabelled ticks).
pub(crate) fn fmt_log_tick(v: f64) -> String {
    decade(v).map(|_| fmt_power(v)).unwrap_or_default()
}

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

/// A piece of a [`rich`] title: text at baseline level 0, subscript -1, superscript +1.
struct Piece {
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
fn parse_rich(s: &str) -> Vec<Piece> {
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
fn swatch_width(swatch: &Swatch, px: f64) -> f64 {
    match swatch {
        Swatch::Text => 0.0,
        Swatch::Point(..) => 0.8 * px,
        _ => 2.2 * px,
    }
}

fn entry_widths<DB: DrawingBackend>(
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
fn legend_rows<DB: DrawingBackend>(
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

/// A dashed straight line between two backend pixels.
pub(crate) fn dashed<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    from: (i32, i32),
    to: (i32, i32),
    colour: &RGBColor,
    width: u32,
) -> DrawResult<DB> {
    let (dx, dy) = ((to.0 - from.0) as f64, (to.1 - from.1) as f64);
    let len = (dx * dx + dy * dy).sqrt();
    if len < 1.0 {
        return Ok(());
    }
    let (dash, space) = (6.0 * width as f64, 4.0 * width as f64);
    let mut s = 0.0;
    while s < len {
        let e = (s + dash).min(len);
        let p = |t: f64| {
            (
                (from.0 as f64 + dx * t / len) as i32,
                (from.1 as f64 + dy * t / len) as i32,
            )
        };
        area.draw(&PathElement::new(
            vec![p(s), p(e)],
            colour.stroke_width(width),
        ))?;
        s = e + space;
    }
    Ok(())
}

/// A dashed polyline through backend pixels; the dash pattern runs on across the
/// vertices, so a curve drawn as many short segments stays dashed.
pub(crate) fn dashed_path<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    points: &[(i32, i32)],
    colour: &RGBColor,
    width: u32,
) -> DrawResult<DB> {
    let (dash, space) = (6.0 * width as f64, 4.0 * width as f64);
    let period = dash + space;
    // Arc length at each vertex.
    let mut at = vec![0.0];
    for w in points.windows(2) {
        let d = (((w[1].0 - w[0].0) as f64).powi(2) + ((w[1].1 - w[0].1) as f64).powi(2)).sqrt();
        at.push(at[at.len() - 1] + d);
    }
    let total = at.last().copied().unwrap_or(0.0);
    let point_at = |t: f64| -> (i32, i32) {
        let k = at.partition_point(|&a| a <= t).clamp(1, points.len() - 1);
        let (a0, a1) = (at[k - 1], at[k]);
        let f = if a1 > a0 { (t - a0) / (a1 - a0) } else { 0.0 };
        let (p, q) = (points[k - 1], points[k]);
        (
            (p.0 as f64 + f * (q.0 - p.0) as f64).round() as i32,
            (p.1 as f64 + f * (q.1 - p.1) as f64).round() as i32,
        )
    };
    let mut s = 0.0;
    while points.len() > 1 && s < total {
        let e = (s + dash).min(total);
        // The dash follows the polyline: its own end points and every vertex between.
        let mut dash_points = vec![point_at(s)];
        dash_points.extend(
            at.iter()
                .zip(points)
                .filter(|(a, _)| **a > s && **a < e)
                .map(|(_, p)| *p),
        );
        dash_points.push(point_at(e));
        area.draw(&PathElement::new(dash_points, colour.stroke_width(width)))?;
        s += period;
    }
    Ok(())
}

/// A vertical error bar at pixel column `x` from `ys.0` to `ys.1`, with caps of
/// half-width `cap`.
fn error_bar<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    x: i32,
    ys: (i32, i32),
    cap: i32,
    style: ShapeStyle,
) -> DrawResult<DB> {
    root.draw(&PathElement::new(vec![(x, ys.0), (x, ys.1)], style))?;
    for y in [ys.0, ys.1] {
        root.draw(&PathElement::new(vec![(x - cap, y), (x + cap, y)], style))?;
    }
    Ok(())
}

/// One data series in pixel space: optional polyline, error bars with caps, markers.
pub(crate) struct SeriesStyle {
    /// Colour of line, bars and markers.
    pub colour: RGBColor,
    /// Marker shape.
    pub marker: Marker,
    /// Marker radius (px).
    pub radius: i32,
    /// Line width (px); 0 draws no connecting line.
    pub line: u32,
}

/// Draw points `(x, y, err)` mapped to pixels by `map` (NaN errors: no bar; a
/// non-finite x or y: point left out).
pub(crate) fn series<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    map: &dyn Fn(f64, f64) -> (i32, i32),
    points: &[(f64, f64, f64)],
    st: &SeriesStyle,
) -> DrawResult<DB> {
    let finite: Vec<&(f64, f64, f64)> = points
        .iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    if st.line > 0 && finite.len() > 1 {
        root.draw(&PathElement::new(
            finite.iter().map(|p| map(p.0, p.1)).collect::<Vec<_>>(),
            st.colour.stroke_width(st.line),
        ))?;
    }
    let bar = st.colour.stroke_width((st.line).max(2));
    for p in &finite {
        if p.2.is_finite() && p.2 > 0.0 {
            let (x, y_hi) = map(p.0, p.1 + p.2);
            let (_, y_lo) = map(p.0, p.1 - p.2);
            if (y_lo - y_hi).abs() > 1 {
                error_bar(root, x, (y_lo, y_hi), st.radius, bar)?;
            }
        }
    }
    for p in &finite {
        marker(root, st.marker, map(p.0, p.1), st.radius, &st.colour)?;
    }
    Ok(())
}

/// Whether `DB` draws pixels (the PNG) rather than vector shapes (the SVG).
fn is_raster<DB: DrawingBackend>() -> bool {
    std::any::type_name::<DB>().contains("BitMapBackend")
}

/// A straight line `width` px wide between sub-pixel points, anti-aliased on
/// bitmaps: each pixel takes the colour at the fraction of its area the line covers
/// (row by row for a steep line, column by column for a flat one; square caps).
/// Plotters draws bitmap lines without anti-aliasing, so a nearly vertical line
/// shows 1-px jogs. Vector backends get a plain path.
pub(crate) fn smooth_line<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    a: (f64, f64),
    b: (f64, f64),
    width: f64,
    colour: &RGBColor,
) -> DrawResult<DB> {
    if !is_raster::<DB>() {
        let p = |q: (f64, f64)| (q.0.round() as i32, q.1.round() as i32);
        return root.draw(&PathElement::new(
            vec![p(a), p(b)],
            colour.stroke_width(width.round().max(1.0) as u32),
        ));
    }
    let steep = (b.1 - a.1).abs() >= (b.0 - a.0).abs();
    // (u, v): v runs along the line's longer extent, u = u0 + slope (v - v0)
    let swap = |q: (f64, f64)| if steep { q } else { (q.1, q.0) };
    let (mut p0, mut p1) = (swap(a), swap(b));
    if p1.1 < p0.1 {
        std::mem::swap(&mut p0, &mut p1);
    }
    let slope = if p1.1 > p0.1 {
        (p1.0 - p0.0) / (p1.1 - p0.1)
    } else {
        0.0
    };
    let half = 0.5 * width * (1.0 + slope * slope).sqrt();
    let (v_lo, v_hi) = (p0.1 - 0.5 * width, p1.1 + 0.5 * width);
    let overlap = |lo: f64, hi: f64, k: i64| (hi.min(k as f64 + 1.0) - lo.max(k as f64)).max(0.0);
    for v in v_lo.floor() as i64..v_hi.ceil() as i64 {
        let v_cover = overlap(v_lo, v_hi, v);
        let u = p0.0 + slope * ((v as f64 + 0.5).clamp(p0.1, p1.1) - p0.1);
        let (u_lo, u_hi) = (u - half, u + half);
        for k in u_lo.floor() as i64..u_hi.ceil() as i64 {
            let alpha = (overlap(u_lo, u_hi, k) * v_cover).min(1.0);
            if alpha > 0.0 {
                let pixel = if steep { (k, v) } else { (v, k) };
                root.draw_pixel((pixel.0 as i32, pixel.1 as i32), &colour.mix(alpha))?;
            }
        }
    }
    Ok(())
}

/// A figure that can draw itself on any plotters backend.
pub(crate) trait Figure {
    /// Size in pixels (width, height).
    fn size(&self) -> (u32, u32);
    /// Draw on a white root area.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

/// Render `figure` to `dir/name.png` and `dir/name.svg`, each written under a
/// temporary name and renamed into place only when complete.
pub(crate) fn render(figure: &impl Figure, dir: &Path, name: &str) -> Result<(PathBuf, PathBuf)> {
    ensure_font()?;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let size = figure.size();
    let png = dir.join(format!("{name}.png"));
    // The bitmap encoder picks the format from the extension, so keep `.png` last.
    let tmp = dir.join(format!(".{name}.partial-{}.png", std::process::id()));
    let drawn = (|| {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE)?;
        figure.draw(&root)?;
        root.present()
    })();
    if let Err(e) = drawn {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::input(
            &png,
            format!("drawing the figure failed: {e}"),
        ));
    }
    std::fs::rename(&tmp, &png).map_err(|e| Error::io(&png, e))?;

    let svg = dir.join(format!("{name}.svg"));
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        let drawn = root
            .fill(&WHITE)
            .and_then(|_| figure.draw(&root))
            .and_then(|_| root.present());
        if let Err(e) = drawn {
            return Err(Error::input(
                &svg,
                format!("drawing the figure failed: {e}"),
            ));
        }
    }
    let text = merge_polylines(&text);
    crate::output::write_atomic(&svg, text.as_bytes())?;
    Ok((png, svg))
}

/// Consecutive opaque `<polyline>` elements of plotters' SVG with the same attributes
/// (colour, width) become one `<path>` with a subpath each: the same drawing (separate
/// subpaths are not joined, caps and joins have the same defaults, and opaque strokes
/// of one colour paint their overlaps alike), in a fraction of the bytes. Fig. 1 at
/// N = 25600 draws ~160k links.
fn merge_polylines(svg: &str) -> String {
    const OPEN: &str = "<polyline ";
    const POINTS: &str = " points=\"";
    const CLOSE: &str = "\"/>";
    let mut out = String::with_capacity(svg.len() / 2);
    // the attributes of the path being built, and its d
    let mut run: Option<(&str, String)> = None;
    let flush = |out: &mut String, run: &mut Option<(&str, String)>| {
        if let Some((attrs, d)) = run.take() {
            out.push_str("<path ");
            out.push_str(attrs);
            out.push_str(" d=\"");
            out.push_str(d.trim_end());
            out.push_str("\"/>\n");
        }
    };
    for line in svg.split_inclusive('\n') {
        let body = line.trim_end_matches('\n');
        let parsed = body
            .strip_prefix(OPEN)
            .and_then(|rest| rest.strip_suffix(CLOSE))
            .and_then(|rest| rest.split_once(POINTS))
            .filter(|(attrs, points)| {
                attrs.contains("opacity=\"1\"") && !points.contains('"') && !attrs.contains('<')
            });
        let Some((attrs, points)) = parsed else {
            flush(&mut out, &mut run);
            out.push_str(line);
            continue;
        };
        if run.as_ref().is_some_and(|(a, _)| *a != attrs) {
            flush(&mut out, &mut run);
        }
        let d = &mut run.get_or_insert_with(|| (attrs, String::new())).1;
        for (k, point) in points.split_whitespace().enumerate() {
            d.push(if k == 0 { 'M' } else { 'L' });
            d.push_str(point);
        }
        d.push(' ');
    }
    flush(&mut out, &mut run);
    out
}

#[cfg(test)]
mod merge_tests {
    use super::merge_polylines;

    #[test]
    fn opaque_polylines_of_one_style_become_one_path() {
        let svg = "<svg>\n\
<polyline fill=\"none\" opacity=\"1\" stroke=\"#AFAFAF\" stroke-width=\"1\" points=\"1,2 3,4 \"/>\n\
<polyline fill=\"none\" opacity=\"1\" stroke=\"#AFAFAF\" stroke-width=\"1\" points=\"5,6 7,8 9,10 \"/>\n\
<polyline fill=\"none\" opacity=\"1\" stroke=\"#AFAFAF\" stroke-width=\"2\" points=\"1,1 2,2 \"/>\n\
<polyline fill=\"none\" opacity=\"0.5\" stroke=\"#AFAFAF\" stroke-width=\"2\" points=\"3,3 4,4 \"/>\n\
<text x=\"1\">a</text>\n\
<polyline fill=\"none\" opacity=\"1\" stroke=\"#AFAFAF\" stroke-width=\"1\" points=\"0,0 1,1 \"/>\n\
</svg>\n";
        let merged = merge_polylines(svg);
        assert_eq!(
            merged,
            "<svg>\n\
<path fill=\"none\" opacity=\"1\" stroke=\"#AFAFAF\" stroke-width=\"1\" d=\"M1,2L3,4 M5,6L7,8L9,10\"/>\n\
<path fill=\"none\" opacity=\"1\" stroke=\"#AFAFAF\" stroke-width=\"2\" d=\"M1,1L2,2\"/>\n\
<polyline fill=\"none\" opacity=\"0.5\" stroke=\"#AFAFAF\" stroke-width=\"2\" points=\"3,3 4,4 \"/>\n\
<text x=\"1\">a</text>\n\
<path fill=\"none\" opacity=\"1\" stroke=\"#AFAFAF\" stroke-width=\"1\" d=\"M0,0L1,1\"/>\n\
</svg>\n"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A nearly vertical anti-aliased line: every row holds the line's full width of
    /// ink, centred where the exact line is to within 0.05 px (a plain bitmap line is
    /// off by up to half a pixel, the jogs of Fig. 1's tilted cell edges).
    #[test]
    fn smooth_lines_have_no_jogs() {
        let (w, h) = (40u32, 200u32);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            smooth_line(&root, (10.0, 10.0), (17.0, 190.0), 3.0, &BLACK).unwrap();
            root.present().unwrap();
        }
        let slope = 7.0 / 180.0;
        for y in 20..180 {
            let ink: Vec<f64> = (0..w as usize)
                .map(|x| 1.0 - buf[(y * w as usize + x) * 3] as f64 / 255.0)
                .collect();
            let total: f64 = ink.iter().sum();
            let centre = ink
                .iter()
                .enumerate()
                .map(|(x, i)| (x as f64 + 0.5) * i)
                .sum::<f64>()
                / total;
            let exact = 10.0 + slope * (y as f64 + 0.5 - 10.0);
            assert!(
                (total - 3.0 * (1.0 + slope * slope).sqrt()).abs() < 0.05,
                "row {y}: {total}"
            );
            assert!(
                (centre - exact).abs() < 0.05,
                "row {y}: {centre} vs {exact}"
            );
        }
    }

    #[test]
    fn ticks_are_compact() {
        assert_eq!(fmt_tick(0.25), "0.25");
        assert_eq!(fmt_tick(2.0), "2");
        assert_eq!(fmt_tick(-0.5), "\u{2212}0.5");
        assert_eq!(fmt_power(1e-5), "10\u{207B}\u{2075}");
        assert_eq!(fmt_log_tick(3e-5), "");
        assert_eq!(decades_around(2e-6, 3e-4), (1e-6, 1e-3));
        assert_eq!(fmt_paren(0.027, 0.004), "0.027(4)");
        assert_eq!(fmt_sig(0.0108412, 4), "0.01084");
        assert_eq!(fmt_sig(0.5, 4), "0.5000");
        assert_eq!(fmt_paren(0.73, 0.04), "0.73(4)");
        assert_eq!(fmt_paren(1.21, 0.012), "1.210(12)");
        assert_eq!(fmt_plus_minus(1.2149, 0.03), "1.21 \u{00B1} 0.03");
        assert_eq!(fmt_plus_minus(0.2, f64::NAN), "0.2");
        assert_eq!(tick_decimals(0.0, 1.06, 6), 1);
        assert_eq!(fmt_fixed(-0.0001, 2), "0.00");
    }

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
