//! Fig. 4: eta from g(r) (circles), from 2 beta / nu (triangles), from 2 - gamma / nu
//! (diamonds, when given) and 2 (2 - d_f) (squares) against the rate, with the RP band.

use super::exponents::{
    rate_span, value_panel, with_rate, Getter, RateSeries, Reference, RATE_TITLE,
};
use super::style::{self, DrawResult, Figure, Marker, Swatch, Theme};
use super::{rp, ExponentsRow, Outcome};
use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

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

/// The four estimates of eta as series against the rate (each nudged along the log
/// axis so overlapping bars stay apart), with their legend entries; an estimate with
/// no finite point is left out.
fn eta_series(points: &[&ExponentsRow]) -> (Vec<RateSeries>, Vec<(Swatch, String)>) {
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
        let points: Vec<(f64, f64, f64)> = points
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
    (series, entries)
}

impl Figure for Fig4<'_> {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let th = self.theme;
        let (series, mut entries) = eta_series(&self.points);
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
