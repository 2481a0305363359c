//! Data series: dashed, smooth and error-barred lines.

use super::*;

/// A dashed straight line between two backend pixels.
pub(crate) fn dashed<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    from: (i32, i32),
    to: (i32, i32),
    colour: &RGBColor,
    width: u32,
) -> DrawResult<DB> {
    let (dx, dy) = ((to.0 - from.0) as f64, (to.1 - from.1) as f64);
    let len = (dx * dx + dy * dy).sqrt();
    if len < 1.0 {
        return Ok(());
    }
    let (dash, space) = (6.0 * width as f64, 4.0 * width as f64);
    let mut s = 0.0;
    while s < len {
        let e = (s + dash).min(len);
        let p = |t: f64| {
            (
                (from.0 as f64 + dx * t / len) as i32,
                (from.1 as f64 + dy * t / len) as i32,
            )
        };
        area.draw(&PathElement::new(
            vec![p(s), p(e)],
            colour.stroke_width(width),
        ))?;
        s = e + space;
    }
    Ok(())
}

/// A dashed polyline through backend pixels; the dash pattern runs on across the
/// vertices, so a curve drawn as many short segments stays dashed.
pub(crate) fn dashed_path<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    points: &[(i32, i32)],
    colour: &RGBColor,
    width: u32,
) -> DrawResult<DB> {
    let (dash, space) = (6.0 * width as f64, 4.0 * width as f64);
    let period = dash + space;
    // Arc length at each vertex.
    let mut at = vec![0.0];
    for w in points.windows(2) {
        let d = (((w[1].0 - w[0].0) as f64).powi(2) + ((w[1].1 - w[0].1) as f64).powi(2)).sqrt();
        at.push(at[at.len() - 1] + d);
    }
    let total = at.last().copied().unwrap_or(0.0);
    let point_at = |t: f64| -> (i32, i32) {
        let k = at.partition_point(|&a| a <= t).clamp(1, points.len() - 1);
        let (a0, a1) = (at[k - 1], at[k]);
        let f = if a1 > a0 { (t - a0) / (a1 - a0) } else { 0.0 };
        let (p, q) = (points[k - 1], points[k]);
        (
            (p.0 as f64 + f * (q.0 - p.0) as f64).round() as i32,
            (p.1 as f64 + f * (q.1 - p.1) as f64).round() as i32,
        )
    };
    let mut s = 0.0;
    while points.len() > 1 && s < total {
        let e = (s + dash).min(total);
        // The dash follows the polyline: its own end points and every vertex between.
        let mut dash_points = vec![point_at(s)];
        dash_points.extend(
            at.iter()
                .zip(points)
                .filter(|(a, _)| **a > s && **a < e)
                .map(|(_, p)| *p),
        );
        dash_points.push(point_at(e));
        area.draw(&PathElement::new(dash_points, colour.stroke_width(width)))?;
        s += period;
    }
    Ok(())
}

/// A vertical error bar at pixel column `x` from `ys.0` to `ys.1`, with caps of
/// half-width `cap`.
pub(crate) fn error_bar<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    x: i32,
    ys: (i32, i32),
    cap: i32,
    style: ShapeStyle,
) -> DrawResult<DB> {
    root.draw(&PathElement::new(vec![(x, ys.0), (x, ys.1)], style))?;
    for y in [ys.0, ys.1] {
        root.draw(&PathElement::new(vec![(x - cap, y), (x + cap, y)], style))?;
    }
    Ok(())
}

/// One data series in pixel space: optional polyline, error bars with caps, markers.
pub(crate) struct SeriesStyle {
    /// Colour of line, bars and markers.
    pub colour: RGBColor,
    /// Marker shape.
    pub marker: Marker,
    /// Marker radius (px).
    pub radius: i32,
    /// Line width (px); 0 draws no connecting line.
    pub line: u32,
}

/// Draw points `(x, y, err)` mapped to pixels by `map` (NaN errors: no bar; a
/// non-finite x or y: point left out).
pub(crate) fn series<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    map: &dyn Fn(f64, f64) -> (i32, i32),
    points: &[(f64, f64, f64)],
    st: &SeriesStyle,
) -> DrawResult<DB> {
    let finite: Vec<&(f64, f64, f64)> = points
        .iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    if st.line > 0 && finite.len() > 1 {
        root.draw(&PathElement::new(
            finite.iter().map(|p| map(p.0, p.1)).collect::<Vec<_>>(),
            st.colour.stroke_width(st.line),
        ))?;
    }
    let bar = st.colour.stroke_width((st.line).max(2));
    for p in &finite {
        if p.2.is_finite() && p.2 > 0.0 {
            let (x, y_hi) = map(p.0, p.1 + p.2);
            let (_, y_lo) = map(p.0, p.1 - p.2);
            if (y_lo - y_hi).abs() > 1 {
                error_bar(root, x, (y_lo, y_hi), st.radius, bar)?;
            }
        }
    }
    for p in &finite {
        marker(root, st.marker, map(p.0, p.1), st.radius, &st.colour)?;
    }
    Ok(())
}

/// A straight line `width` px wide between sub-pixel points, anti-aliased on
/// bitmaps: each pixel takes the colour at the fraction of its area the line covers
/// (row by row for a steep line, column by column for a flat one; square caps).
/// Plotters draws bitmap lines without anti-aliasing, so a nearly vertical line
/// shows 1-px jogs. Vector backends get a plain path.
pub(crate) fn smooth_line<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    a: (f64, f64),
    b: (f64, f64),
    width: f64,
    colour: &RGBColor,
) -> DrawResult<DB> {
    if !is_raster::<DB>() {
        let p = |q: (f64, f64)| (q.0.round() as i32, q.1.round() as i32);
        return root.draw(&PathElement::new(
            vec![p(a), p(b)],
            colour.stroke_width(width.round().max(1.0) as u32),
        ));
    }
    let steep = (b.1 - a.1).abs() >= (b.0 - a.0).abs();
    // (u, v): v runs along the line's longer extent, u = u0 + slope (v - v0)
    let swap = |q: (f64, f64)| if steep { q } else { (q.1, q.0) };
    let (mut p0, mut p1) = (swap(a), swap(b));
    if p1.1 < p0.1 {
        std::mem::swap(&mut p0, &mut p1);
    }
    let slope = if p1.1 > p0.1 {
        (p1.0 - p0.0) / (p1.1 - p0.1)
    } else {
        0.0
    };
    let half = 0.5 * width * (1.0 + slope * slope).sqrt();
    let (v_lo, v_hi) = (p0.1 - 0.5 * width, p1.1 + 0.5 * width);
    let overlap = |lo: f64, hi: f64, k: i64| (hi.min(k as f64 + 1.0) - lo.max(k as f64)).max(0.0);
    for v in v_lo.floor() as i64..v_hi.ceil() as i64 {
        let v_cover = overlap(v_lo, v_hi, v);
        let u = p0.0 + slope * ((v as f64 + 0.5).clamp(p0.1, p1.1) - p0.1);
        let (u_lo, u_hi) = (u - half, u + half);
        for k in u_lo.floor() as i64..u_hi.ceil() as i64 {
            let alpha = (overlap(u_lo, u_hi, k) * v_cover).min(1.0);
            if alpha > 0.0 {
                let pixel = if steep { (k, v) } else { (v, k) };
                root.draw_pixel((pixel.0 as i32, pixel.1 as i32), &colour.mix(alpha))?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A nearly vertical anti-aliased line: every row holds the line's full width of
    /// ink, centred where the exact line is to within 0.05 px (a plain bitmap line is
    /// off by up to half a pixel, the jogs of Fig. 1's tilted cell edges).
    #[test]
    fn smooth_lines_have_no_jogs() {
        let (w, h) = (40u32, 200u32);
        let mut buf = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            smooth_line(&root, (10.0, 10.0), (17.0, 190.0), 3.0, &BLACK).unwrap();
            root.present().unwrap();
        }
        let slope = 7.0 / 180.0;
        for y in 20..180 {
            let ink: Vec<f64> = (0..w as usize)
                .map(|x| 1.0 - buf[(y * w as usize + x) * 3] as f64 / 255.0)
                .collect();
            let total: f64 = ink.iter().sum();
            let centre = ink
                .iter()
                .enumerate()
                .map(|(x, i)| (x as f64 + 0.5) * i)
                .sum::<f64>()
                / total;
            let exact = 10.0 + slope * (y as f64 + 0.5 - 10.0);
            assert!(
                (total - 3.0 * (1.0 + slope * slope).sqrt()).abs() < 0.05,
                "row {y}: {total}"
            );
            assert!(
                (centre - exact).abs() < 0.05,
                "row {y}: {centre} vs {exact}"
            );
        }
    }
}
