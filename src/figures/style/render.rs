//! The `Figure` trait and the one place that turns a drawing into PNG and SVG
//! files (with the SVG's polylines merged and the figure's own SVG text spliced in).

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
    /// The SVG text the figure wrote itself while drawing the SVG, spliced in at its
    /// markers (none by default).
    fn svg_inserts(&self) -> Option<&SvgInserts> {
        None
    }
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
    let mut text = merge_polylines(&text);
    if let Some(inserts) = figure.svg_inserts() {
        text = inserts
            .splice(&text)
            .map_err(|e| Error::input(&svg, format!("drawing the figure failed: {e}")))?;
    }
    crate::output::write_atomic(&svg, text.as_bytes())?;
    Ok(svg)
}
