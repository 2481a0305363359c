//! Opaque line segments as SVG text: plotters' polylines merged into `<path>`s after
//! drawing ([`merge_polylines`]), and the same `<path>`s written directly
//! ([`MergedPaths`]) for figures with ~10^5 segments (Fig. 1), spliced into the SVG where
//! a marker was drawn ([`SvgInserts`]). Both give the same bytes for the same segments;
//! the direct writer skips plotters' per-element attribute formatting and the merge's
//! re-parsing, which were ~90% of a large Fig. 1's SVG.

use super::*;
use std::sync::Mutex;

/// Consecutive opaque `<polyline>` elements of plotters' SVG with the same attributes
/// (colour, width) become one `<path>` with a subpath each: the same drawing (separate
/// subpaths are not joined, caps and joins have the same defaults, and opaque strokes
/// of one colour paint their overlaps alike), in a fraction of the bytes. Fig. 1 at
/// N = 25600 draws ~160k links.
pub(crate) fn merge_polylines(svg: &str) -> String {
    const OPEN: &str = "<polyline ";
    const POINTS: &str = " points=\"";
    const CLOSE: &str = "\"/>";
    let mut out = String::with_capacity(svg.len() / 2);
    // the attributes of the path being built, and its d
    let mut run: Option<(&str, String)> = None;
    let flush = |out: &mut String, run: &mut Option<(&str, String)>| {
        if let Some((attrs, d)) = run.take() {
            out.push_str("<path ");
            out.push_str(attrs);
            out.push_str(" d=\"");
            out.push_str(d.trim_end());
            out.push_str("\"/>\n");
        }
    };
    for line in svg.split_inclusive('\n') {
        let body = line.trim_end_matches('\n');
        let parsed = body
            .strip_prefix(OPEN)
            .and_then(|rest| rest.strip_suffix(CLOSE))
            .and_then(|rest| rest.split_once(POINTS))
            .filter(|(attrs, points)| {
                attrs.contains("opacity=\"1\"") && !points.contains('"') && !attrs.contains('<')
            });
        let Some((attrs, points)) = parsed else {
            flush(&mut out, &mut run);
            out.push_str(line);
            continue;
        };
        if run.as_ref().is_some_and(|(a, _)| *a != attrs) {
            flush(&mut out, &mut run);
        }
        let d = &mut run.get_or_insert_with(|| (attrs, String::new())).1;
        for (k, point) in points.split_whitespace().enumerate() {
            d.push(if k == 0 { 'M' } else { 'L' });
            d.push_str(point);
        }
        d.push(' ');
    }
    flush(&mut out, &mut run);
    out
}

/// Opaque two-point segments written as the `<path>` lines that drawing each segment as
/// a `PathElement` on a drawing area, then [`merge_polylines`], would give: consecutive
/// segments of one colour and width share a path.
pub(crate) struct MergedPaths {
    /// The lines so far; the last one, when `run` is set, still open after its `d="`.
    out: Vec<u8>,
    /// The colour and width of the open path.
    run: Option<(RGBColor, u32)>,
    /// The area's shift of its coordinates to the backend's.
    shift: (i32, i32),
    /// The area's pixels, x0..x1 and y0..y1, to which the area truncates every point.
    x: (i32, i32),
    y: (i32, i32),
}

impl MergedPaths {
    /// Segments in the coordinates of `area`, as its `draw` takes them.
    pub(crate) fn for_area<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>) -> Self {
        let (x, y) = area.get_pixel_range();
        MergedPaths {
            out: Vec::new(),
            run: None,
            shift: area.map_coordinate(&(0, 0)),
            x: (x.start, x.end),
            y: (y.start, y.end),
        }
    }

    /// A point as the area maps it to the backend (shifted, then truncated to the area).
    fn map(&self, p: (i32, i32)) -> (i32, i32) {
        let (x, y) = (
            p.0.saturating_add(self.shift.0),
            p.1.saturating_add(self.shift.1),
        );
        (x.min(self.x.1).max(self.x.0), y.min(self.y.1).max(self.y.0))
    }

    /// Append the segment `a`-`b` (the area's pixels) in `colour`, `width` px wide.
    pub(crate) fn push(&mut self, colour: RGBColor, width: u32, a: (i32, i32), b: (i32, i32)) {
        let (a, b) = (self.map(a), self.map(b));
        if self.run != Some((colour, width)) {
            self.close();
            // plotters' attributes of an opaque polyline (make_svg_color, make_svg_opacity)
            let RGBColor(r, g, b) = colour;
            self.out.extend_from_slice(
                format!(
                    "<path fill=\"none\" opacity=\"1\" stroke=\"#{r:02X}{g:02X}{b:02X}\" stroke-width=\"{width}\" d=\""
                )
                .as_bytes(),
            );
            self.run = Some((colour, width));
        }
        let out = &mut self.out;
        out.push(b'M');
        push_int(out, a.0);
        out.push(b',');
        push_int(out, a.1);
        out.push(b'L');
        push_int(out, b.0);
        out.push(b',');
        push_int(out, b.1);
        out.push(b' ');
    }

    /// Ends the open path (its subpaths' last space trimmed, as the merge trims it).
    fn close(&mut self) {
        if self.run.take().is_some() {
            if self.out.last() == Some(&b' ') {
                self.out.pop();
            }
            self.out.extend_from_slice(b"\"/>\n");
        }
    }

    /// The `<path>` lines, each ending in a newline.
    pub(crate) fn finish(mut self) -> String {
        self.close();
        // only ASCII was written
        String::from_utf8(self.out)
            .unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned())
    }
}

/// An integer in decimal, as its Display writes it.
fn push_int(out: &mut Vec<u8>, v: i32) {
    if v < 0 {
        out.push(b'-');
    }
    let mut digits = [0u8; 10];
    let mut n = v.unsigned_abs();
    let mut k = digits.len();
    loop {
        k -= 1;
        digits[k] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    out.extend_from_slice(&digits[k..]);
}

/// SVG text a figure writes itself, each piece spliced in where the figure drew its
/// marker (an element no figure draws otherwise: a half-transparent polyline in colour
/// #010203 whose stroke width is the piece's index), so it keeps its place among the
/// elements that plotters writes.
#[derive(Default)]
pub(crate) struct SvgInserts {
    texts: Mutex<Vec<String>>,
}

/// The start of a marker line, up to the insert's index.
const MARKER: &str = "<polyline fill=\"none\" opacity=\"0.5\" stroke=\"#010203\" stroke-width=\"";

impl SvgInserts {
    /// Keep `text` and draw its marker on `root` (an SVG backend).
    pub(crate) fn insert<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        text: String,
    ) -> DrawResult<DB> {
        let id = {
            let mut texts = self.texts.lock().unwrap_or_else(|e| e.into_inner());
            texts.push(text);
            texts.len() as u32 - 1
        };
        let marker = RGBColor(1, 2, 3).mix(0.5).stroke_width(id);
        root.draw(&PathElement::new(vec![(0, 0), (0, 0)], marker))
    }

    /// `svg` with each marker line replaced by its text; an error names a marker with
    /// no text or a text whose marker is missing.
    pub(crate) fn splice(&self, svg: &str) -> std::result::Result<String, String> {
        let texts = std::mem::take(&mut *self.texts.lock().unwrap_or_else(|e| e.into_inner()));
        let mut used = vec![false; texts.len()];
        let mut out =
            String::with_capacity(svg.len() + texts.iter().map(String::len).sum::<usize>());
        for line in svg.split_inclusive('\n') {
            let Some(rest) = line.strip_prefix(MARKER) else {
                out.push_str(line);
                continue;
            };
            let id: Option<usize> = rest.split('"').next().and_then(|s| s.parse().ok());
            match id.filter(|&i| i < texts.len() && !used[i]) {
                Some(i) => {
                    used[i] = true;
                    out.push_str(&texts[i]);
                }
                None => return Err(format!("an SVG insert marker with no text: {line:?}")),
            }
        }
        if let Some(i) = used.iter().position(|u| !u) {
            return Err(format!("SVG insert {i} was drawn without its marker"));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn opaque_polylines_of_one_style_become_one_path() {
        let svg = "<svg>\n\
<polyline fill=\"none\" opacity=\"1\" stroke=\"#AFAFAF\" stroke-width=\"1\" points=\"1,2 3,4 \"/>\n\
<polyline fill=\"none\" opacity=\"1\" stroke=\"#AFAFAF\" stroke-width=\"1\" points=\"5,6 7,8 9,10 \"/>\n\
<polyline fill=\"none\" opacity=\"1\" stroke=\"#AFAFAF\" stroke-width=\"2\" points=\"1,1 2,2 \"/>\n\
<polyline fill=\"none\" opacity=\"0.5\" stroke=\"#AFAFAF\" stroke-width=\"2\" points=\"3,3 4,4 \"/>\n\
<text x=\"1\">a</text>\n\
<polyline fill=\"none\" opacity=\"1\" stroke=\"#AFAFAF\" stroke-width=\"1\" points=\"0,0 1,1 \"/>\n\
</svg>\n";
        let merged = merge_polylines(svg);
        assert_eq!(
            merged,
            "<svg>\n\
<path fill=\"none\" opacity=\"1\" stroke=\"#AFAFAF\" stroke-width=\"1\" d=\"M1,2L3,4 M5,6L7,8L9,10\"/>\n\
<path fill=\"none\" opacity=\"1\" stroke=\"#AFAFAF\" stroke-width=\"2\" d=\"M1,1L2,2\"/>\n\
<polyline fill=\"none\" opacity=\"0.5\" stroke=\"#AFAFAF\" stroke-width=\"2\" points=\"3,3 4,4 \"/>\n\
<text x=\"1\">a</text>\n\
<path fill=\"none\" opacity=\"1\" stroke=\"#AFAFAF\" stroke-width=\"1\" d=\"M0,0L1,1\"/>\n\
</svg>\n"
        );
    }

    /// Random segments (colours and widths in runs and alone, coordinates of every sign
    /// and size) drawn by plotters' SVG backend and merged, against the direct writer
    /// spliced in at a marker between two other elements: the same bytes.
    /// A segment's colour, width and ends.
    type Segment = (RGBColor, u32, (i32, i32), (i32, i32));

    #[test]
    fn direct_paths_equal_plotters_polylines_merged() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let colours = [
            RGBColor(175, 175, 175),
            RGBColor(245, 190, 0),
            RGBColor(0, 0, 128),
        ];
        for case in 0..20 {
            let segments: Vec<Segment> = (0..rng.random_range(0..300))
                .map(|_| {
                    let mut c = || match rng.random_range(0..4) {
                        0 => rng.random_range(-5..5),
                        1 => rng.random_range(-100_000..100_000),
                        2 => [i32::MIN, i32::MAX, 0][rng.random_range(0..3)],
                        _ => rng.random_range(0..2400),
                    };
                    let (a, b) = ((c(), c()), (c(), c()));
                    let colour = colours[rng.random_range(0..colours.len())];
                    (colour, rng.random_range(1..4), a, b)
                })
                .collect();
            let draw = |direct: bool| {
                let mut text = String::new();
                let inserts = SvgInserts::default();
                {
                    let root = SVGBackend::with_string(&mut text, (100, 100)).into_drawing_area();
                    root.fill(&WHITE).unwrap();
                    root.draw(&Circle::new((5, 5), 3, BLACK.filled())).unwrap();
                    if direct {
                        let mut paths = MergedPaths::for_area(&root);
                        for &(c, w, a, b) in &segments {
                            paths.push(c, w, a, b);
                        }
                        inserts.insert(&root, paths.finish()).unwrap();
                    } else {
                        for &(c, w, a, b) in &segments {
                            root.draw(&PathElement::new(vec![a, b], c.stroke_width(w)))
                                .unwrap();
                        }
                    }
                    root.draw(&Rectangle::new([(1, 1), (9, 9)], BLACK)).unwrap();
                    root.present().unwrap();
                }
                inserts.splice(&merge_polylines(&text)).unwrap()
            };
            assert_eq!(draw(true), draw(false), "case {case}");
        }
    }

    #[test]
    fn a_marker_without_its_text_is_an_error() {
        let inserts = SvgInserts::default();
        let line = format!("{MARKER}0\" points=\"0,0 0,0 \"/>\n");
        assert!(inserts.splice(&line).unwrap_err().contains("no text"));
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, (10, 10)).into_drawing_area();
            inserts.insert(&root, "<path/>\n".into()).unwrap();
            root.present().unwrap();
        }
        assert!(text.contains(MARKER), "{text}");
        assert!(inserts
            .splice("<svg>\n</svg>\n")
            .unwrap_err()
            .contains("without its marker"));
    }
}
