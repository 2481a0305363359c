//! Fig. 1: one frame's force network at f_t below, at and above f_c.
//!
//! Each contact is a link of width proportional to its force; links with
//! f < f_t are gray, links of the largest cluster yellow, links of the other
//! clusters coloured by cluster label (one stable colour per label, so a
//! cluster keeps its colour across panels while it survives). The cell is drawn
//! as the (sheared) parallelogram it is; a link that leaves the cell is clipped
//! at the boundary and its periodic copy drawn entering from the opposite side,
//! which is the Lees-Edwards image for a tilted cell. Particles are faint
//! circles of their radius, also drawn periodically, when they are at least 3 px
//! in radius (up to N of about 10^4 at the figure's width).

use super::style::{
    self, DrawResult, Figure, MergedPaths, RasterSegments, SvgInserts, Swatch, Theme,
};
use super::Outcome;
use crate::error::Result;
use crate::frame::thresholds::ThresholdUnit;
use crate::reduce::critical::Snapshot;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

/// Colour of links below the threshold.
const DILUTED: RGBColor = RGBColor(175, 175, 175);
/// Colour of the largest cluster.
const LARGEST: RGBColor = RGBColor(245, 190, 0);
/// Faint particle outlines.
const PARTICLE: RGBColor = RGBColor(215, 215, 215);
/// Smallest particle radius, in pixels of the PNG, at which outlines are drawn.
const MIN_RING_PX: f64 = 3.0;
/// Cells wider than this (in d0; N of about 10^4 and more) get a second row of
/// panels: a window of [`ZOOM_SIDE`] at the cell's centre, where links keep widths that
/// can be read as forces (at N = 65536 a whole-cell link is 1-2 px wide).
const ZOOM_ABOVE: f64 = 90.0;
/// Side of the zoomed window, in d0 (about 40 particle diameters).
const ZOOM_SIDE: f64 = 40.0;
/// Colours of the other clusters: tab10 without its gray and olive (too close to
/// the diluted links and the yellow largest cluster), plus navy and teal.
const CLUSTER_COLOURS: [RGBColor; 10] = [
    style::TAB10[0],
    style::TAB10[3],
    style::TAB10[2],
    style::TAB10[4],
    style::TAB10[9],
    style::TAB10[6],
    style::TAB10[5],
    style::TAB10[1],
    RGBColor(0, 0, 128),
    RGBColor(0, 128, 128),
];

/// The stable colour of a cluster label (a hash, so neighbouring labels differ).
pub fn cluster_colour(label: u32) -> RGBColor {
    let mut z = (label as u64).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    CLUSTER_COLOURS[(z % CLUSTER_COLOURS.len() as u64) as usize]
}

/// Which links to draw in one panel, in drawing order (gray first, largest last).
struct Link {
    /// Its pieces inside the cell: `LinkPieces::of(piece_index)`.
    piece_index: u32,
    colour: RGBColor,
    /// The contact force (its width follows from the panel's scale).
    force: f64,
}

/// Every drawable bond's pieces inside the cell (the same in every panel), flat.
#[derive(Default)]
struct LinkPieces {
    /// Bond `b`'s pieces are `pieces[start[b]..start[b + 1]]`, for the drawable bonds
    /// in order; `bond[b]` is its index among the snapshot's bonds.
    start: Vec<u32>,
    bond: Vec<u32>,
    pieces: Vec<([f64; 2], [f64; 2])>,
}

impl LinkPieces {
    fn of(&self, b: u32) -> &[([f64; 2], [f64; 2])] {
        let b = b as usize;
        &self.pieces[self.start[b] as usize..self.start[b + 1] as usize]
    }
}

/// `f`'s place in `f64::total_cmp`'s order as an unsigned integer.
fn total_order_key(f: f64) -> u64 {
    let bits = f.to_bits();
    if bits >> 63 == 1 {
        !bits
    } else {
        bits | 1 << 63
    }
}

struct Fig1<'a> {
    snap: &'a Snapshot,
    theme: Theme,
    size: (u32, u32),
    /// The zoomed window `[x0, y0, x1, y1]` (d0) of the second row, for large cells.
    window: Option<[f64; 4]>,
    /// Each panel's links, made once and drawn in the whole cell and the zoomed
    /// window, into the PNG and the SVG.
    links: [std::sync::OnceLock<Vec<Link>>; 3],
    /// The links' pieces, clipped to the cell once for all panels.
    pieces: std::sync::OnceLock<LinkPieces>,
    /// The SVG's links, written as text by [`Fig1::draw_links`].
    svg_links: SvgInserts,
}

/// What one panel shows: the whole cell, or a window of it.
#[derive(Clone, Copy)]
enum View {
    Whole,
    Window([f64; 4]),
}

/// Pixel mapping of one panel: data (d0) to backend pixels with equal aspect.
#[derive(Clone, Copy)]
struct Mapping {
    scale: f64,
    origin: (f64, f64),
    data_min: (f64, f64),
    data_max_y: f64,
}

impl Mapping {
    fn px(&self, p: [f64; 2]) -> (i32, i32) {
        let (x, y) = self.px_exact(p);
        (x.round() as i32, y.round() as i32)
    }

    /// The pixel position before rounding (for anti-aliased lines).
    fn px_exact(&self, p: [f64; 2]) -> (f64, f64) {
        (
            self.origin.0 + (p[0] - self.data_min.0) * self.scale,
            self.origin.1 + (self.data_max_y - p[1]) * self.scale,
        )
    }
}

impl Fig1<'_> {
    fn corners(&self) -> [[f64; 2]; 4] {
        let c = &self.snap.cell;
        [
            c.absolute([0.0, 0.0]),
            c.absolute([1.0, 0.0]),
            c.absolute([1.0, 1.0]),
            c.absolute([0.0, 1.0]),
        ]
    }

    fn links(&self, k: usize) -> &[Link] {
        self.links[k].get_or_init(|| self.make_links(k))
    }

    fn pieces(&self) -> &LinkPieces {
        self.pieces.get_or_init(|| {
            let s = self.snap;
            let mut out = LinkPieces::default();
            for (index, b) in s.bonds.iter().enumerate() {
                let (i, j) = (b.i as usize, b.j as usize);
                let (Some(ri), Some(rj)) = (s.positions.get(i), s.positions.get(j)) else {
                    continue;
                };
                let tr = s.cell.translation(b.image);
                let vector = [rj[0] - ri[0] + tr[0], rj[1] - ri[1] + tr[1]];
                out.start.push(out.pieces.len() as u32);
                out.bond.push(index as u32);
                s.cell.segment_pieces_into(*ri, vector, &mut out.pieces);
            }
            out.start.push(out.pieces.len() as u32);
            out
        })
    }

    fn make_links(&self, k: usize) -> Vec<Link> {
        let s = self.snap;
        let t = s.kept_from[k];
        let pieces = self.pieces();
        // Layers bottom to top; inside a layer by colour, then force (so the SVG can
        // merge runs of links of one colour and width into one path), then bond order.
        // Links of one colour overlap only in that colour, so their order does not
        // show; links of two clusters share no particle.
        let mut keyed: Vec<(u32, u64, u32, RGBColor)> = pieces
            .bond
            .iter()
            .enumerate()
            .map(|(link, &index)| {
                let b = &s.bonds[index as usize];
                let (colour, layer) = if b.force < t {
                    (DILUTED, 0)
                } else {
                    let label = s.roots[k][b.i as usize];
                    if label == s.largest_root[k] {
                        (LARGEST, 2)
                    } else {
                        (cluster_colour(label), 1)
                    }
                };
                let RGBColor(r, g, bl) = colour;
                let head = (layer as u32) << 24 | (r as u32) << 16 | (g as u32) << 8 | bl as u32;
                (head, total_order_key(b.force), link as u32, colour)
            })
            .collect();
        keyed.sort_unstable_by_key(|&(head, force, link, _)| (head, force, link));
        keyed
            .into_iter()
            .map(|(_, _, link, colour)| Link {
                piece_index: link,
                colour,
                force: s.bonds[pieces.bond[link as usize] as usize].force,
            })
            .collect()
    }

    fn panel<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        k: usize,
        bx: (i32, i32, i32, i32),
        f_ref: f64,
        view: View,
    ) -> DrawResult<DB> {
        let s = self.snap;
        let corners = self.corners();
        let range = match view {
            View::Whole => {
                let pad = 1.0;
                let xs = corners.iter().map(|c| c[0]);
                let ys = corners.iter().map(|c| c[1]);
                let (x_lo, x_hi) = style::finite_range(xs).unwrap_or((0.0, 1.0));
                let (y_lo, y_hi) = style::finite_range(ys).unwrap_or((0.0, 1.0));
                PanelRange {
                    x: (x_lo - pad, x_hi + pad),
                    y: (y_lo - pad, y_hi + pad),
                }
            }
            View::Window(w) => PanelRange {
                x: (w[0], w[2]),
                y: (w[1], w[3]),
            },
        };
        let ((x_lo, x_hi), (y_lo, y_hi)) = (range.x, range.y);
        let (bw, bh) = ((bx.2 - bx.0) as f64, (bx.3 - bx.1) as f64);
        let scale = (bw / (x_hi - x_lo)).min(bh / (y_hi - y_lo));
        let used = ((x_hi - x_lo) * scale, (y_hi - y_lo) * scale);
        let mapping = Mapping {
            scale,
            origin: (
                bx.0 as f64 + (bw - used.0) / 2.0,
                bx.1 as f64 + (bh - used.1) / 2.0,
            ),
            data_min: (x_lo, y_lo),
            data_max_y: y_hi,
        };
        let r_max = s.radii.iter().cloned().fold(0.5, f64::max);
        self.draw_particles(root, &mapping, &range, r_max)?;
        self.draw_links(root, k, &mapping, &range, f_ref, view)?;
        if let View::Window(w) = view {
            return self.window_frame(root, bx, &mapping, w, r_max);
        }
        let px = self.mask_outside_cell(root, bx, &mapping, r_max)?;
        self.panel_title(root, k, bx, &px)
    }
}

/// What a panel of Fig. 1 shows, in d0: x from .0 to .1, y likewise.
struct PanelRange {
    x: (f64, f64),
    y: (f64, f64),
}

impl PanelRange {
    /// Whether a point can show in the panel, `margin` d0 outside it allowed.
    fn near(&self, p: [f64; 2], margin: f64) -> bool {
        p[0] >= self.x.0 - margin
            && p[0] <= self.x.1 + margin
            && p[1] >= self.y.0 - margin
            && p[1] <= self.y.1 + margin
    }
}

impl Fig1<'_> {
    /// Particles, with the periodic copies of those that straddle an edge; only when
    /// a small disk's outline is visible as a ring at this resolution (radius of at
    /// least MIN_RING_PX pixels). Below that the faint rings merge into a gray
    /// texture under the links, and at N = 25600 they were most of the figure's
    /// cost (plus 77k SVG elements).
    fn draw_particles<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        mapping: &Mapping,
        range: &PanelRange,
        r_max: f64,
    ) -> DrawResult<DB> {
        let s = self.snap;
        let scale = mapping.scale;
        let (lx, ly) = (s.cell.lx, s.cell.ly);
        let r_min = s.radii.iter().cloned().fold(r_max, f64::min);
        if r_min * scale >= MIN_RING_PX {
            let delta = [r_max * 1.5 / lx, r_max * 1.5 / ly];
            let circle_style = PARTICLE.stroke_width(1);
            for (p, &r) in s.positions.iter().zip(&s.radii) {
                for c in s.cell.images_near(*p, delta) {
                    if !range.near(c, 2.0 * r_max) {
                        continue;
                    }
                    let rad = (r * scale).round().max(1.0) as i32;
                    root.draw(&Circle::new(mapping.px(c), rad, circle_style))?;
                }
            }
        }
        Ok(())
    }

    /// Links of panel `k`, each clipped to the cell with its periodic copies, their
    /// width by force relative to `f_ref`.
    fn draw_links<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        k: usize,
        mapping: &Mapping,
        range: &PanelRange,
        f_ref: f64,
        view: View,
    ) -> DrawResult<DB> {
        let w_max = (0.42 * mapping.scale).clamp(2.0, 16.0);
        // Drawn in bulk, with what plotters would draw link by link: in the PNG the same
        // pixels, in the SVG the same merged paths (written directly, at a marker).
        let mut svg = (!style::is_raster::<DB>()).then(|| MergedPaths::for_area(root));
        let mut png = RasterSegments::default();
        let pieces = self.pieces();
        for link in self.links(k) {
            let width = (w_max * link.force / f_ref).clamp(1.0, w_max).round() as u32;
            for (a, b) in pieces.of(link.piece_index) {
                if let View::Window(_) = view {
                    // A piece (at most a contact, r_i + r_j <= 1.4 d0, long) that shows
                    // in the window has both ends within 1.45 d0 of it; skipping the
                    // others keeps what spills past the window inside the panel gap.
                    if !range.near(*a, 1.45) || !range.near(*b, 1.45) {
                        continue;
                    }
                }
                let (a, b) = (mapping.px(*a), mapping.px(*b));
                match &mut svg {
                    Some(paths) => paths.push(link.colour, width, a, b),
                    None => png.push(a, b, link.colour.stroke_width(width)),
                }
            }
        }
        match svg {
            Some(paths) => self.svg_links.insert(root, paths.finish()),
            None => root.draw(&png),
        }
    }

    /// Masks what lies outside the parallelogram (particle copies, line caps), draws
    /// the cell's edges and where the zoomed panel looks; returns the cell's corners in
    /// pixels.
    fn mask_outside_cell<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        bx: (i32, i32, i32, i32),
        mapping: &Mapping,
        r_max: f64,
    ) -> std::result::Result<Vec<(i32, i32)>, DrawingAreaErrorKind<DB::ErrorType>> {
        let corners = self.corners();
        let scale = mapping.scale;
        let px: Vec<(i32, i32)> = corners.iter().map(|c| mapping.px(*c)).collect();
        // Beyond the panel box by as far as a periodic particle copy can reach
        // (its centre up to 1.5 r_max outside the cell, plus its radius).
        let reach = (2.5 * r_max * scale) as i32 + 4;
        let (l, t, r, b) = (bx.0 - reach, bx.1 - reach, bx.2 + reach, bx.3 + reach);
        let white = WHITE.filled();
        // px: 0 lower-left, 1 lower-right, 2 upper-right, 3 upper-left (y grows down).
        root.draw(&Polygon::new(
            vec![(l, b), (px[0].0, b), px[0], px[3], (px[3].0, t), (l, t)],
            white,
        ))?;
        root.draw(&Polygon::new(
            vec![(px[1].0, b), (r, b), (r, t), (px[2].0, t), px[2], px[1]],
            white,
        ))?;
        root.draw(&Rectangle::new([(l, px[0].1), (r, b)], white))?;
        root.draw(&Rectangle::new([(l, t), (r, px[3].1)], white))?;
        // The cell's edges anti-aliased: its tilted sides are nearly vertical, and a
        // plain bitmap line shows them as 1-px jogs. 3 px wide, so they also cover
        // the mask's own stepped boundary.
        for k in 0..4 {
            let (a, b) = (corners[k], corners[(k + 1) % 4]);
            style::smooth_line(root, mapping.px_exact(a), mapping.px_exact(b), 3.0, &BLACK)?;
        }
        // Where the zoomed panel below looks.
        if let Some(w) = self.window {
            root.draw(&Rectangle::new(
                [mapping.px([w[0], w[3]]), mapping.px([w[2], w[1]])],
                BLACK.stroke_width(2),
            ))?;
        }
        Ok(px)
    }

    /// The panel's letter and its threshold, above the cell.
    fn panel_title<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        k: usize,
        bx: (i32, i32, i32, i32),
        px: &[(i32, i32)],
    ) -> DrawResult<DB> {
        let s = self.snap;
        let letter = ["A", "B", "C"][k];
        let fc = s.thresholds[1];
        let rel = ["<", "=", ">"][k];
        let (t, c) = match s.unit {
            ThresholdUnit::Rank => ("q", "q_{c}"),
            _ => ("f_{t}", "f_{c}"),
        };
        let title = if k == 1 {
            format!("{t} = {c} = {}", style::fmt_sig(fc, 4))
        } else {
            format!("{t} = {} {rel} {c}", style::fmt_sig(s.thresholds[k], 4))
        };
        let top = px.iter().map(|p| p.1).min().unwrap_or(bx.1);
        let cx = (bx.0 + bx.2) / 2;
        let ty = top - (0.9 * self.theme.text) as i32;
        root.draw(&Text::new(
            letter,
            (bx.0, ty),
            style::font(self.theme.text * 1.1).pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
        style::rich(root, &title, (cx, ty), self.theme.text, false, &BLACK)
    }
}

impl Fig1<'_> {
    /// Mask around a zoomed window and frame it.
    fn window_frame<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        bx: (i32, i32, i32, i32),
        mapping: &Mapping,
        w: [f64; 4],
        r_max: f64,
    ) -> DrawResult<DB> {
        let (x0, y1) = mapping.px([w[0], w[1]]);
        let (x1, y0) = mapping.px([w[2], w[3]]);
        // Up to the neighbouring panels (one gap away), never over them.
        let gap = self.theme.text as i32;
        let reach = ((2.5 * r_max * mapping.scale) as i32 + 4).min(gap - 1);
        let (l, t, r, b) = (bx.0 - reach, bx.1 - reach, bx.2 + reach, bx.3 + reach);
        let white = WHITE.filled();
        root.draw(&Rectangle::new([(l, t), (x0, b)], white))?;
        root.draw(&Rectangle::new([(x1, t), (r, b)], white))?;
        root.draw(&Rectangle::new([(l, t), (r, y0)], white))?;
        root.draw(&Rectangle::new([(l, y1), (r, b)], white))?;
        root.draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(2)))?;
        Ok(())
    }
}

impl Figure for Fig1<'_> {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn svg_inserts(&self) -> Option<&SvgInserts> {
        Some(&self.svg_links)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let (w, h) = self.size;
        let th = self.theme;
        let f_ref = self.force_scale();
        let top = (2.2 * th.text) as i32;
        let bottom = (3.6 * th.text) as i32;
        let gap = (1.0 * th.text) as i32;
        let panel_w = (w as i32 - 4 * gap) / 3;
        // With a zoomed row, it takes a square panel_w x panel_w above the legend.
        let zoom_h = self.window.map_or(0, |_| panel_w + gap);
        for k in 0..3 {
            let x0 = gap + k as i32 * (panel_w + gap);
            let whole_bottom = h as i32 - bottom - zoom_h;
            self.panel(
                root,
                k,
                (x0, top, x0 + panel_w, whole_bottom),
                f_ref,
                View::Whole,
            )?;
            if let Some(win) = self.window {
                let bx = (
                    x0,
                    whole_bottom + gap,
                    x0 + panel_w,
                    whole_bottom + gap + panel_w,
                );
                self.panel(root, k, bx, f_ref, View::Window(win))?;
            }
        }
        let entries = self.legend_entries();
        let y_legend = h as i32 - (2.5 * th.text) as i32;
        style::legend_strip(root, &entries, (0, w as i32), y_legend, &th)?;
        let caption = self.caption();
        style::rich(
            root,
            &caption,
            (w as i32 / 2, h as i32 - (1.0 * th.text) as i32),
            th.small,
            false,
            &BLACK,
        )
    }
}

impl Fig1<'_> {
    /// A robust force scale for the link widths: the 99th percentile of the positive
    /// forces, so one outlier does not make every other link hairline-thin.
    fn force_scale(&self) -> f64 {
        let s = self.snap;
        let mut forces: Vec<f64> = s
            .bonds
            .iter()
            .map(|b| b.force)
            .filter(|f| *f > 0.0)
            .collect();
        forces.sort_by(|a, b| a.total_cmp(b));
        forces
            .get(((forces.len() as f64 * 0.99) as usize).min(forces.len().saturating_sub(1)))
            .copied()
            .unwrap_or(1.0)
    }

    /// The largest cluster, the other kept clusters and the diluted links.
    fn legend_entries(&self) -> Vec<(Swatch, String)> {
        let s = self.snap;
        let rank = s.unit == ThresholdUnit::Rank;
        vec![
            (Swatch::Lines(vec![LARGEST]), "largest cluster".to_string()),
            (
                Swatch::Lines(vec![
                    CLUSTER_COLOURS[0],
                    CLUSTER_COLOURS[1],
                    CLUSTER_COLOURS[2],
                ]),
                if rank {
                    "other clusters (kept)".to_string()
                } else {
                    "other clusters (f \u{2265} f_{t})".to_string()
                },
            ),
            (
                Swatch::Lines(vec![DILUTED]),
                if rank {
                    "diluted, the weakest 1 \u{2212} q".to_string()
                } else {
                    "diluted, f < f_{t}".to_string()
                },
            ),
        ]
    }

    /// N, rate, timestep, the link width and force unit, and what the zoomed row shows.
    fn caption(&self) -> String {
        let s = self.snap;
        let rate = s
            .key
            .rate
            .map(|r| {
                format!(
                    ", shear rate {} \u{03C4}_{{0}}^{{\u{2212}1}}",
                    style::fmt_power(r)
                )
            })
            .unwrap_or_default();
        let zoom = self
            .window
            .map(|w| {
                format!(
                    "; below, the {:.0} d_{{0}} square framed above",
                    w[2] - w[0]
                )
            })
            .unwrap_or_default();
        format!(
            "N = {}{rate}, timestep {}; link width \u{221D} force, forces in K_{{n}}d_{{0}}{zoom}",
            s.key.n_particles, s.timestep
        )
    }
}

/// Draw Fig. 1 from a snapshot into `dir` (`fig1_snapshots.png`/`.svg`).
pub fn fig1_snapshots(snap: &Snapshot, dir: &Path) -> Result<Outcome> {
    if snap.positions.is_empty() || snap.roots.iter().any(|r| r.len() != snap.positions.len()) {
        return Ok(Outcome::Skipped(
            "the /snapshot has no particles or its cluster labels do not match them".into(),
        ));
    }
    // Height from the cell's aspect, so the three panels fill the figure.
    let width = 2400u32;
    let theme = Theme::for_width(width);
    let c = &snap.cell;
    let aspect = (c.lx + c.xy.abs() + 2.0) / (c.ly + 2.0);
    let panel_w = (width as f64 - 4.0 * theme.text) / 3.0;
    let window = (c.lx > ZOOM_ABOVE && c.ly > ZOOM_ABOVE).then(|| {
        let m = c.absolute([0.5, 0.5]);
        let h = ZOOM_SIDE / 2.0;
        [m[0] - h, m[1] - h, m[0] + h, m[1] + h]
    });
    let zoom_h = window.map_or(0.0, |_| panel_w + theme.text);
    let height = (2.2 + 3.6) * theme.text + panel_w / aspect.max(0.2);
    let size = (width, (height.clamp(600.0, 2400.0) + zoom_h) as u32);
    let fig = Fig1 {
        snap,
        theme,
        size,
        window,
        links: Default::default(),
        pieces: Default::default(),
        svg_links: SvgInserts::default(),
    };
    // The panels' links at once (the PNG and the SVG both wait for them).
    rayon::scope(|scope| {
        for k in 0..fig.links.len() {
            let fig = &fig;
            scope.spawn(move |_| {
                fig.links(k);
            });
        }
    });
    let (png, svg) = style::render(&fig, dir, "fig1_snapshots")?;
    Ok(Outcome::Drawn {
        png,
        svg,
        note: format!(
            "N = {}, {} = {:.4} / {:.4} / {:.4}",
            snap.key.n_particles,
            if snap.unit == ThresholdUnit::Rank {
                "q"
            } else {
                "f_t"
            },
            snap.thresholds[0],
            snap.thresholds[1],
            snap.thresholds[2]
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::total_order_key;
    use rand::{Rng, SeedableRng};

    /// The integer key orders floats as `f64::total_cmp` does: signed zeros, both
    /// infinities, NaNs of either sign, subnormals and random values.
    #[test]
    fn total_order_key_orders_as_total_cmp() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(2);
        let mut xs = vec![
            0.0,
            -0.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            f64::MIN_POSITIVE / 4.0,
            -f64::MIN_POSITIVE / 4.0,
            f64::MAX,
            f64::MIN,
            1.0,
            1.0f64.next_up(),
        ];
        xs.extend(
            (0..2000)
                .map(|_| rng.random_range(-1.0..1.0) * 10f64.powi(rng.random_range(-300..300))),
        );
        for &a in &xs {
            for &b in xs.iter().take(200) {
                assert_eq!(
                    total_order_key(a).cmp(&total_order_key(b)),
                    a.total_cmp(&b),
                    "{a:e} against {b:e}"
                );
            }
        }
    }
}
