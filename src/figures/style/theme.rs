//! The embedded font, the figure sizes and the palettes.

use super::*;

/// Font family every text element uses (registered from the embedded bytes).
pub(crate) const FONT: &str = "sans-serif";

/// DejaVu Sans 2.37, see `assets/README` for its origin and license.
pub(crate) static FONT_BYTES: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");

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
