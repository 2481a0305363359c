//! Fig. 5: nu - nu_RP and gamma - gamma_RP against x = (rate - rc) / rc on log-log
//! axes, with the fitted a x^b and a' x^b and their standard-error regions (the
//! envelope of the fits with a, a', b moved by one error).

use super::exponents::with_rate;
use super::style::{self, DrawResult, Figure, Marker, SeriesStyle, Swatch, Theme};
use super::{rp, ExponentsRow, Outcome, RateLaw};
use crate::error::Result;
use crate::reference::paper;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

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

/// The curves of Fig. 5 over the x grid: our fitted laws with their bands (when there
/// is a law) and the paper's laws.
struct Curves {
    fits: Vec<(Band, RGBColor)>,
    paper: [(Vec<(f64, f64)>, RGBColor); 2],
}

impl Figure for Fig5 {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let th = self.theme;
        let top = self.draw_legend(root)?;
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
        let curves = self.curves(x_lo, x_hi);
        let (y_lo, y_hi) = self.y_axis(&curves, (x_min, x_max));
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
        self.draw_curves(root, &map, &curves, (y_lo, y_hi))?;
        self.draw_points(root, &map)?;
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
        self.label_rc(root, plot)?;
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
    /// The two legend rows (nu's, gamma's) across the top; returns the height they take.
    fn draw_legend<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<i32, DrawingAreaErrorKind<DB::ErrorType>> {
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
        Ok(h1 + h2 - (0.5 * th.text) as i32)
    }

    /// Our laws with their bands and the paper's, on 61 log-spaced x from `x_lo` to `x_hi`.
    fn curves(&self, x_lo: f64, x_hi: f64) -> Curves {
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
        let paper = [(paper::A, NU_COLOUR), (paper::A_PRIME, GAMMA_COLOUR)].map(|(amp, colour)| {
            (
                grid.iter().map(|&x| (x, amp * x.powf(paper::B))).collect(),
                colour,
            )
        });
        Curves { fits, paper }
    }

    /// The y axis (log): every point with its bar, and the curves within the data's x.
    fn y_axis(&self, curves: &Curves, (x_min, x_max): (f64, f64)) -> (f64, f64) {
        let ys = self
            .nu
            .iter()
            .chain(&self.gamma)
            .flat_map(|p| {
                let e = if p.2.is_finite() { p.2 } else { 0.0 };
                [p.1, p.1 + e, p.1 - e]
            })
            .chain(
                curves
                    .fits
                    .iter()
                    .flat_map(|(fit, _)| fit.iter())
                    .filter(|f| f.0 >= x_min && f.0 <= x_max)
                    .flat_map(|f| [f.2, f.3]),
            )
            .chain(
                curves
                    .paper
                    .iter()
                    .flat_map(|(c, _)| c.iter())
                    .filter(|p| p.0 >= x_min && p.0 <= x_max)
                    .map(|p| p.1),
            )
            .filter(|v| *v > 0.0);
        let (y_min, y_max) = style::finite_range(ys).unwrap_or((1e-3, 1.0));
        style::log_range(y_min, y_max)
    }

    /// Our laws (band and line) and the paper's (dashed).
    fn draw_curves<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        map: &dyn Fn(f64, f64) -> (i32, i32),
        curves: &Curves,
        (y_lo, y_hi): (f64, f64),
    ) -> DrawResult<DB> {
        let th = self.theme;
        for (fit, colour) in curves.fits.iter().map(|(f, c)| (f, *c)) {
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
        for (c, colour) in &curves.paper {
            let pixels: Vec<(i32, i32)> = c
                .iter()
                .filter(|p| p.1 >= y_lo && p.1 <= y_hi)
                .map(|p| map(p.0, p.1))
                .collect();
            style::dashed_path(root, &pixels, colour, th.line + 1)?;
        }
        Ok(())
    }

    /// The nu and gamma points with their bars.
    fn draw_points<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        map: &dyn Fn(f64, f64) -> (i32, i32),
    ) -> DrawResult<DB> {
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
                map,
                &shifted,
                &SeriesStyle {
                    colour,
                    marker,
                    radius: (0.3 * self.theme.text) as i32,
                    line: 0,
                },
            )?;
        }
        Ok(())
    }

    /// rc, written in the plot's top-left corner.
    fn label_rc<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        (x0, y0, _, _): (i32, i32, i32, i32),
    ) -> DrawResult<DB> {
        let th = self.theme;
        let rc = format!(
            "\u{03B3}\u{0307}_{{c}} = {} \u{03C4}_{{0}}^{{\u{2212}1}}",
            style::fmt_power(self.baseline.rc)
        );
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
        )
    }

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
