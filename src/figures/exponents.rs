//! Figs 3-5: the exponents against the shear rate, from the scaling fits.
//!
//! - Fig. 3: nu, beta, gamma against the rate (log axis) with error bars, the
//!   rigidity-percolation band (value ± error, shaded, dashed centre line) and the
//!   random-percolation value (dashed, red).
//! - Fig. 4: eta from g(r) (circles), from 2 beta / nu (triangles), from
//!   2 - gamma / nu (diamonds, when given) and 2 (2 - d_f) (squares), with the RP band.
//! - Fig. 5: nu - nu_RP and gamma - gamma_RP against x = (rate - rc) / rc on
//!   log-log axes, with the fitted a x^b and a' x^b and their standard-error
//!   regions (the envelope of the fits with a, a', b moved by one error).

use super::style::{self, DrawResult, Figure, Marker, SeriesStyle, Swatch, Theme};
use super::{random_percolation, rp, ExponentsRow, Outcome, RateLaw};
use crate::error::Result;
use crate::reference::paper;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Axis titles of the shear rate, long and short.
const RATE_TITLE: [&str; 2] = [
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
    let n_curve = 80;
    // The paper's law only where the paper measured it.
    let (c_lo, c_hi) = (x_lo.max(paper::RATES.0), x_hi.min(paper::RATES.1));
    let curve: Vec<(f64, f64)> = law.map_or_else(Vec::new, |f| {
        (0..=n_curve)
            .map(|i| c_lo * (c_hi / c_lo).powf(i as f64 / n_curve as f64))
            .map(|x| (x, f(x)))
            .filter(|p| p.1.is_finite())
            .collect()
    });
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
    let (y_lo, y_hi) = style::finite_range(ys).unwrap_or((0.0, 1.0));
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
type Getter = fn(&ExponentsRow) -> (f64, f64);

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
fn with_rate(points: &[ExponentsRow]) -> Vec<&ExponentsRow> {
    let mut v: Vec<&ExponentsRow> = points
        .iter()
        .filter(|p| p.rate.is_finite() && p.rate > 0.0)
        .collect();
    v.sort_by(|a, b| a.rate.total_cmp(&b.rate));
    v
}

/// The rate axis: our rates and the paper's range, so our points sit beside its law.
fn rate_span(points: &[&ExponentsRow]) -> (f64, f64) {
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
        let entries = vec![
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
        ];
        let w = self.size.0 as i32;
        let top = style::legend_height(root, &entries, w, &th);
        style::legend(root, &entries, (0, w), 0, &th)?;
        let (_, body) = root.split_vertically(top);
        let panels = body.split_evenly((1, 3));
        let specs: [PanelSpec; 3] = [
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
        ];
        for (k, (title, get, rp_value, random, law, without)) in specs.iter().enumerate() {
            // The refit without the smallest N a little to the right (no error bar: it
            // is one refit, its error is about the full fit's).
            let series = vec![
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
            ];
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

struct Fig4<'a> {
    points: Vec<&'a ExponentsRow>,
    theme: Theme,
    size: (u32, u32),
}

/// Colours of the eta estimates.
const ETA_GR: RGBColor = RGBColor(31, 80, 160);
const ETA_BETA: RGBColor = RGBColor(230, 120, 0);
const ETA_GAMMA: RGBColor = RGBColor(40, 150, 60);
const ETA_DF: RGBColor = RGBColor(140, 60, 170);

impl Figure for Fig4<'_> {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let th = self.theme;
        // Small multiplicative offsets on the log axis so overlapping bars stay apart.
        let dodge = |k: f64| 10f64.powf(0.025 * k);
        let all: [(Getter, RGBColor, Marker, &str, f64); 4] = [
            (
                |p| (p.eta_gr, p.eta_gr_err),
                ETA_GR,
                Marker::Circle,
                "\u{03B7} from g(r)",
                -1.5,
            ),
            (
                |p| (p.eta_beta, p.eta_beta_err),
                ETA_BETA,
                Marker::Triangle,
                "2\u{03B2}/\u{03BD}",
                -0.5,
            ),
            (
                |p| (p.eta_gamma, p.eta_gamma_err),
                ETA_GAMMA,
                Marker::Diamond,
                "2 \u{2212} \u{03B3}/\u{03BD}",
                0.5,
            ),
            (
                |p| (2.0 * (2.0 - p.d_f), 2.0 * p.d_f_err),
                ETA_DF,
                Marker::Square,
                "2(2 \u{2212} d_{f})",
                1.5,
            ),
        ];
        let mut series = Vec::new();
        let mut entries = Vec::new();
        for (get, colour, marker, label, k) in all {
            let points: Vec<(f64, f64, f64)> = self
                .points
                .iter()
                .map(|p| {
                    let (v, e) = get(p);
                    (p.rate * dodge(k), v, e)
                })
                .filter(|p| p.1.is_finite())
                .collect();
            if points.is_empty() {
                continue;
            }
            entries.push((Swatch::Point(colour, marker), label.to_string()));
            series.push(RateSeries {
                points,
                colour,
                marker,
            });
        }
        entries.push((
            Swatch::Band(style::BAND),
            format!("RP \u{03B7} = {}", style::fmt_paren(rp::ETA.0, rp::ETA.1)),
        ));
        let w = self.size.0 as i32;
        let top = style::legend_height(root, &entries, w, &th);
        style::legend(root, &entries, (0, w), 0, &th)?;
        let (_, body) = root.split_vertically(top);
        let refs = [Reference {
            value: rp::ETA.0,
            band: rp::ETA.1,
            colour: style::BAND,
        }];
        value_panel(
            root,
            &body,
            &th,
            rate_span(&self.points),
            &series,
            &refs,
            None,
            &RATE_TITLE,
            &["exponent \u{03B7}", "\u{03B7}"],
            None,
        )
    }
}

/// Draw Fig. 4 (eta three ways and 2(2 - d_f) against the rate) into `dir`.
pub fn fig4_eta(points: &[ExponentsRow], dir: &Path) -> Result<Outcome> {
    let pts: Vec<&ExponentsRow> = with_rate(points)
        .into_iter()
        .filter(|p| {
            p.eta_gr.is_finite()
                || p.eta_beta.is_finite()
                || p.eta_gamma.is_finite()
                || p.d_f.is_finite()
        })
        .collect();
    if pts.is_empty() {
        return Ok(Outcome::Skipped(
            "no eta or d_f estimates with a known rate".into(),
        ));
    }
    let size = (1600, 1200);
    let note = format!("{} rate groups", pts.len());
    let fig = Fig4 {
        points: pts,
        theme: Theme::for_width(size.0),
        size,
    };
    let (png, svg) = style::render(&fig, dir, "fig4_eta")?;
    Ok(Outcome::Drawn { png, svg, note })
}

struct Fig5 {
    /// (x, nu - nu_RP, err) with x = (rate - rc)/rc > 0, positive values only.
    nu: Vec<(f64, f64, f64)>,
    /// (x, gamma - gamma_RP, err).
    gamma: Vec<(f64, f64, f64)>,
    /// Our fitted law (three or more rates above rc), else only the paper's is drawn.
    law: Option<RateLaw>,
    /// rc and the RP baselines the points are reduced with.
    baseline: Baseline,
    /// Rate groups left out for rate <= rc.
    at_or_below_rc: usize,
    /// Values left out for not exceeding their RP baseline.
    not_above_rp: usize,
    theme: Theme,
    size: (u32, u32),
}

/// rc and the RP baselines of the reduced exponents of Fig. 5: our fit's when there is
/// one, else the paper's (rc = 1e-5, nu_RP = 1.21, gamma_RP = 2.06).
#[derive(Clone, Copy, Debug)]
struct Baseline {
    rc: f64,
    nu_rp: f64,
    gamma_rp: f64,
}

impl Baseline {
    fn of(law: Option<&RateLaw>) -> Baseline {
        match law {
            Some(l) => Baseline {
                rc: l.rc,
                nu_rp: l.nu_rp,
                gamma_rp: l.gamma_rp,
            },
            None => Baseline {
                rc: paper::RC,
                nu_rp: rp::NU.0,
                gamma_rp: rp::GAMMA.0,
            },
        }
    }
}

const NU_COLOUR: RGBColor = RGBColor(31, 80, 160);
const GAMMA_COLOUR: RGBColor = RGBColor(200, 50, 40);

/// `(x, fit, low, high)` along a power law and its one-error envelope.
type Band = Vec<(f64, f64, f64, f64)>;

/// Values of `amp x^b` over `xs` and the envelope of the fits with amp and b
/// each moved by one standard error.
fn power_band(xs: &[f64], amp: (f64, f64), b: (f64, f64)) -> Band {
    xs.iter()
        .map(|&x| {
            let mut lo = f64::INFINITY;
            let mut hi = f64::NEG_INFINITY;
            for sa in [-1.0, 1.0] {
                for sb in [-1.0, 1.0] {
                    let ea = if amp.1.is_finite() { amp.1 } else { 0.0 };
                    let eb = if b.1.is_finite() { b.1 } else { 0.0 };
                    let v = (amp.0 + sa * ea) * x.powf(b.0 + sb * eb);
                    lo = lo.min(v);
                    hi = hi.max(v);
                }
            }
            (x, amp.0 * x.powf(b.0), lo, hi)
        })
        .collect()
}

impl Figure for Fig5 {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let th = self.theme;
        let base = self.baseline;
        let w = self.size.0 as i32;
        let mut row1 = vec![(
            Swatch::Point(NU_COLOUR, Marker::Circle),
            format!(
                "\u{03BD} \u{2212} \u{03BD}_{{RP}}, \u{03BD}_{{RP}} = {}",
                style::fmt_tick(base.nu_rp)
            ),
        )];
        let mut row2 = vec![(
            Swatch::Point(GAMMA_COLOUR, Marker::Square),
            format!(
                "\u{03B3} \u{2212} \u{03B3}_{{RP}}, \u{03B3}_{{RP}} = {}",
                style::fmt_tick(base.gamma_rp)
            ),
        )];
        if let Some(law) = &self.law {
            row1.push((
                Swatch::Fit(NU_COLOUR),
                format!(
                    "ours: a = {}, b = {}",
                    style::fmt_paren(law.a, law.a_err),
                    style::fmt_paren(law.b, law.b_err)
                ),
            ));
            row2.push((
                Swatch::Fit(GAMMA_COLOUR),
                format!(
                    "ours: a\u{2032} = {}",
                    style::fmt_paren(law.a_prime, law.a_prime_err)
                ),
            ));
        }
        row1.push((
            Swatch::Dashed(NU_COLOUR),
            format!("paper: {} x^{{{}}}", paper::A, paper::B),
        ));
        row2.push((
            Swatch::Dashed(GAMMA_COLOUR),
            format!("paper: {} x^{{{}}}", paper::A_PRIME, paper::B),
        ));
        let h1 = style::legend_height(root, &row1, w, &th);
        style::legend(root, &row1, (0, w), 0, &th)?;
        let h2 = style::legend_height(root, &row2, w, &th);
        style::legend(root, &row2, (0, w), (h1 as f64 - 0.5 * th.text) as i32, &th)?;
        let top = h1 + h2 - (0.5 * th.text) as i32;
        let notes = self.notes();
        let bottom = if notes.is_empty() {
            0
        } else {
            (1.5 * th.small) as i32
        };
        let (_, rest) = root.split_vertically(top);
        let (body, foot) = rest.split_vertically(self.size.1 as i32 - top - bottom);

        let xs_data = self.nu.iter().chain(&self.gamma).map(|p| p.0);
        let (x_min, x_max) = style::finite_range(xs_data).unwrap_or((1.0, 10.0));
        let (x_lo, x_hi) = style::log_range(x_min, x_max);
        let n_grid = 60;
        let grid: Vec<f64> = (0..=n_grid)
            .map(|i| x_lo * (x_hi / x_lo).powf(i as f64 / n_grid as f64))
            .collect();
        let fits: Vec<(Band, RGBColor)> = self
            .law
            .iter()
            .flat_map(|law| {
                [
                    (
                        power_band(&grid, (law.a, law.a_err), (law.b, law.b_err)),
                        NU_COLOUR,
                    ),
                    (
                        power_band(&grid, (law.a_prime, law.a_prime_err), (law.b, law.b_err)),
                        GAMMA_COLOUR,
                    ),
                ]
            })
            .collect();
        let paper_curves: [(Vec<(f64, f64)>, RGBColor); 2] =
            [(paper::A, NU_COLOUR), (paper::A_PRIME, GAMMA_COLOUR)].map(|(amp, colour)| {
                (
                    grid.iter().map(|&x| (x, amp * x.powf(paper::B))).collect(),
                    colour,
                )
            });
        let ys = self
            .nu
            .iter()
            .chain(&self.gamma)
            .flat_map(|p| {
                let e = if p.2.is_finite() { p.2 } else { 0.0 };
                [p.1, p.1 + e, p.1 - e]
            })
            .chain(
                fits.iter()
                    .flat_map(|(fit, _)| fit.iter())
                    .filter(|f| f.0 >= x_min && f.0 <= x_max)
                    .flat_map(|f| [f.2, f.3]),
            )
            .chain(
                paper_curves
                    .iter()
                    .flat_map(|(c, _)| c.iter())
                    .filter(|p| p.0 >= x_min && p.0 <= x_max)
                    .map(|p| p.1),
            )
            .filter(|v| *v > 0.0);
        let (y_min, y_max) = style::finite_range(ys).unwrap_or((1e-3, 1.0));
        let (y_lo, y_hi) = style::log_range(y_min, y_max);
        let mut chart = style::log_log_chart(&body, &th, (x_lo, x_hi), (y_lo, y_hi), 4)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .label_style(style::font(th.tick))
            .x_label_formatter(&|v| style::fmt_log_tick(*v))
            .y_label_formatter(&|v| style::fmt_log_tick(*v))
            .axis_style(BLACK.stroke_width(2))
            .draw()?;
        let plot = style::pixel_rect(chart.plotting_area());
        // Clamped to the axes, so bands and bars never leave the plot.
        let map = |x: f64, y: f64| chart.backend_coord(&(x.clamp(x_lo, x_hi), y.clamp(y_lo, y_hi)));
        for (fit, colour) in fits.iter().map(|(f, c)| (f, *c)) {
            let mut band: Vec<(i32, i32)> = fit.iter().map(|f| map(f.0, f.3)).collect();
            band.extend(fit.iter().rev().map(|f| map(f.0, f.2)));
            root.draw(&Polygon::new(band, colour.mix(0.2).filled()))?;
            let line: Vec<(i32, i32)> = fit
                .iter()
                .filter(|f| f.1 >= y_lo && f.1 <= y_hi)
                .map(|f| map(f.0, f.1))
                .collect();
            if line.len() > 1 {
                root.draw(&PathElement::new(line, colour.stroke_width(th.line)))?;
            }
        }
        for (c, colour) in &paper_curves {
            let pixels: Vec<(i32, i32)> = c
                .iter()
                .filter(|p| p.1 >= y_lo && p.1 <= y_hi)
                .map(|p| map(p.0, p.1))
                .collect();
            style::dashed_path(root, &pixels, colour, th.line + 1)?;
        }
        // nu and gamma share their x: offset them by 0.015 decade so both bars show.
        for (pts, colour, marker, dodge) in [
            (&self.nu, NU_COLOUR, Marker::Circle, -0.015),
            (&self.gamma, GAMMA_COLOUR, Marker::Square, 0.015),
        ] {
            let shifted: Vec<(f64, f64, f64)> = pts
                .iter()
                .map(|p| (p.0 * 10f64.powf(dodge), p.1, p.2))
                .collect();
            style::series(
                root,
                &map,
                &shifted,
                &SeriesStyle {
                    colour,
                    marker,
                    radius: (0.3 * th.text) as i32,
                    line: 0,
                },
            )?;
        }
        style::frame(root, plot)?;
        style::axis_titles(
            root,
            style::pixel_rect(&body),
            plot,
            &[
                "reduced rate x = (\u{03B3}\u{0307} \u{2212} \u{03B3}\u{0307}_{c})/\u{03B3}\u{0307}_{c}",
                "x = (\u{03B3}\u{0307} \u{2212} \u{03B3}\u{0307}_{c})/\u{03B3}\u{0307}_{c}",
            ],
            &["exponent minus its RP value", "deviation from RP"],
            th.text,
        )?;
        let rc = format!(
            "\u{03B3}\u{0307}_{{c}} = {} \u{03C4}_{{0}}^{{\u{2212}1}}",
            style::fmt_power(base.rc)
        );
        let (x0, y0, _, _) = plot;
        let rw = style::rich_width(root, &rc, th.small) as i32;
        style::rich(
            root,
            &rc,
            (
                x0 + rw / 2 + (0.5 * th.text) as i32,
                y0 + (0.9 * th.text) as i32,
            ),
            th.small,
            false,
            &BLACK,
        )?;
        if !notes.is_empty() {
            let (fw, fh) = foot.dim_in_pixel();
            style::rich(
                &foot,
                &notes,
                (fw as i32 / 2, fh as i32 / 2),
                th.small,
                false,
                &BLACK,
            )?;
        }
        Ok(())
    }
}

impl Fig5 {
    /// What is left out of the log-log plot, said under it.
    fn notes(&self) -> String {
        let mut parts = Vec::new();
        if self.at_or_below_rc > 0 {
            parts.push(format!(
                "{} rate group(s) at or below \u{03B3}\u{0307}_{{c}}",
                self.at_or_below_rc
            ));
        }
        if self.not_above_rp > 0 {
            parts.push(format!(
                "{} value(s) \u{2264} the RP value",
                self.not_above_rp
            ));
        }
        if parts.is_empty() {
            String::new()
        } else {
            format!("not shown (log axes): {}", parts.join(", "))
        }
    }
}

/// Draw Fig. 5 (the rate law) into `dir`: our points against the paper's law, with
/// our fitted law when there is one; needs at least one positive deviation at a rate
/// above rc.
pub fn fig5_rate_law(
    points: &[ExponentsRow],
    law: Option<&RateLaw>,
    dir: &Path,
) -> Result<Outcome> {
    let law = law.filter(|l| style::positive(l.rc) && l.a.is_finite() && l.b.is_finite());
    let base = Baseline::of(law);
    let pts = with_rate(points);
    let at_or_below_rc = pts.iter().filter(|p| p.rate <= base.rc).count();
    let mut not_above_rp = 0;
    let mut take = |get: fn(&ExponentsRow) -> (f64, f64), rp_value: f64| -> Vec<(f64, f64, f64)> {
        let mut out = Vec::new();
        for p in pts.iter().filter(|p| p.rate > base.rc) {
            let (v, e) = get(p);
            if !v.is_finite() {
                continue;
            }
            if v - rp_value > 0.0 {
                out.push(((p.rate - base.rc) / base.rc, v - rp_value, e));
            } else {
                not_above_rp += 1;
            }
        }
        out
    };
    let nu = take(|p| (p.nu, p.nu_err), base.nu_rp);
    let gamma = take(|p| (p.gamma, p.gamma_err), base.gamma_rp);
    if nu.is_empty() && gamma.is_empty() {
        return Ok(Outcome::Skipped(
            "no rate group above rc with nu > nu_RP or gamma > gamma_RP".into(),
        ));
    }
    let size = (1600, 1200);
    let note = format!(
        "{} nu and {} gamma points above rc, {}",
        nu.len(),
        gamma.len(),
        if law.is_some() {
            "with our fitted law"
        } else {
            "against the paper's law (ours needs three rates above rc)"
        }
    );
    let fig = Fig5 {
        nu,
        gamma,
        law: law.cloned(),
        baseline: base,
        at_or_below_rc,
        not_above_rp,
        theme: Theme::for_width(size.0),
        size,
    };
    let (png, svg) = style::render(&fig, dir, "fig5_rate_law")?;
    Ok(Outcome::Drawn { png, svg, note })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_brackets_the_fit() {
        for (x, f, lo, hi) in power_band(&[0.5, 1.0, 10.0], (0.03, 0.004), (0.7, 0.04)) {
            assert!(lo <= f && f <= hi, "{x}: {lo} {f} {hi}");
        }
    }
}
