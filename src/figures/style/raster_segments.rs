//! Many opaque two-point segments on a bitmap in one element, pixel for pixel as
//! plotters draws each as a `PathElement`: a 1-px segment as its line, a wider one as
//! the quadrilateral plotters' `polygonize` makes of it, filled by the same scan-line
//! sweep as plotters' `fill_polygon`, calling the backend's `draw_line` and
//! `draw_pixel` with the same arguments in the same order. What it leaves out is the
//! general code's bookkeeping (the vertex and edge vectors, a fresh vector of active
//! edges per scan line, clones), which was ~3/4 of a large Fig. 1's PNG links.

use super::*;
use plotters::element::{Drawable, PointCollection};
use plotters_backend::{BackendColor, BackendCoord, DrawingErrorKind};

/// Segments and their styles, drawn in order.
#[derive(Default)]
pub(crate) struct RasterSegments {
    /// Two points per segment.
    points: Vec<(i32, i32)>,
    styles: Vec<ShapeStyle>,
}

impl RasterSegments {
    /// Append the segment `a`-`b` (the drawing area's pixels) in `style`.
    pub(crate) fn push(&mut self, a: (i32, i32), b: (i32, i32), style: ShapeStyle) {
        self.points.extend([a, b]);
        self.styles.push(style);
    }
}

impl<'a> PointCollection<'a, (i32, i32)> for &'a RasterSegments {
    type Point = &'a (i32, i32);
    type IntoIter = &'a [(i32, i32)];
    fn point_iter(self) -> &'a [(i32, i32)] {
        &self.points
    }
}

impl<DB: DrawingBackend> Drawable<DB> for RasterSegments {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut points: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> std::result::Result<(), DrawingErrorKind<DB::ErrorType>> {
        for style in &self.styles {
            let (Some(a), Some(b)) = (points.next(), points.next()) else {
                break;
            };
            segment(backend, a, b, style)?;
        }
        Ok(())
    }
}

/// One segment, as the backend's default `draw_path` draws a two-point path.
fn segment<DB: DrawingBackend>(
    backend: &mut DB,
    a: BackendCoord,
    b: BackendCoord,
    style: &ShapeStyle,
) -> std::result::Result<(), DrawingErrorKind<DB::ErrorType>> {
    let colour = plotters_backend::BackendStyle::color(style);
    if colour.alpha == 0.0 {
        return Ok(());
    }
    let width = plotters_backend::BackendStyle::stroke_width(style);
    if width == 1 {
        return backend.draw_line(a, b, style);
    }
    match quadrilateral(a, b, width) {
        Some(quad) => fill_like_plotters(backend, &quad, &colour),
        None => Ok(()),
    }
}

/// The tangent and normal of the line `from` -> `to` (the normal turned left, or right
/// with `flip`), as plotters' polygonizer computes them.
fn direction(from: BackendCoord, to: BackendCoord, flip: bool) -> (f64, f64) {
    let v = (i64::from(to.0 - from.0), i64::from(to.1 - from.1));
    let l = ((v.0 * v.0 + v.1 * v.1) as f64).sqrt();
    let v = (v.0 as f64 / l, v.1 as f64 / l);
    if flip {
        (v.1, -v.0)
    } else {
        (-v.1, v.0)
    }
}

/// `p` moved by half the width along `n`, rounded to a pixel.
fn offset(p: BackendCoord, n: (f64, f64), width: u32) -> BackendCoord {
    (
        (f64::from(p.0) + n.0 * f64::from(width) / 2.0).round() as i32,
        (f64::from(p.1) + n.1 * f64::from(width) / 2.0).round() as i32,
    )
}

/// The polygon plotters makes of the two-point path `a`, `b` of `width` px: its
/// outline forward, then backward; none for a point.
fn quadrilateral(a: BackendCoord, b: BackendCoord, width: u32) -> Option<[BackendCoord; 4]> {
    if a == b {
        return None;
    }
    Some([
        offset(a, direction(a, b, false), width),
        offset(b, direction(b, a, true), width),
        offset(b, direction(b, a, false), width),
        offset(a, direction(a, b, true), width),
    ])
}

/// An edge of the sweep: `total` steps along the sweep axis, its other coordinate from
/// `begin` to `end`, `step` steps taken.
#[derive(Clone, Copy)]
struct Edge {
    step: u32,
    total: u32,
    begin: i32,
    end: i32,
}

impl Edge {
    /// The edge from `from` to `to` in (sweep, other) coordinates; none when it lies
    /// along one scan line.
    fn new(mut from: BackendCoord, mut to: BackendCoord) -> Option<Edge> {
        if from.0 == to.0 {
            return None;
        }
        if from.0 > to.0 {
            std::mem::swap(&mut from, &mut to);
        }
        Some(Edge {
            step: 0,
            total: (to.0 - from.0) as u32,
            begin: from.1,
            end: to.1,
        })
    }

    /// Steps left.
    fn left(&self) -> i32 {
        (self.total - self.step) as i32
    }

    /// The other coordinate at this step.
    fn at(&self) -> f64 {
        f64::from(self.begin)
            + (i64::from(self.end - self.begin) * i64::from(self.step)) as f64
                / f64::from(self.total)
    }
}

/// Plotters' scan-line fill of a polygon (its `rasterizer::fill_polygon`) for up to four
/// vertices, with the same calls to the backend.
fn fill_like_plotters<DB: DrawingBackend>(
    back: &mut DB,
    vertices: &[BackendCoord; 4],
    colour: &BackendColor,
) -> std::result::Result<(), DrawingErrorKind<DB::ErrorType>> {
    let (mut x_span, mut y_span) = (
        (vertices[0].0, vertices[0].0),
        (vertices[0].1, vertices[0].1),
    );
    for &(x, y) in &vertices[1..] {
        x_span = (x_span.0.min(x), x_span.1.max(x));
        y_span = (y_span.0.min(y), y_span.1.max(y));
    }
    if x_span.0 == x_span.1 || y_span.0 == y_span.1 {
        return back.draw_line((x_span.0, y_span.0), (x_span.1, y_span.1), colour);
    }
    let horizontal = x_span.1 - x_span.0 > y_span.1 - y_span.0;
    // (sweep, other) coordinates
    let swept = |p: BackendCoord| if horizontal { p } else { (p.1, p.0) };
    let mut edges = [
        (vertices[0], vertices[1]),
        (vertices[1], vertices[2]),
        (vertices[2], vertices[3]),
        (vertices[3], vertices[0]),
    ]
    .map(|(a, b)| (swept(a), swept(b)));
    // stable, by the edge's first scan line
    let key = |e: &(BackendCoord, BackendCoord)| e.0 .0.min(e.1 .0);
    for i in 1..edges.len() {
        let mut j = i;
        while j > 0 && key(&edges[j - 1]) > key(&edges[j]) {
            edges.swap(j - 1, j);
            j -= 1;
        }
    }
    for e in &mut edges {
        if e.0 .0 > e.1 .0 {
            std::mem::swap(&mut e.0, &mut e.1);
        }
    }
    let (low, high) = if horizontal { x_span } else { y_span };
    let mut next = 0;
    let mut active: [Edge; 4] = [Edge {
        step: 0,
        total: 1,
        begin: 0,
        end: 0,
    }; 4];
    let mut n_active = 0;
    for line in low..=high {
        let mut kept = 0;
        for k in 0..n_active {
            let mut e = active[k];
            if e.left() > 0 {
                e.step += 1;
                active[kept] = e;
                kept += 1;
            }
        }
        n_active = kept;
        while next < edges.len() && edges[next].0 .0 <= line {
            if let Some(e) = Edge::new(edges[next].0, edges[next].1) {
                active[n_active] = e;
                n_active += 1;
            }
            next += 1;
        }
        // stable, by the other coordinate
        for i in 1..n_active {
            let mut j = i;
            while j > 0 && active[j - 1].at() > active[j].at() {
                active.swap(j - 1, j);
                j -= 1;
            }
        }
        let mut first: Option<Edge> = None;
        let mut second: Option<Edge> = None;
        for &edge in &active[..n_active] {
            if first.is_none() {
                first = Some(edge);
            } else if second.is_none() {
                second = Some(edge);
            }
            let (Some(a), Some(b)) = (first, second) else {
                continue;
            };
            if a.left() == 0 && b.left() != 0 {
                first = Some(b);
                second = None;
                continue;
            }
            if a.left() != 0 && b.left() == 0 {
                second = None;
                continue;
            }
            let (from, to) = (a.at(), b.at());
            if a.left() == 0 && b.left() == 0 && to - from > 1.0 {
                first = None;
                second = None;
                continue;
            }
            if horizontal {
                back.draw_line(
                    (line, from.ceil() as i32),
                    (line, to.floor() as i32),
                    colour,
                )?;
                back.draw_pixel((line, from.floor() as i32), colour.mix(from.ceil() - from))?;
                back.draw_pixel((line, to.ceil() as i32), colour.mix(to - to.floor()))?;
            } else {
                back.draw_line(
                    (from.ceil() as i32, line),
                    (to.floor() as i32, line),
                    colour,
                )?;
                back.draw_pixel((from.floor() as i32, line), colour.mix(from.ceil() - from))?;
                back.draw_pixel((to.ceil() as i32, line), colour.mix(to.floor() - to))?;
            }
            first = None;
            second = None;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Random segments of widths 1-16 (short and long, steep and flat, some off the
    /// bitmap, some points) drawn as PathElements and as one RasterSegments: the same
    /// pixels.
    #[test]
    fn segments_are_drawn_pixel_for_pixel_as_plotters_paths() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let (w, h) = (160u32, 120u32);
        for case in 0..40 {
            let mut segments = Vec::new();
            for _ in 0..rng.random_range(1..200) {
                let a = (rng.random_range(-20..180), rng.random_range(-20..140));
                let b = match rng.random_range(0..4) {
                    0 => a,
                    1 => (a.0 + rng.random_range(-3..4), a.1 + rng.random_range(-3..4)),
                    _ => (rng.random_range(-20..180), rng.random_range(-20..140)),
                };
                let colour = RGBColor(rng.random(), rng.random(), rng.random());
                let width = if rng.random_bool(0.3) {
                    1
                } else {
                    rng.random_range(2..17)
                };
                segments.push((a, b, colour.stroke_width(width)));
            }
            let draw = |bulk: bool| {
                let mut buf = vec![0u8; (w * h * 3) as usize];
                {
                    let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
                    root.fill(&WHITE).unwrap();
                    if bulk {
                        let mut all = RasterSegments::default();
                        for &(a, b, s) in &segments {
                            all.push(a, b, s);
                        }
                        root.draw(&all).unwrap();
                    } else {
                        for &(a, b, s) in &segments {
                            root.draw(&PathElement::new(vec![a, b], s)).unwrap();
                        }
                    }
                    root.present().unwrap();
                }
                buf
            };
            assert!(draw(true) == draw(false), "case {case}: the pixels differ");
        }
    }
}
