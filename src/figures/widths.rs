//! The width figure: the width of the percolation transition against N on log-log
//! axes, one colour per rate. Panel A: sd(f*)/mean(f*) of the frames' first spanning
//! forces f* in absolute force; panel B: the same of f*/⟨f⟩, in units of each frame's
//! mean contact force; panel C, when any rate has it: the same of q*, the fraction of
//! the frame's contacts kept at f* (the rank unit). Finite-size scaling gives width ~ N^{-1/(2 nu)}; each rate's
//! fitted line is drawn through its points, and a dashed grey line of slope -1/2
//! (nu = 1: what the frames' global-stress spread alone would give) for reference.

use super::style::{self, DrawResult, Figure, Marker, SeriesStyle, Swatch, Theme};
use super::Outcome;
use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// One unit's widths of one rate: `(N, width, error)` per size and the fitted line.
#[derive(Clone, Debug, Default)]
pub struct WidthSeries {
    /// `(N, width, error)`, one per size.
    pub points: Vec<(f64, f64, f64)>,
    /// d ln(width) / d ln N of the fit.
    pub slope: f64,
    /// nu = -1 / (2 slope) and its error.
    pub nu: (f64, f64),
}

/// The widths of one rate in the three threshold units.
#[derive(Clone, Debug, Default)]
pub struct RateWidths {
    /// Shear rate (1/tau0).
    pub rate: f64,
    /// In absolute force.
    pub force: WidthSeries,
    /// In units of each frame's mean contact force.
    pub mean_force: WidthSeries,
    /// Of the kept fraction q* (the rank unit); no points where q* was not recorded.
    pub rank: WidthSeries,
}

impl WidthSeries {
    /// At least two sizes have a width: a line can be drawn.
    fn is_drawable(&self) -> bool {
        self.points.iter().filter(|p| p.1 > 0.0).count() >= 2
    }
}

/// Which unit's series of a rate a panel shows.
type Unit = fn(&RateWidths) -> &WidthSeries;

const REFERENCE: RGBColor = RGBColor(150, 150, 150);

struct FigWidths<'a> {
    rates: &'a [RateWidths],
    /// The panels: force and mean-force always, rank when any rate has its widths.
    units: Vec<(Unit, [&'static str; 2])>,
    theme: Theme,
    size: (u32, u32),
}

/// The panels of `rates`: absolute force, mean-force and the rank unit, each when some
/// rate has the widths of two sizes in it (an analysis in the rank unit has only the
/// last: its f* is a kept fraction, not a force).
fn panels(rates: &[RateWidths]) -> Vec<(Unit, [&'static str; 2])> {
    let candidates: [(Unit, [&'static str; 2]); 3] = [
        (
            |r| &r.force,
            ["width sd(f*)/mean(f*), absolute force", "sd(f*)/mean(f*)"],
        ),
        (
            |r| &r.mean_force,
            [
                "width of f*/\u{27E8}f\u{27E9}, mean-force units",
                "sd/mean of f*/\u{27E8}f\u{27E9}",
            ],
        ),
        (
            |r| &r.rank,
            [
                "width sd(q*)/mean(q*), kept fraction (rank)",
                "sd(q*)/mean(q*)",
            ],
        ),
    ];
    candidates
        .into_iter()
        .filter(|(get, _)| rates.iter().any(|r| get(r).is_drawable()))
        .collect()
}

/// The line of slope `slope` through the weighted centroid of `points` in ln-ln (the
/// weights of the fit: (width / error)^2), as `(ln N0, ln w0)`.
fn centroid(points: &[(f64, f64, f64)]) -> Option<(f64, f64)> {
    let (mut sw, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for &(n, w, e) in points {
        if n > 0.0 && w > 0.0 && e > 0.0 {
            let wt = (w / e).powi(2);
            sw += wt;
            sx += wt * n.ln();
            sy += wt * w.ln();
        }
    }
    (sw > 0.0).then(|| (sx / sw, sy / sw))
}

impl Figure for FigWidths<'_> {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let th = self.theme;
        let w = self.size.0 as i32;
        let entries = self.legend_entries();
        let top = style::legend_height(root, &entries, w, &th);
        style::legend(root, &entries, (0, w), 0, &th)?;
        let (_, body) = root.split_vertically(top);
        let panels = body.split_evenly((1, self.units.len()));
        let (n_min, n_max) = style::finite_range(
            self.units
                .iter()
                .flat_map(|(get, _)| self.points(*get))
                .map(|p| p.0),
        )
        .unwrap_or((1.0, 10.0));
        let x = (n_min / 1.4, n_max * 1.4);
        for (k, (get, y_title)) in self.units.iter().enumerate() {
            self.draw_panel(root, &panels[k], k, *get, y_title, x)?;
        }
        Ok(())
    }
}

impl FigWidths<'_> {
    /// One entry a rate (its nu in every panel's unit), and the nu = 1 reference.
    fn legend_entries(&self) -> Vec<(Swatch, String)> {
        let mut entries: Vec<(Swatch, String)> = self
            .rates
            .iter()
            .enumerate()
            .map(|(i, r)| {
                (
                    Swatch::Point(style::size_colour(i), Marker::Circle),
                    format!(
                        "\u{03B3}\u{0307} = {}: \u{03BD} = {}",
                        r.rate,
                        self.units
                            .iter()
                            .zip(["A", "B", "C"])
                            .filter(|((get, _), _)| get(r).nu.0.is_finite())
                            .map(|((get, _), letter)| {
                                let nu = get(r).nu;
                                format!("{} ({letter})", style::fmt_paren(nu.0, nu.1))
                            })
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })
            .collect();
        entries.push((
            Swatch::Dashed(REFERENCE),
            "N^{\u{2212}1/2} (\u{03BD} = 1)".to_string(),
        ));
        entries
    }

    /// Every rate's (N, width, error) in one unit, positive ones only.
    fn points(&self, get: Unit) -> impl Iterator<Item = (f64, f64, f64)> + '_ {
        self.rates
            .iter()
            .flat_map(move |r| get(r).points.iter().copied())
            .filter(|p| p.0 > 0.0 && p.1 > 0.0)
    }

    /// Panel `k`: the widths in one unit against N, log-log, each rate with its fitted
    /// slope, over the x range `(x_lo, x_hi)` all panels share.
    fn draw_panel<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        area: &DrawingArea<DB, Shift>,
        k: usize,
        get: Unit,
        y_title: &[&str; 2],
        (x_lo, x_hi): (f64, f64),
    ) -> DrawResult<DB> {
        let th = self.theme;
        let ys = self
            .points(get)
            .flat_map(|p| [p.1, (p.1 - p.2).max(p.1 * 0.5), p.1 + p.2]);
        let (y_min, y_max) = style::finite_range(ys).unwrap_or((1e-3, 1.0));
        let (y_lo, y_hi) = (y_min / 1.15, y_max * 1.15);
        let mut chart = style::log_log_chart(area, &th, (x_lo, x_hi), (y_lo, y_hi), 5)?;
        // plotters' log ticks crowd (x) or vanish (y, less than a decade): our own,
        // at the sizes and at 1, 1.5, 2, 3, 5, 7 per decade
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .disable_y_axis()
            .draw()?;
        let plot = style::pixel_rect(chart.plotting_area());
        let map = |x: f64, y: f64| chart.backend_coord(&(x.clamp(x_lo, x_hi), y.clamp(y_lo, y_hi)));
        self.draw_ticks(root, &map, get, (x_lo, (y_lo, y_hi)))?;
        self.draw_rates(root, &map, get, (x_lo, x_hi), (y_lo, y_hi))?;
        style::frame(root, plot)?;
        style::axis_titles(
            root,
            style::pixel_rect(area),
            plot,
            &["number of particles N", "N"],
            y_title,
            th.text,
        )?;
        style::panel_letter(root, style::pixel_rect(area), ["A", "B", "C"][k], &th)
    }

    /// Ticks at the sizes (x) and at 1, 1.5, 2, 3, 5, 7 per decade (y).
    fn draw_ticks<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        map: &dyn Fn(f64, f64) -> (i32, i32),
        get: Unit,
        (x_lo, (y_lo, y_hi)): (f64, (f64, f64)),
    ) -> DrawResult<DB> {
        let th = self.theme;
        let tick = (0.4 * th.tick) as i32;
        let mut sizes: Vec<f64> = self.points(get).map(|p| p.0).collect();
        sizes.sort_by(f64::total_cmp);
        sizes.dedup();
        for n in sizes {
            let (x, y) = map(n, y_lo);
            root.draw(&PathElement::new(
                vec![(x, y), (x, y - tick)],
                BLACK.stroke_width(2),
            ))?;
            root.draw(&Text::new(
                format!("{}", n.round() as u64),
                (x, y + tick / 2),
                style::font(th.tick).pos(Pos::new(HPos::Center, VPos::Top)),
            ))?;
        }
        for decade in (y_lo.log10().floor() as i32)..=(y_hi.log10().ceil() as i32) {
            for m in [1.0, 1.5, 2.0, 3.0, 5.0, 7.0] {
                let v = m * 10f64.powi(decade);
                if v < y_lo || v > y_hi {
                    continue;
                }
                let (x, y) = map(x_lo, v);
                root.draw(&PathElement::new(
                    vec![(x, y), (x + tick, y)],
                    BLACK.stroke_width(2),
                ))?;
                root.draw(&Text::new(
                    style::fmt_tick(v),
                    (x - tick / 2, y),
                    style::font(th.tick).pos(Pos::new(HPos::Right, VPos::Center)),
                ))?;
            }
        }
        Ok(())
    }

    /// The nu = 1 reference, then each rate's points and fitted slope.
    fn draw_rates<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        map: &dyn Fn(f64, f64) -> (i32, i32),
        get: Unit,
        (x_lo, x_hi): (f64, f64),
        (y_lo, y_hi): (f64, f64),
    ) -> DrawResult<DB> {
        let th = self.theme;
        // a line of `slope` through (x0, y0) in ln-ln, over N from n.0 to n.1
        let line_through = |(x0, y0): (f64, f64), slope: f64, n: (f64, f64)| -> Vec<(i32, i32)> {
            let (a, b) = (n.0.max(x_lo).ln(), n.1.min(x_hi).ln());
            (0..=40)
                .map(|i| a + (b - a) * i as f64 / 40.0)
                .map(|lx| (lx.exp(), (y0 + slope * (lx - x0)).exp()))
                .filter(|&(_, y)| y >= y_lo && y <= y_hi)
                .map(|(x, y)| map(x, y))
                .collect()
        };
        // the nu = 1 reference through the first rate's smallest size
        if let Some(&(n, wd, _)) = self.rates.first().and_then(|r| get(r).points.first()) {
            let pixels = line_through((n.ln(), wd.ln()), -0.5, (x_lo, x_hi));
            style::dashed_path(root, &pixels, &REFERENCE, th.line)?;
        }
        for (i, r) in self.rates.iter().enumerate() {
            let s = get(r);
            let colour = style::size_colour(i);
            let span = style::finite_range(s.points.iter().map(|p| p.0)).unwrap_or((1.0, 1.0));
            if let (Some(c), true) = (centroid(&s.points), s.slope.is_finite()) {
                let pixels = line_through(c, s.slope, (span.0 / 1.15, span.1 * 1.15));
                if pixels.len() > 1 {
                    root.draw(&PathElement::new(pixels, colour.stroke_width(th.line)))?;
                }
            }
            style::series(
                root,
                map,
                &s.points,
                &SeriesStyle {
                    colour,
                    marker: Marker::Circle,
                    radius: (0.3 * th.text) as i32,
                    line: 0,
                },
            )?;
        }
        Ok(())
    }
}

/// Draw the width figure of `rates` into `dir` as `fig_widths.png` and `.svg`; skipped
/// when no rate has two sizes with a width.
pub fn fig_widths(rates: &[RateWidths], dir: &Path) -> Result<Outcome> {
    let drawn: Vec<RateWidths> = rates
        .iter()
        .filter(|r| {
            [&r.force, &r.mean_force, &r.rank]
                .iter()
                .any(|s| s.is_drawable())
        })
        .cloned()
        .collect();
    if drawn.is_empty() {
        return Ok(Outcome::Skipped(
            "no rate has the transition widths of two sizes".into(),
        ));
    }
    let units = panels(&drawn);
    let size = (1200 * units.len() as u32, 1150);
    let fig = FigWidths {
        rates: &drawn,
        units,
        theme: Theme::for_width(size.0),
        size,
    };
    let (png, svg) = style::render(&fig, dir, "fig_widths")?;
    Ok(Outcome::Drawn {
        png,
        svg,
        note: format!("{} rates", drawn.len()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_centroid_is_the_weighted_mean_in_ln_ln() {
        // equal relative errors: equal weights, the plain mean of ln N and ln w
        let c = centroid(&[(100.0, 0.1, 0.01), (10000.0, 0.01, 0.001)]).unwrap();
        assert!((c.0 - 1000f64.ln()).abs() < 1e-12);
        assert!((c.1 - 0.001f64.sqrt().ln()).abs() < 1e-12);
        assert!(centroid(&[(100.0, 0.1, 0.0)]).is_none());
    }

    #[test]
    fn draws_a_panel_per_unit_and_skips_without_widths() {
        let tmp = tempfile::tempdir().unwrap();
        let series = |nu: f64| WidthSeries {
            points: [2048.0, 4096.0, 8192.0]
                .iter()
                .map(|&n: &f64| (n, 0.05 * (n / 2048.0).powf(-0.5 / nu), 0.001))
                .collect(),
            slope: -0.5 / nu,
            nu: (nu, 0.03),
        };
        let rates = [
            RateWidths {
                rate: 1e-3,
                force: series(1.8),
                mean_force: series(2.2),
                rank: series(1.3),
            },
            RateWidths {
                rate: 1e-4,
                force: series(1.2),
                mean_force: series(1.5),
                rank: WidthSeries::default(),
            },
        ];
        match fig_widths(&rates, tmp.path()).unwrap() {
            Outcome::Drawn { png, svg, .. } => {
                assert!(png.is_file() && svg.is_file());
                let text = std::fs::read_to_string(svg).unwrap();
                assert!(
                    text.contains("1.80(3)")
                        && text.contains("1.50(3)")
                        && text.contains("1.30(3)"),
                    "legend"
                );
            }
            Outcome::Skipped(why) => panic!("skipped: {why}"),
        }
        let empty = [RateWidths::default()];
        assert!(matches!(
            fig_widths(&empty, tmp.path()).unwrap(),
            Outcome::Skipped(_)
        ));
    }
}
