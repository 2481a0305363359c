//! Fig. 2: finite-size scaling of one rate group. Panels A-C show P_s, P_inf and
//! chi against f_t, one colour and marker per N, with the standard errors of the
//! group means as error bars; each inset shows the collapse (SPEC §5, d = 2)
//! x = N^(1/(2 nu)) (f_t - f_c) against P_s, P_inf N^(beta/(2 nu)) and
//! chi N^(-gamma/(2 nu)), at the fitted f_c, nu, beta, gamma. Without fitted
//! exponents the insets are left out (never guessed).

use super::style::{self, DrawResult, Figure, Marker, PixelRect, SeriesStyle, Swatch, Theme};
use super::{Collapse, FitInputs, Outcome};
use crate::error::Result;
use crate::frame::thresholds::ThresholdUnit;
use crate::group::same_rate;
use crate::reduce::curves::GroupCurves;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const MARKERS: [Marker; 4] = [
    Marker::Circle,
    Marker::Square,
    Marker::Triangle,
    Marker::Diamond,
];

/// One system size's curves.
struct SizeCurves {
    n: usize,
    f_t: Vec<f64>,
    /// P_s, P_inf, chi means.
    mean: [Vec<f64>; 3],
    /// Their standard errors.
    err: [Vec<f64>; 3],
}

struct Fig2 {
    /// What percolates, when not the force chains (the legend's first words).
    clusters: Option<&'static str>,
    /// Unit of the thresholds (the x axis).
    unit: ThresholdUnit,
    sizes: Vec<SizeCurves>,
    collapse: Option<Collapse>,
    rate: Option<f64>,
    theme: Theme,
    size: (u32, u32),
}

/// Titles of the three observables (long, short) and their collapsed forms.
const Y_TITLES: [[&str; 2]; 3] = [
    ["spanning probability P_{s}", "P_{s}"],
    ["percolation strength P_{\u{221E}}", "P_{\u{221E}}"],
    ["mean cluster size \u{03C7}", "\u{03C7}"],
];
const INSET_Y: [&str; 3] = [
    "P_{s}",
    "P_{\u{221E}}N^{\u{03B2}/2\u{03BD}}",
    "\u{03C7}N^{\u{2212}\u{03B3}/2\u{03BD}}",
];

impl Fig2 {
    /// Collapsed points `(x, y, err)` of observable `k` for size `s`.
    fn collapsed(&self, c: &Collapse, s: &SizeCurves, k: usize) -> Vec<(f64, f64, f64)> {
        let n = s.n as f64;
        let xs = n.powf(1.0 / (2.0 * c.nu));
        let ys = match k {
            0 => 1.0,
            1 => n.powf(c.beta / (2.0 * c.nu)),
            _ => n.powf(-c.gamma / (2.0 * c.nu)),
        };
        s.f_t
            .iter()
            .zip(&s.mean[k])
            .zip(&s.err[k])
            .map(|((f, y), e)| (xs * (f - c.f_c), y * ys, e * ys))
            .collect()
    }

    /// The x window of the insets: where some P_s is strictly between 0.02 and
    /// 0.98 (the transition region), padded; the whole range if there is none.
    fn inset_window(&self, c: &Collapse) -> (f64, f64) {
        let mut inside = Vec::new();
        let mut all = Vec::new();
        for s in &self.sizes {
            for p in self.collapsed(c, s, 0) {
                all.push(p.0);
                if p.1 > 0.02 && p.1 < 0.98 {
                    inside.push(p.0);
                }
            }
        }
        let (lo, hi) = style::finite_range(inside)
            .or_else(|| style::finite_range(all))
            .unwrap_or((-1.0, 1.0));
        let w = (hi - lo).max(1e-9);
        (lo - 0.6 * w, hi + 0.6 * w)
    }

    /// The f_t window of the main panels: where some size's P_s is strictly between
    /// 0.02 and 0.98 (where P_s moves), widened by half its width on each side and kept
    /// inside the grid; the whole grid when P_s never moves (issue 11: the whole grid
    /// left the transition ~15% of the panel).
    fn main_window(&self) -> (f64, f64) {
        let grid = style::finite_range(self.sizes.iter().flat_map(|s| s.f_t.iter().cloned()))
            .unwrap_or((0.0, 1.0));
        let moving = style::finite_range(self.sizes.iter().flat_map(|s| {
            s.f_t
                .iter()
                .zip(&s.mean[0])
                .filter(|(_, p)| **p > 0.02 && **p < 0.98)
                .map(|(f, _)| *f)
        }));
        match moving {
            Some((lo, hi)) if hi > lo => {
                let w = hi - lo;
                ((lo - 0.5 * w).max(grid.0), (hi + 0.5 * w).min(grid.1))
            }
            _ => grid,
        }
    }

    /// Each size's (f_t, mean, error) of observable `k` inside the x window.
    fn panel_points(&self, k: usize, window: (f64, f64)) -> Vec<Vec<(f64, f64, f64)>> {
        self.sizes
            .iter()
            .map(|s| {
                s.f_t
                    .iter()
                    .zip(&s.mean[k])
                    .zip(&s.err[k])
                    .map(|((x, y), e)| (*x, *y, *e))
                    .filter(|p| (window.0..=window.1).contains(&p.0))
                    .collect()
            })
            .collect()
    }

    fn panel<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        area: &DrawingArea<DB, Shift>,
        k: usize,
    ) -> DrawResult<DB> {
        let th = &self.theme;
        let window = self.main_window();
        let (x_lo, x_hi) = style::padded(window.0, window.1, 0.03);
        let points = self.panel_points(k, window);
        let y_hi = panel_top(&points, k);
        // Room for the inset: a corner free of data, with headroom added above the
        // curves when no corner is free.
        let placement = self
            .collapse
            .as_ref()
            .map(|_| place_inset(&points, (x_lo, x_hi), y_hi));
        let y_top = y_hi * placement.map(|p| p.headroom).unwrap_or(1.0);
        let (xd, yd) = (
            style::tick_decimals(x_lo, x_hi, 5),
            style::tick_decimals(0.0, y_top, 6),
        );
        let mut chart = ChartBuilder::on(area)
            .margin_top((0.5 * th.text) as i32)
            .margin_right((0.7 * th.text) as i32)
            .x_label_area_size(th.x_label_area())
            .y_label_area_size(th.y_label_area(style::label_chars(0.0, y_top, yd)))
            .build_cartesian_2d(x_lo..x_hi, 0.0..y_top)?;
        // Probabilities and fractions: no tick labels above 1 in the headroom.
        let y_max_label = if k < 2 { 1.0 + 1e-9 } else { f64::INFINITY };
        chart
            .configure_mesh()
            .disable_mesh()
            .label_style(style::font(th.tick))
            .x_labels(5)
            .y_labels(6)
            .x_label_formatter(&|v| style::fmt_fixed(*v, xd))
            .y_label_formatter(&|v| {
                if *v <= y_max_label {
                    style::fmt_fixed(*v, yd)
                } else {
                    String::new()
                }
            })
            .axis_style(BLACK.stroke_width(2))
            .draw()?;
        let plot = style::pixel_rect(chart.plotting_area());
        let map = |x: f64, y: f64| chart.backend_coord(&(x, y.clamp(0.0, y_top)));
        let radius = (0.22 * th.text) as i32;
        for (i, pts) in points.iter().enumerate() {
            style::series(
                root,
                &map,
                pts,
                &SeriesStyle {
                    colour: style::size_colour(i),
                    marker: MARKERS[i % MARKERS.len()],
                    radius,
                    line: th.line,
                },
            )?;
        }
        if let (Some(c), Some(p)) = (&self.collapse, placement) {
            self.inset(root, p.rect_in(plot), k, c)?;
        }
        style::frame(root, plot)?;
        let area_rect = style::pixel_rect(area);
        style::axis_titles(
            root,
            area_rect,
            plot,
            &x_titles(self.unit),
            &Y_TITLES[k],
            th.text,
        )?;
        style::panel_letter(root, area_rect, ["A", "B", "C"][k], th)
    }

    fn inset<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        rect: PixelRect,
        k: usize,
        c: &Collapse,
    ) -> DrawResult<DB> {
        let th = &self.theme;
        let corner = (rect.0, rect.1);
        let (iw, ih) = (rect.2 - rect.0, rect.3 - rect.1);
        let area = root.clone().shrink(corner, (iw as u32, ih as u32));
        area.fill(&WHITE)?;
        let (wx_lo, wx_hi) = self.inset_window(c);
        let pts = self.inset_points(c, k, (wx_lo, wx_hi));
        let (y_lo, y_hi) =
            style::finite_range(pts.iter().flatten().map(|p| p.1)).unwrap_or((0.0, 1.0));
        let (y_lo, y_hi) = style::padded(y_lo.min(0.0), y_hi, 0.06);
        let small = th.small;
        let inset_theme = Theme {
            text: small,
            tick: small * 0.9,
            small,
            line: th.line,
        };
        let (xd, yd) = (
            style::tick_decimals(wx_lo, wx_hi, 4),
            style::tick_decimals(y_lo, y_hi, 4),
        );
        let mut chart = ChartBuilder::on(&area)
            .margin_top((1.5 * small) as i32)
            .margin_right((0.6 * small) as i32)
            .x_label_area_size(inset_theme.x_label_area())
            .y_label_area_size(inset_theme.y_label_area(style::label_chars(y_lo, y_hi, yd)))
            .build_cartesian_2d(wx_lo..wx_hi, y_lo..y_hi)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .label_style(style::font(inset_theme.tick))
            .x_labels(4)
            .y_labels(4)
            .x_label_formatter(&|v| style::fmt_fixed(*v, xd))
            .y_label_formatter(&|v| style::fmt_fixed(*v, yd))
            .axis_style(BLACK.stroke_width(1))
            .draw()?;
        let iplot = style::pixel_rect(chart.plotting_area());
        let map = |x: f64, y: f64| chart.backend_coord(&(x, y.clamp(y_lo, y_hi)));
        for (i, p) in pts.iter().enumerate() {
            style::series(
                root,
                &map,
                p,
                &SeriesStyle {
                    colour: style::size_colour(i),
                    marker: MARKERS[i % MARKERS.len()],
                    radius: (0.16 * th.text) as i32,
                    line: 0,
                },
            )?;
        }
        // Outer frame of the inset, then its own axis frame and titles.
        root.draw(&Rectangle::new(
            [corner, (corner.0 + iw, corner.1 + ih)],
            BLACK.stroke_width(1),
        ))?;
        style::frame(root, iplot)?;
        style::axis_titles(
            root,
            (corner.0, corner.1, corner.0 + iw, corner.1 + ih),
            iplot,
            &[if self.unit == ThresholdUnit::Rank {
                "N^{1/2\u{03BD}}(q \u{2212} q_{c})"
            } else {
                "N^{1/2\u{03BD}}(f_{t} \u{2212} f_{c})"
            }],
            &[INSET_Y[k]],
            small,
        )?;
        self.inset_label(root, corner, iw, iplot.1, k, c)
    }

    /// Each size's collapsed points of panel `k` inside the inset's x window.
    fn inset_points(
        &self,
        c: &Collapse,
        k: usize,
        (wx_lo, wx_hi): (f64, f64),
    ) -> Vec<Vec<(f64, f64, f64)>> {
        self.sizes
            .iter()
            .map(|s| {
                self.collapsed(c, s, k)
                    .into_iter()
                    .filter(|p| p.0 >= wx_lo && p.0 <= wx_hi && p.1.is_finite())
                    .collect()
            })
            .collect()
    }

    /// The exponent this inset's collapse determines (with f_c when it fits), above
    /// the inset's plot, whose top is at `iy0`.
    fn inset_label<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        corner: (i32, i32),
        iw: i32,
        iy0: i32,
        k: usize,
        c: &Collapse,
    ) -> DrawResult<DB> {
        let small = self.theme.small;
        let (sym, v, e) = match k {
            0 => ("\u{03BD}", c.nu, c.nu_err),
            1 => ("\u{03B2}", c.beta, c.beta_err),
            _ => ("\u{03B3}", c.gamma, c.gamma_err),
        };
        let label = if e.is_finite() {
            format!("{sym} = {}", style::fmt_plus_minus(v, e))
        } else {
            format!("{sym} = {}", style::fmt_tick(v))
        };
        // Above the inset's plot, so it never covers a point, and inside the inset's
        // width: the full form when it fits at >= 3/4 of the inset's text size, else
        // the exponent alone (f_c is in panel A's title), shrunk to fit if need be.
        let critical = if self.unit == ThresholdUnit::Rank {
            "q_{c}"
        } else {
            "f_{c}"
        };
        let full = format!("{critical} = {}, {label}", style::fmt_sig(c.f_c, 4));
        let room = (iw - 8).max(1) as f64;
        let fit = |t: &str| (room / style::rich_width(root, t, small)).min(1.0);
        let (text, size) = if fit(&full) >= 0.75 || k == 0 {
            let f = fit(&full);
            (full, small * f)
        } else {
            let f = fit(&label);
            (label, small * f)
        };
        let half = (style::rich_width(root, &text, size) / 2.0).ceil() as i32 + 4;
        let width = root.dim_in_pixel().0 as i32;
        let centre_x = (corner.0 + iw / 2).clamp(half, (width - half).max(half));
        style::rich(
            root,
            &text,
            (centre_x, iy0 - (0.75 * small) as i32),
            size,
            false,
            &BLACK,
        )
    }
}

/// An inset's place in a plot, as fractions of the plot (v from the bottom),
/// and the factor by which the y range is extended to make room for it.
#[derive(Clone, Copy, Debug)]
struct Placement {
    u0: f64,
    v0: f64,
    w: f64,
    h: f64,
    headroom: f64,
}

impl Placement {
    /// The inset's pixel rectangle in the plot rectangle `(x0, y0, x1, y1)`.
    fn rect_in(&self, (x0, y0, x1, y1): PixelRect) -> PixelRect {
        let (w, h) = ((x1 - x0) as f64, (y1 - y0) as f64);
        (
            x0 + (self.u0 * w) as i32,
            y1 - ((self.v0 + self.h) * h) as i32,
            x0 + ((self.u0 + self.w) * w) as i32,
            y1 - (self.v0 * h) as i32,
        )
    }
}

/// The largest corner rectangle (58-75% of the plot wide, 42-60% high: narrower insets
/// crowd their tick labels and overflow their titles) free of the curves,
/// their error bars and their markers; when none is at least half by half, the y
/// range is extended upwards step by step until one is.
fn place_inset(points: &[Vec<(f64, f64, f64)>], x: (f64, f64), y_hi: f64) -> Placement {
    let mut samples = Vec::new();
    for pts in points {
        let norm: Vec<(f64, f64, f64)> = pts
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .map(|p| {
                let e = if p.2.is_finite() { p.2 } else { 0.0 };
                ((p.0 - x.0) / (x.1 - x.0), p.1 / y_hi, e / y_hi)
            })
            .collect();
        for p in &norm {
            samples.push((p.0, p.1 + p.2));
            samples.push((p.0, p.1 - p.2));
        }
        for w in norm.windows(2) {
            for t in 0..8 {
                let t = t as f64 / 8.0;
                samples.push((
                    w[0].0 + t * (w[1].0 - w[0].0),
                    w[0].1 + t * (w[1].1 - w[0].1),
                ));
            }
        }
    }
    let m = 0.025;
    let widths = [0.75, 0.7, 0.64, 0.58];
    let heights = [0.6, 0.55, 0.5, 0.45, 0.42];
    let mut best: Option<(f64, Placement)> = None;
    for headroom in [1.0, 1.15, 1.3, 1.5, 1.75, 2.0, 2.3, 2.6] {
        for &w in &widths {
            for &h in &heights {
                for (u0, v0) in [
                    (1.0 - w - m, 1.0 - h - m),
                    (m, 1.0 - h - m),
                    (1.0 - w - m, m),
                    (m, m),
                ] {
                    let free = samples.iter().all(|(u, v)| {
                        let v = v / headroom;
                        !(*u >= u0 - m && *u <= u0 + w + m && v >= v0 - m && v <= v0 + h + m)
                    });
                    // Headroom costs, but less than an unreadably small inset.
                    let score = w * h / headroom.sqrt();
                    if free && best.is_none_or(|(s, _)| score > s) {
                        best = Some((
                            score,
                            Placement {
                                u0,
                                v0,
                                w,
                                h,
                                headroom,
                            },
                        ));
                    }
                }
            }
        }
        if best.is_some_and(|(_, p)| p.w * p.h >= 0.28) {
            break;
        }
    }
    best.map(|(_, p)| p).unwrap_or(Placement {
        u0: 1.0 - 0.58 - m,
        v0: 1.0 - 0.45 - m,
        w: 0.58,
        h: 0.45,
        headroom: 2.6,
    })
}

impl Figure for Fig2 {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let th = self.theme;
        let w = self.size.0 as i32;
        let rate = match self.rate {
            Some(r) => format!(
                "shear rate {} \u{03C4}_{{0}}^{{\u{2212}1}}:",
                style::fmt_power(r)
            ),
            None => "shear rate unknown:".into(),
        };
        let rate = match self.clusters {
            Some(c) => format!("{c}, {rate}"),
            None => rate,
        };
        let mut entries: Vec<(Swatch, String)> = vec![(Swatch::Text, rate)];
        entries.extend(self.sizes.iter().enumerate().map(|(i, s)| {
            (
                Swatch::Series(style::size_colour(i), MARKERS[i % MARKERS.len()]),
                format!("N = {}", s.n),
            )
        }));
        let top = style::legend_height(root, &entries, w, &th);
        style::legend(root, &entries, (0, w), 0, &th)?;
        let (_, body) = root.split_vertically(top);
        let panels = body.split_evenly((1, 3));
        for (k, p) in panels.iter().enumerate() {
            self.panel(root, p, k)?;
        }
        Ok(())
    }
}

/// Titles of the threshold axis (long, short) in `unit`.
fn x_titles(unit: ThresholdUnit) -> [&'static str; 2] {
    match unit {
        ThresholdUnit::Force => ["threshold force f_{t} (K_{n}d_{0})", "f_{t} (K_{n}d_{0})"],
        ThresholdUnit::MeanForce => [
            "threshold f_{t} / <f> (the frame's mean force)",
            "f_{t} / <f>",
        ],
        ThresholdUnit::Rank => ["kept fraction of contacts q (strongest first)", "q"],
    }
}

/// Draw Fig. 2 for the rate group `rate` (None: the lowest known rate) into `dir`.
pub fn fig2_fss(
    groups: &[GroupCurves],
    fits: &FitInputs,
    rate: Option<f64>,
    dir: &Path,
) -> Result<Outcome> {
    draw_fig2(groups, fits, rate, dir, None)
}

/// Fig. 2 of the rigid clusters (`--rigidity`): the same panels from the rigid-cluster
/// curves of the same frames, with the rigid clusters' collapses as insets, as
/// `fig2_fss_rigid`; beside `fig2_fss` it shows where each kind of cluster percolates.
pub fn fig2_fss_rigid(
    rigid_groups: &[GroupCurves],
    rigid_fits: &FitInputs,
    rate: Option<f64>,
    dir: &Path,
) -> Result<Outcome> {
    draw_fig2(rigid_groups, rigid_fits, rate, dir, Some("rigid clusters"))
}

/// The top of panel `k`'s y axis: 6% above the highest point with its error bar (at
/// least 1 for P_s, panel 0).
fn panel_top(points: &[Vec<(f64, f64, f64)>], k: usize) -> f64 {
    let y_hi = style::finite_range(points.iter().flatten().map(|(_, m, e)| m + e.max(0.0)))
        .map(|r| r.1)
        .unwrap_or(1.0)
        .max(if k == 0 { 1.0 } else { 1e-9 });
    y_hi * 1.06
}

impl SizeCurves {
    /// A group's P_s, P_inf and chi curves with their errors.
    fn of(g: &GroupCurves) -> SizeCurves {
        let m = g.means();
        let e = g.errors();
        SizeCurves {
            n: g.key.n_particles,
            f_t: g.thresholds.clone(),
            mean: [m.p_s, m.p_inf, m.chi],
            err: [e.p_s, e.p_inf, e.chi],
        }
    }
}

/// The exponents the insets collapse with: the given collapse, else the fitted row of
/// `rate`; None unless f_c, nu > 0, beta and gamma are all finite.
fn fig2_collapse(fits: &FitInputs, rate: Option<f64>) -> Option<Collapse> {
    let collapse = fits.collapse.clone().or_else(|| {
        fits.exponents
            .iter()
            .find(|p| rate.is_some() && same_rate(Some(p.rate), rate))
            .map(Collapse::from)
    });
    collapse.filter(|c| {
        c.f_c.is_finite()
            && c.nu.is_finite()
            && c.nu > 0.0
            && c.beta.is_finite()
            && c.gamma.is_finite()
    })
}

fn draw_fig2(
    groups: &[GroupCurves],
    fits: &FitInputs,
    rate: Option<f64>,
    dir: &Path,
    clusters: Option<&'static str>,
) -> Result<Outcome> {
    let usable: Vec<&GroupCurves> = groups.iter().filter(|g| g.thresholds.len() >= 2).collect();
    if usable.is_empty() {
        return Ok(Outcome::Skipped(
            "no group with at least two thresholds in results.h5".into(),
        ));
    }
    let rate = match rate {
        Some(r) => Some(r),
        None => usable
            .iter()
            .filter_map(|g| g.key.rate)
            .min_by(|a, b| a.total_cmp(b)),
    };
    let first = usable.iter().find(|g| same_rate(g.key.rate, rate));
    let Some(first) = first else {
        return Ok(Outcome::Skipped(format!(
            "no group at the requested rate {rate:?}"
        )));
    };
    let mut chosen: Vec<&GroupCurves> = usable
        .iter()
        .copied()
        .filter(|g| {
            same_rate(g.key.rate, first.key.rate)
                && g.key.phi == first.key.phi
                && g.key.kn == first.key.kn
        })
        .collect();
    chosen.sort_by_key(|g| g.key.n_particles);
    let sizes: Vec<SizeCurves> = chosen.iter().map(|g| SizeCurves::of(g)).collect();
    let collapse = fig2_collapse(fits, rate);
    let note = format!(
        "rate {}, N = {}{}",
        rate.map(|r| format!("{r:e}"))
            .unwrap_or_else(|| "unknown".into()),
        sizes
            .iter()
            .map(|s| s.n.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        if collapse.is_some() {
            ", with collapse insets"
        } else {
            ", no insets (no fitted exponents for this rate)"
        }
    );
    let size = (2400, 1300);
    let fig = Fig2 {
        clusters,
        unit: first.threshold_unit,
        sizes,
        collapse,
        rate,
        theme: Theme::for_width(size.0),
        size,
    };
    let name = if clusters.is_some() {
        "fig2_fss_rigid"
    } else {
        "fig2_fss"
    };
    let (png, svg) = style::render(&fig, dir, name)?;
    Ok(Outcome::Drawn { png, svg, note })
}
