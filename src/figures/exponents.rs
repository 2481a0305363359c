//! Fig. 3: nu, beta, gamma against the rate (log axis) with error bars, the
//! rigidity-percolation band (value ± error, shaded, dashed centre line) and the
//! random-percolation value (dashed, red); and what the figures of exponents against
//! the rate share (Figs. 4 and 5 in [`super::eta`] and [`super::rate_law`], the drift
//! figure): rate axis, series, panels, reference bands.

use super::style::{self, DrawResult, Figure, Marker, SeriesStyle, Swatch, Theme};
use super::{random_percolation, rp, ExponentsRow, Outcome};
use crate::error::Result;
use crate::reference::paper;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Axis titles of the shear rate, long and short.
pub(super) const RATE_TITLE: [&str; 2] = [
    "shear rate \u{03B3}\u{0307} (\u{03C4}_{0}^{\u{2212}1})",
    "\u{03B3}\u{0307} (\u{03C4}_{0}^{\u{2212}1})",
];

/// A series on a log x axis (the rate, or N): `(x, value, error)` points and their look.
pub(super) struct RateSeries {
    pub(super) points: Vec<(f64, f64, f64)>,
    pub(super) colour: RGBColor,
    pub(super) marker: Marker,
}

/// A horizontal reference: value, half-width of its band (0: no band), colour, label.
pub(super) struct Reference {
    pub(super) value: f64,
    pub(super) band: f64,
    pub(super) colour: RGBColor,
}

/// The two classes' references of an exponent panel: the RP value with its error band
/// and random percolation's exact value.
pub(super) fn class_references(rp_value: (f64, f64), random: f64) -> Vec<Reference> {
    vec![
        Reference {
            value: rp_value.0,
            band: rp_value.1,
            colour: style::BAND,
        },
        Reference {
            value: random,
            band: 0.0,
            colour: style::RANDOM_PERC,
        },
    ]
}

/// The paper's law (when given) at 81 log-spaced rates of the x range, only where the
/// paper measured it.
fn law_curve(law: Option<fn(f64) -> f64>, (x_lo, x_hi): (f64, f64)) -> Vec<(f64, f64)> {
    let n_curve = 80;
    let (c_lo, c_hi) = (x_lo.max(paper::RATES.0), x_hi.min(paper::RATES.1));
    law.map_or_else(Vec::new, |f| {
        (0..=n_curve)
            .map(|i| c_lo * (c_hi / c_lo).powf(i as f64 / n_curve as f64))
            .map(|x| (x, f(x)))
            .filter(|p| p.1.is_finite())
            .collect()
    })
}

/// The y range that holds every point with its error bar, every reference band and
/// the law's curve ((0, 1) when nothing is finite).
fn value_range(
    series: &[RateSeries],
    references: &[Reference],
    curve: &[(f64, f64)],
) -> (f64, f64) {
    let ys = series
        .iter()
        .flat_map(|s| s.points.iter())
        .flat_map(|p| {
            let e = if p.2.is_finite() { p.2 } else { 0.0 };
            [p.1 - e, p.1 + e]
        })
        .chain(
            references
                .iter()
                .flat_map(|r| [r.value - r.band, r.value + r.band]),
        )
        .chain(curve.iter().map(|p| p.1));
    style::finite_range(ys).unwrap_or((0.0, 1.0))
}

/// One panel of value against a log x axis (the rate in Figs. 3-4, the smallest N in
/// the drift figure), with references, series and, given a law of the rate, the
/// paper's law over the rates it measured.
#[allow(clippy::too_many_arguments)]
pub(super) fn value_panel<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    area: &DrawingArea<DB, Shift>,
    th: &Theme,
    rates: (f64, f64),
    series: &[RateSeries],
    references: &[Reference],
    law: Option<fn(f64) -> f64>,
    x_title: &[&str],
    y_title: &[&str],
    letter: Option<&str>,
) -> DrawResult<DB> {
    let (x_lo, x_hi) = style::log_range(rates.0, rates.1);
    let curve = law_curve(law, (x_lo, x_hi));
    let (y_lo, y_hi) = value_range(series, references, &curve);
    let (y_lo, y_hi) = style::padded(y_lo, y_hi, 0.12);
    let mut chart = ChartBuilder::on(area)
        .margin_top((0.5 * th.text) as i32)
        .margin_right((0.8 * th.text) as i32)
        .x_label_area_size(th.x_label_area())
        .y_label_area_size(th.y_label_area(style::label_chars(
            y_lo,
            y_hi,
            style::tick_decimals(y_lo, y_hi, 6),
        )))
        .build_cartesian_2d((x_lo..x_hi).log_scale(), y_lo..y_hi)?;
    let decimals = style::tick_decimals(y_lo, y_hi, 6);
    chart
        .configure_mesh()
        .disable_mesh()
        .label_style(style::font(th.tick))
        .y_labels(6)
        .x_label_formatter(&|v| style::fmt_log_tick(*v))
        .y_label_formatter(&|v| style::fmt_fixed(*v, decimals))
        .axis_style(BLACK.stroke_width(2))
        .draw()?;
    let plot = style::pixel_rect(chart.plotting_area());
    let map = |x: f64, y: f64| chart.backend_coord(&(x, y.clamp(y_lo, y_hi)));
    for r in references {
        let (l, _) = map(x_lo, r.value);
        let (rgt, y) = map(x_hi, r.value);
        if r.band > 0.0 {
            let (_, top) = map(x_lo, r.value + r.band);
            let (_, bottom) = map(x_lo, r.value - r.band);
            root.draw(&Rectangle::new(
                [(l, top), (rgt, bottom)],
                r.colour.mix(0.45).filled(),
            ))?;
            style::dashed(root, (l, y), (rgt, y), &BLACK, th.line)?;
        } else {
            style::dashed(root, (l, y), (rgt, y), &r.colour, th.line + 1)?;
        }
    }
    let curve_pixels: Vec<(i32, i32)> = curve.iter().map(|p| map(p.0, p.1)).collect();
    style::dashed_path(root, &curve_pixels, &PAPER_LAW, th.line + 1)?;
    for s in series {
        style::series(
            root,
            &map,
            &s.points,
            &SeriesStyle {
                colour: s.colour,
                marker: s.marker,
                radius: (0.3 * th.text) as i32,
                line: 0,
            },
        )?;
    }
    style::frame(root, plot)?;
    let area_rect = style::pixel_rect(area);
    style::axis_titles(root, area_rect, plot, x_title, y_title, th.text)?;
    if let Some(l) = letter {
        style::panel_letter(root, area_rect, l, th)?;
    }
    Ok(())
}

/// y titles of a nu panel, long to short (Fig. 3, the drift figure).
pub(super) const NU_TITLES: [&str; 3] = [
    "correlation-length exponent \u{03BD}",
    "exponent \u{03BD}",
    "\u{03BD}",
];

/// Colour of the paper's rate law (Figs. 3 and 5, the drift figure).
pub(super) const PAPER_LAW: RGBColor = RGBColor(40, 140, 70);

/// Colour of the refits without the smallest size (Fig. 3: the finite-size drift).
const WITHOUT_SMALLEST: RGBColor = RGBColor(230, 120, 0);

/// Value and error of one exponent of a point.
pub(super) type Getter = fn(&ExponentsRow) -> (f64, f64);

/// A Fig. 3 panel: y titles (long to short), the exponent, its RP value and
/// error, its random-percolation value, the paper's law for it (nu and gamma), its
/// refit without the smallest size.
type PanelSpec = (
    [&'static str; 3],
    Getter,
    (f64, f64),
    f64,
    Option<fn(f64) -> f64>,
    fn(&ExponentsRow) -> f64,
);

/// Points with a known, positive rate, sorted by rate.
pub(super) fn with_rate(points: &[ExponentsRow]) -> Vec<&ExponentsRow> {
    let mut v: Vec<&ExponentsRow> = points
        .iter()
        .filter(|p| p.rate.is_finite() && p.rate > 0.0)
        .collect();
    v.sort_by(|a, b| a.rate.total_cmp(&b.rate));
    v
}

/// The rate axis: our rates and the paper's range, so our points sit beside its law.
pub(super) fn rate_span(points: &[&ExponentsRow]) -> (f64, f64) {
    style::finite_range(
        points
            .iter()
            .map(|p| p.rate)
            .chain([paper::RATES.0, paper::RATES.1]),
    )
    .unwrap_or(paper::RATES)
}

struct Fig3<'a> {
    points: Vec<&'a ExponentsRow>,
    theme: Theme,
    size: (u32, u32),
}

impl Figure for Fig3<'_> {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let th = self.theme;
        let entries = legend_entries();
        let w = self.size.0 as i32;
        let top = style::legend_height(root, &entries, w, &th);
        style::legend(root, &entries, (0, w), 0, &th)?;
        let (_, body) = root.split_vertically(top);
        let panels = body.split_evenly((1, 3));
        for (k, (title, get, rp_value, random, law, without)) in panel_specs().iter().enumerate() {
            let series = self.series(*get, *without);
            let refs = class_references(*rp_value, *random);
            value_panel(
                root,
                &panels[k],
                &th,
                rate_span(&self.points),
                &series,
                &refs,
                *law,
                &RATE_TITLE,
                title,
                Some(["A", "B", "C"][k]),
            )?;
        }
        Ok(())
    }
}

/// Fig. 3's legend: our fits, the refits without the smallest N, the two classes and
/// the paper's law.
fn legend_entries() -> Vec<(Swatch, String)> {
    vec![
        (
            Swatch::Point(style::DATA, Marker::Circle),
            "finite-size scaling of our runs".to_string(),
        ),
        (
            Swatch::Point(WITHOUT_SMALLEST, Marker::Triangle),
            "without the smallest N".to_string(),
        ),
        (
            Swatch::Band(style::BAND),
            "rigidity percolation (RP)".to_string(),
        ),
        (
            Swatch::Dashed(style::RANDOM_PERC),
            "random percolation".to_string(),
        ),
        (Swatch::Dashed(PAPER_LAW), "the paper's law".to_string()),
    ]
}

/// Fig. 3's three panels: nu, beta and gamma, with their RP and random-percolation
/// values, the paper's law (nu, gamma) and the refit without the smallest N.
fn panel_specs() -> [PanelSpec; 3] {
    [
        (
            NU_TITLES,
            |p| (p.nu, p.nu_err),
            rp::NU,
            random_percolation::NU,
            Some(|r| paper::law_at(r).0),
            |p| p.nu_without_smallest,
        ),
        (
            [
                "order-parameter exponent \u{03B2}",
                "exponent \u{03B2}",
                "\u{03B2}",
            ],
            |p| (p.beta, p.beta_err),
            rp::BETA,
            random_percolation::BETA,
            None,
            |p| p.beta_over_nu_without_smallest * p.nu_without_smallest,
        ),
        (
            [
                "susceptibility exponent \u{03B3}",
                "exponent \u{03B3}",
                "\u{03B3}",
            ],
            |p| (p.gamma, p.gamma_err),
            rp::GAMMA,
            random_percolation::GAMMA,
            Some(|r| paper::law_at(r).1),
            |p| p.gamma_over_nu_without_smallest * p.nu_without_smallest,
        ),
    ]
}

impl Fig3<'_> {
    /// One panel's points: the fits with their errors, and the refit without the
    /// smallest N a little to the right (no error bar: it is one refit, its error is
    /// about the full fit's).
    fn series(
        &self,
        get: fn(&ExponentsRow) -> (f64, f64),
        without: fn(&ExponentsRow) -> f64,
    ) -> Vec<RateSeries> {
        vec![
            RateSeries {
                points: self
                    .points
                    .iter()
                    .map(|p| (p.rate * 10f64.powf(0.04), without(p), f64::NAN))
                    .filter(|p| p.1.is_finite())
                    .collect(),
                colour: WITHOUT_SMALLEST,
                marker: Marker::Triangle,
            },
            RateSeries {
                points: self
                    .points
                    .iter()
                    .map(|p| {
                        let (v, e) = get(p);
                        (p.rate, v, e)
                    })
                    .collect(),
                colour: style::DATA,
                marker: Marker::Circle,
            },
        ]
    }
}

/// Draw Fig. 3 (nu, beta, gamma against the rate) into `dir`.
pub fn fig3_exponents(points: &[ExponentsRow], dir: &Path) -> Result<Outcome> {
    let pts: Vec<&ExponentsRow> = with_rate(points)
        .into_iter()
        .filter(|p| p.nu.is_finite() || p.beta.is_finite() || p.gamma.is_finite())
        .collect();
    if pts.is_empty() {
        return Ok(Outcome::Skipped(
            "no fitted exponents with a known rate (the fits need >= 3 sizes per rate group)"
                .into(),
        ));
    }
    let size = (2400, 950);
    let note = format!("{} rate groups", pts.len());
    let fig = Fig3 {
        points: pts,
        theme: Theme::for_width(size.0),
        size,
    };
    let (png, svg) = style::render(&fig, dir, "fig3_exponents")?;
    Ok(Outcome::Drawn { png, svg, note })
}
