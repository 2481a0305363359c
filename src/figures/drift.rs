//! The drift figure: nu, beta/nu and gamma/nu of one rate fitted on subsets of its
//! sizes, against the smallest N of the subset (log axis). Filled circles: all sizes
//! from N_min up; open triangles: a window of consecutive sizes starting at N_min.
//! References: the rigidity-percolation band, random percolation (dashed red) and the
//! paper's law at this rate (dashed green; beta/nu has none, the paper's law is for
//! nu and gamma only).

use super::exponents::{
    class_references, value_panel, RateSeries, Reference, NU_TITLES, PAPER_LAW,
};
use super::style::{self, DrawResult, Figure, Marker, Swatch, Theme};
use super::{random_percolation, rp, ExponentsRow, Outcome};
use crate::error::Result;
use crate::reduce::drift::{DriftPoint, SizeSet};
use crate::reference::paper;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Colour of the windows of consecutive sizes.
const WINDOW: RGBColor = RGBColor(230, 120, 0);

struct FigDrift<'a> {
    points: &'a [DriftPoint],
    rate: f64,
    theme: Theme,
    size: (u32, u32),
}

/// A panel: y titles (long to short), the value and error of a row, the RP value
/// and half-width, random percolation's value, the paper's law at the rate.
type Panel = (
    [&'static str; 3],
    fn(&ExponentsRow) -> (f64, f64),
    (f64, f64),
    f64,
    Option<f64>,
);

impl Figure for FigDrift<'_> {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let th = self.theme;
        let entries = self.legend_entries();
        let w = self.size.0 as i32;
        let top = style::legend_height(root, &entries, w, &th);
        style::legend(root, &entries, (0, w), 0, &th)?;
        let (_, body) = root.split_vertically(top);
        let panels = body.split_evenly((1, 3));
        let n_lo = self
            .points
            .iter()
            .map(|p| p.row.n_min as f64)
            .fold(f64::INFINITY, f64::min);
        let n_hi = self
            .points
            .iter()
            .map(|p| p.row.n_min as f64)
            .fold(0.0, f64::max);
        for (k, (title, get, rp_value, random, law)) in self.panels().iter().enumerate() {
            let series = self.series(*get);
            let mut refs = class_references(*rp_value, *random);
            if let Some(v) = law {
                refs.push(Reference {
                    value: *v,
                    band: 0.0,
                    colour: PAPER_LAW,
                });
            }
            value_panel(
                root,
                &panels[k],
                &th,
                (n_lo / 1.3, n_hi * 1.3),
                &series,
                &refs,
                None,
                &["smallest size N_{min} in the fit", "N_{min}"],
                title,
                Some(["A", "B", "C"][k]),
            )?;
        }
        Ok(())
    }
}

impl FigDrift<'_> {
    /// The two size sets, the reference classes and the paper's law.
    fn legend_entries(&self) -> Vec<(Swatch, String)> {
        let window = self
            .points
            .iter()
            .find(|p| p.set == SizeSet::Window)
            .map_or(3, |p| p.row.n_sizes);
        vec![
            (
                Swatch::Point(style::DATA, Marker::Circle),
                "all sizes from N_{min} up".to_string(),
            ),
            (
                Swatch::Point(WINDOW, Marker::Triangle),
                format!("{window} consecutive sizes from N_{{min}}"),
            ),
            (
                Swatch::Band(style::BAND),
                "rigidity percolation (RP)".to_string(),
            ),
            (
                Swatch::Dashed(style::RANDOM_PERC),
                "random percolation".to_string(),
            ),
            (
                Swatch::Dashed(PAPER_LAW),
                format!("the paper's law at rate {}", self.rate),
            ),
        ]
    }

    /// The three panels: nu, beta/nu and gamma/nu, with their RP and random-percolation
    /// values and (for nu and gamma/nu) the paper's law at this rate.
    fn panels(&self) -> [Panel; 3] {
        let (law_nu, law_gamma) = paper::law_at(self.rate);
        let ratio = |a: (f64, f64), b: (f64, f64)| {
            let r = a.0 / b.0;
            (r, r * ((a.1 / a.0).powi(2) + (b.1 / b.0).powi(2)).sqrt())
        };
        [
            (
                NU_TITLES,
                |p| (p.nu, p.nu_err),
                rp::NU,
                random_percolation::NU,
                Some(law_nu),
            ),
            (
                ["\u{03B2}/\u{03BD}"; 3],
                |p| (p.beta_over_nu, p.beta_over_nu_err),
                ratio(rp::BETA, rp::NU),
                random_percolation::BETA_OVER_NU,
                None,
            ),
            (
                ["\u{03B3}/\u{03BD}"; 3],
                |p| (p.gamma_over_nu, p.gamma_over_nu_err),
                ratio(rp::GAMMA, rp::NU),
                random_percolation::GAMMA_OVER_NU,
                Some(law_gamma / law_nu),
            ),
        ]
    }

    /// Both size sets' points of one exponent; windows a little to the right, so that
    /// bars at one N_min stay apart.
    fn series(&self, get: fn(&ExponentsRow) -> (f64, f64)) -> [RateSeries; 2] {
        [
            (SizeSet::From, style::DATA, Marker::Circle, 1.0),
            (SizeSet::Window, WINDOW, Marker::Triangle, 10f64.powf(0.03)),
        ]
        .map(|(set, colour, marker, shift)| RateSeries {
            points: self
                .points
                .iter()
                .filter(|p| p.set == set)
                .map(|p| {
                    let (v, e) = get(&p.row);
                    (p.row.n_min as f64 * shift, v, e)
                })
                .filter(|p| p.1.is_finite())
                .collect(),
            colour,
            marker,
        })
    }
}

/// Draw the drift figure of one rate's points into `dir` as
/// `fig_drift_rate<rate>.png` and `.svg`.
pub fn fig_drift(points: &[DriftPoint], dir: &Path) -> Result<Outcome> {
    let Some(first) = points.iter().find(|p| p.row.nu.is_finite()) else {
        return Ok(Outcome::Skipped("no size set was fitted".into()));
    };
    let rate = first.row.rate;
    let size = (2400, 950);
    let fig = FigDrift {
        points,
        rate,
        theme: Theme::for_width(size.0),
        size,
    };
    let name = format!("fig_drift_rate{rate:e}");
    let (png, svg) = style::render(&fig, dir, &name)?;
    Ok(Outcome::Drawn {
        png,
        svg,
        note: format!("{} size sets", points.len()),
    })
}
