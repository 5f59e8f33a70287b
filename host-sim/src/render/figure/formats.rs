//! One drawing in three formats: the SVG plotters draws, given its physical
//! size, converted to PDF and rasterised to PNG with the embedded font only.

use super::*;

/// The options every conversion parses the SVG with: the embedded font as
/// the only font, and as every generic family.
pub(super) fn usvg_options() -> usvg::Options<'static> {
    let mut opt = usvg::Options {
        font_family: FAMILY.into(),
        ..usvg::Options::default()
    };
    let db = opt.fontdb_mut();
    db.load_font_data(FONT.to_vec());
    db.set_sans_serif_family(FAMILY);
    db.set_serif_family(FAMILY);
    db.set_monospace_family(FAMILY);
    opt
}

/// Gives a plotters SVG its physical size (the canvas becomes the view box),
/// then converts it to PDF and PNG: `[stem.svg, stem.pdf, stem.png]`.
pub fn three_formats(stem: &str, svg: &str, size: &FigureSize) -> Result<Vec<(String, Vec<u8>)>> {
    let (cw, ch) = size.canvas();
    let head = format!("<svg width=\"{cw}\" height=\"{ch}\" viewBox=\"0 0 {cw} {ch}\"");
    ensure!(
        svg.starts_with(&head),
        "{stem}: the drawing does not start with the expected SVG root"
    );
    let svg = svg.replacen(
        &head,
        &format!(
            "<svg width=\"{}mm\" height=\"{}mm\" viewBox=\"0 0 {cw} {ch}\"",
            size.width_mm, size.height_mm
        ),
        1,
    );
    let tree = usvg::Tree::from_str(&svg, &usvg_options())
        .with_context(|| format!("{stem}: parsing its own SVG"))?;
    // usvg measures the root's millimetres at 96 units per inch; svg2pdf
    // told the same gives a page of exactly the requested points.
    let pdf = svg2pdf::to_pdf(
        &tree,
        svg2pdf::ConversionOptions::default(),
        svg2pdf::PageOptions { dpi: 96.0 },
    )
    .map_err(|e| anyhow!("{stem}: PDF: {e}"))?;
    let pdf = sorted_resources(pdf);
    let (pw, ph) = size.png_pixels();
    let mut pixmap =
        tiny_skia::Pixmap::new(pw, ph).ok_or_else(|| anyhow!("{stem}: PNG of {pw}x{ph}"))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    let t = tiny_skia::Transform::from_scale(
        pw as f32 / tree.size().width(),
        ph as f32 / tree.size().height(),
    );
    resvg::render(&tree, t, &mut pixmap.as_mut());
    let png = pixmap
        .encode_png()
        .map_err(|e| anyhow!("{stem}: PNG: {e}"))?;
    Ok(vec![
        (format!("{stem}.svg"), svg.into_bytes()),
        (format!("{stem}.pdf"), pdf),
        (format!("{stem}.png"), png),
    ])
}

/// The PDF with the entries of its resource dictionaries in name order.
/// svg2pdf writes them from a hash map, so their order (not their content)
/// changes from one conversion to the next; sorting the lines of each
/// dictionary in place keeps every byte count, so the cross-reference
/// table stays valid, and makes the file the same on every run. A
/// dictionary whose entries are not one per line is left as it is.
pub fn sorted_resources(mut pdf: Vec<u8>) -> Vec<u8> {
    fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
        hay.windows(needle.len()).position(|w| w == needle)
    }
    for key in [
        &b"/ExtGState <<\n"[..],
        b"/XObject <<\n",
        b"/Pattern <<\n",
        b"/Shading <<\n",
        b"/ColorSpace <<\n",
        b"/Font <<\n",
    ] {
        let mut from = 0;
        while let Some(i) = find(&pdf[from..], key) {
            let start = from + i + key.len();
            let Some(j) = find(&pdf[start..], b">>") else {
                break;
            };
            let end = start + j;
            from = end;
            // Entry lines, then the closing line's indentation.
            let Some(last_nl) = pdf[start..end].iter().rposition(|&b| b == b'\n') else {
                continue;
            };
            let body = &pdf[start..start + last_nl];
            let mut lines: Vec<&[u8]> = body.split(|&b| b == b'\n').collect();
            let one_per_line = lines.iter().all(|l| {
                let t = l.trim_ascii_start();
                t.first() == Some(&b'/') && find(t, b"<<").is_none() && t.len() < 200
            });
            if !one_per_line {
                continue;
            }
            lines.sort();
            let sorted = lines.join(&b'\n');
            pdf[start..start + last_nl].copy_from_slice(&sorted);
        }
    }
    pdf
}

/// Draws with `draw` on an SVG canvas of `size`, then [`three_formats`].
pub(super) fn drawn(
    stem: &str,
    size: &FigureSize,
    draw: impl FnOnce(DrawingArea<SVGBackend<'_>, Shift>) -> Result<()>,
) -> Result<Vec<(String, Vec<u8>)>> {
    register();
    size.validate()?;
    let mut svg = String::new();
    {
        let area = SVGBackend::with_string(&mut svg, size.canvas()).into_drawing_area();
        draw(area)?;
    }
    three_formats(stem, &svg, size)
}
