//! The `Figure` trait and the one place that turns a drawing into PNG and SVG
//! files (with the SVG's polylines merged).

use super::*;

/// Whether `DB` draws pixels (the PNG) rather than vector shapes (the SVG).
pub(crate) fn is_raster<DB: DrawingBackend>() -> bool {
    std::any::type_name::<DB>().contains("BitMapBackend")
}

/// A figure that can draw itself on any plotters backend (from two threads at once:
/// [`render`] draws the PNG and the SVG together).
pub(crate) trait Figure: Sync {
    /// Size in pixels (width, height).
    fn size(&self) -> (u32, u32);
    /// Draw on a white root area.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

/// Render `figure` to `dir/name.png` and `dir/name.svg`, each written under a
/// temporary name and renamed into place only when complete. The two are drawn at
/// once on the thread pool (the PNG's rasterising and the SVG's text are each about
/// half of a large Fig. 1); each backend's output is the same as drawn alone.
pub(crate) fn render(figure: &impl Figure, dir: &Path, name: &str) -> Result<(PathBuf, PathBuf)> {
    ensure_font()?;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let (png, svg) = rayon::join(
        || render_png(figure, dir, name),
        || render_svg(figure, dir, name),
    );
    let (png, svg) = (png?, svg?);
    Ok((png, svg))
}

fn render_png(figure: &impl Figure, dir: &Path, name: &str) -> Result<PathBuf> {
    let png = dir.join(format!("{name}.png"));
    // The bitmap encoder picks the format from the extension, so keep `.png` last.
    let tmp = dir.join(format!(".{name}.partial-{}.png", std::process::id()));
    let drawn = (|| {
        let root = BitMapBackend::new(&tmp, figure.size()).into_drawing_area();
        root.fill(&WHITE)?;
        figure.draw(&root)?;
        root.present()
    })();
    if let Err(e) = drawn {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::input(
            &png,
            format!("drawing the figure failed: {e}"),
        ));
    }
    std::fs::rename(&tmp, &png).map_err(|e| Error::io(&png, e))?;
    Ok(png)
}

fn render_svg(figure: &impl Figure, dir: &Path, name: &str) -> Result<PathBuf> {
    let svg = dir.join(format!("{name}.svg"));
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, figure.size()).into_drawing_area();
        let drawn = root
            .fill(&WHITE)
            .and_then(|_| figure.draw(&root))
            .and_then(|_| root.present());
        if let Err(e) = drawn {
            return Err(Error::input(
                &svg,
                format!("drawing the figure failed: {e}"),
            ));
        }
    }
    let text = merge_polylines(&text);
    crate::output::write_atomic(&svg, text.as_bytes())?;
    Ok(svg)
}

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

#[cfg(test)]
mod tests {
    use super::merge_polylines;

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
}
