//! The figures' tests.

use super::boxes::*;
use super::formats::*;
use super::*;
use intent_core::SelectionScheme;

fn small_figure() -> Figure {
    let c = |s| Condition::Scheme(s);
    Figure {
        stem: "t".into(),
        caption: "A test".into(),
        x_label: "space".into(),
        y_label: "fraction".into(),
        y_min: None,
        y_max: 1.0,
        kind: Kind::Boxes,
        groups: vec![BoxGroup {
            label: "R2".into(),
            boxes: vec![
                BoxData {
                    condition: c(SelectionScheme::Greedy),
                    values: vec![0.1, 0.2, 0.3, 0.4, 0.9],
                    p_vs_grd: None,
                },
                BoxData {
                    condition: c(SelectionScheme::Kl),
                    values: vec![0.2, 0.3, 0.3, 0.4],
                    p_vs_grd: Some(0.004),
                },
            ],
        }],
        note: vec![format!("Stars: {STARS_NOTE}")],
    }
}

fn png_size(png: &[u8]) -> (u32, u32) {
    // The IHDR chunk: width and height, big-endian, at bytes 16..24.
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&png[16..20]), be(&png[20..24]))
}

#[test]
fn three_formats_have_the_requested_size() {
    // 120 mm x 80 mm at 150 dpi: 120 / 25.4 * 150 = 708.66 -> 709 px,
    // 80 / 25.4 * 150 = 472.44 -> 472 px; the PDF page is
    // 120 / 25.4 * 72 = 340.157 pt by 226.772 pt.
    let size = FigureSize {
        width_mm: 120.0,
        height_mm: 80.0,
        dpi: 150.0,
    };
    assert_eq!(size.png_pixels(), (709, 472));
    let files = figures(&[small_figure()], &size).unwrap();
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["t.svg", "t.pdf", "t.png"]);
    let svg = std::str::from_utf8(&files[0].1).unwrap();
    assert!(
        svg.starts_with("<svg width=\"120mm\" height=\"80mm\""),
        "{}",
        &svg[..80]
    );
    let pdf = &files[1].1;
    assert!(pdf.starts_with(b"%PDF-"));
    let text = String::from_utf8_lossy(pdf);
    let mediabox = text
        .split("/MediaBox [")
        .nth(1)
        .and_then(|s| s.split(']').next())
        .expect("a MediaBox");
    let nums: Vec<f64> = mediabox
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(nums.len(), 4);
    assert!((nums[2] - nums[0] - 340.157).abs() < 0.01, "{mediabox}");
    assert!((nums[3] - nums[1] - 226.772).abs() < 0.01, "{mediabox}");
    // The embedded font made it into the PDF (subset, named after it).
    assert!(text.contains("DejaVuSans"), "the PDF embeds the font");
    let png = &files[2].1;
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(png_size(png), (709, 472));
}

#[test]
fn every_format_is_the_same_on_every_run() {
    // svg2pdf's resource dictionaries come from a hash map, whose order
    // changes between conversions even in one process; the sorted
    // output must not.
    let size = FigureSize::default();
    let a = figures(&[small_figure()], &size).unwrap();
    for _ in 0..3 {
        let b = figures(&[small_figure()], &size).unwrap();
        for (x, y) in a.iter().zip(&b) {
            assert!(x.1 == y.1, "{} differs", x.0);
        }
    }
}

#[test]
fn text_is_drawn_in_the_png() {
    // The caption's glyphs must come out as dark pixels: with no font
    // (a fontdb that failed to load) the top band would be white.
    let size = FigureSize {
        width_mm: 100.0,
        height_mm: 60.0,
        dpi: 100.0,
    };
    let files = figures(&[small_figure()], &size).unwrap();
    let tree = usvg::Tree::from_data(&files[0].1, &usvg_options()).unwrap();
    let mut text_nodes = 0;
    fn count(g: &usvg::Group, n: &mut usize) {
        for c in g.children() {
            match c {
                usvg::Node::Text(_) => *n += 1,
                usvg::Node::Group(g) => count(g, n),
                _ => {}
            }
        }
    }
    count(tree.root(), &mut text_nodes);
    assert!(text_nodes > 5, "{text_nodes} text nodes");
    // usvg turns text into outlines when it finds the font; the
    // rendered caption band then has dark pixels.
    let png = &files[2].1;
    let pix = tiny_skia::Pixmap::decode_png(png).unwrap();
    let dark = pix
        .pixels()
        .iter()
        .take(pix.width() as usize * 30)
        .filter(|p| p.red() < 100)
        .count();
    assert!(dark > 20, "{dark} dark pixels in the caption band");
}

#[test]
fn sizes_out_of_range_are_refused_by_flag() {
    let bad = FigureSize {
        width_mm: 5.0,
        ..FigureSize::default()
    };
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("--figure-width"), "{e}");
    let bad = FigureSize {
        dpi: 0.0,
        ..FigureSize::default()
    };
    assert!(bad.validate().unwrap_err().to_string().contains("--dpi"));
    assert!(FigureSize::default().validate().is_ok());
}

#[test]
fn the_palette_tells_every_scheme_apart() {
    // GRD, ENT, KL, HEU, ADA (the default study) and the others: each
    // has its own colour, marker and dash pattern.
    let all = [
        SelectionScheme::Greedy,
        SelectionScheme::Entropy,
        SelectionScheme::EntropyArgmax,
        SelectionScheme::Kl,
        SelectionScheme::Heuristic,
        SelectionScheme::Adaptive,
    ]
    .map(Condition::Scheme);
    let mut conds = all.to_vec();
    conds.push(Condition::Unassisted);
    for (i, a) in conds.iter().enumerate() {
        for b in &conds[i + 1..] {
            let (x, y) = (a.info(), b.info());
            assert_ne!(x.colour, y.colour, "{} and {}", x.name, y.name);
            assert_ne!(x.marker, y.marker, "{} and {}", x.name, y.name);
            assert_ne!(x.dash, y.dash, "{} and {}", x.name, y.name);
        }
    }
    // The five of the default study are Okabe-Ito colours.
    let okabe_ito = [
        (0, 0, 0),
        (230, 159, 0),
        (86, 180, 233),
        (0, 158, 115),
        (240, 228, 66),
        (0, 114, 178),
        (213, 94, 0),
        (204, 121, 167),
    ];
    for c in conds {
        assert!(okabe_ito.contains(&c.info().colour), "{}", c.name());
    }
}

#[test]
fn boxes_keep_their_outliers_and_ticks_have_no_negative_zero() {
    // 1..=9 and 100: quartiles 3.25 and 7.75 (linear interpolation),
    // IQR 4.5, upper fence 14.5: 100 is the one outlier, the upper
    // whisker ends at 9.
    let mut v: Vec<f64> = (1..=9).map(f64::from).collect();
    v.push(100.0);
    let b = box_shape(&v);
    assert_eq!(b.outliers, vec![100.0]);
    assert_eq!(b.high, 9.0);
    assert_eq!(b.low, 1.0);
    assert_eq!(tick_label(-0.0), "0");
    assert_eq!(tick_label(-1e-12), "0");
    assert_eq!(tick_label(0.25), "0.25");
    assert_eq!(tick_label(-0.5), "-0.5");
    assert_eq!(tick_label(2.0), "2");
}
