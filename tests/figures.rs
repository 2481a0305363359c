//! Every figure renders from a real `results.h5` (square-lattice runs through the
//! analyzer) plus synthetic fit results, and the files are valid PNG and SVG with
//! the expected panels. Set `SHEARPERC_FIGURES_OUT=DIR` to keep the figures.

mod common;

use shearperc::analyze::{analyze, AnalyzeOptions, Quiet};
use shearperc::figures::{
    draw_from_results, Collapse, ExponentsRow, FigureOptions, FitInputs, RateLaw, FIGURE_NAMES,
};
use shearperc::reference::random_percolation;
use std::path::Path;

/// Width and height of a PNG, after checking its signature, every chunk's CRC, and
/// that the image data inflate to exactly the bytes the header promises.
fn decode_png(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let mut at = 8;
    let mut header = None;
    let mut idat = Vec::new();
    let mut saw_end = false;
    while at + 12 <= bytes.len() {
        let len = u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        let kind = &bytes[at + 4..at + 8];
        let data = &bytes[at + 8..at + 8 + len];
        let crc = u32::from_be_bytes(bytes[at + 8 + len..at + 12 + len].try_into().unwrap());
        let mut c = flate2::Crc::new();
        c.update(&bytes[at + 4..at + 8 + len]);
        assert_eq!(
            c.sum(),
            crc,
            "CRC of chunk {}",
            String::from_utf8_lossy(kind)
        );
        match kind {
            b"IHDR" => header = Some((data[..4].to_vec(), data[4..8].to_vec(), data[8], data[9])),
            b"IDAT" => idat.extend_from_slice(data),
            b"IEND" => saw_end = true,
            _ => {}
        }
        at += 12 + len;
    }
    assert!(saw_end, "IEND chunk");
    let (w, h, depth, colour) = header.expect("IHDR chunk");
    let w = u32::from_be_bytes(w.try_into().unwrap());
    let h = u32::from_be_bytes(h.try_into().unwrap());
    assert_eq!(depth, 8);
    let channels = match colour {
        2 => 3,
        6 => 4,
        c => panic!("unexpected PNG colour type {c}"),
    };
    let mut raw = Vec::new();
    std::io::Read::read_to_end(&mut flate2::read::ZlibDecoder::new(&idat[..]), &mut raw).unwrap();
    assert_eq!(
        raw.len(),
        h as usize * (1 + w as usize * channels),
        "inflated size"
    );
    (w, h)
}

/// The SVG's text, after checking it is a complete document with balanced text elements.
fn read_svg(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let start = text.trim_start();
    assert!(
        start.starts_with("<svg") || start.starts_with("<?xml"),
        "{path:?}"
    );
    assert!(text.trim_end().ends_with("</svg>"), "{path:?}");
    assert_eq!(
        text.matches("<text").count(),
        text.matches("</text>").count()
    );
    text
}

/// Synthetic fit results (this test's inputs, not measurements): a rate law
/// nu - 1.21 = 0.03 x^0.7 above rc = 1e-5, and matching gamma, beta, eta.
fn synthetic_exponents() -> (Vec<ExponentsRow>, RateLaw) {
    let law = RateLaw {
        rc: 1e-5,
        a: 0.03,
        a_err: 0.004,
        b: 0.7,
        b_err: 0.04,
        a_prime: 0.05,
        a_prime_err: 0.005,
        nu_rp: 1.21,
        gamma_rp: 2.06,
        ..RateLaw::default()
    };
    let points = [1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 3e-4, 1e-3]
        .iter()
        .map(|&rate| {
            let x = ((rate - law.rc) / law.rc).max(0.0);
            let nu = law.nu_rp + law.a * x.powf(law.b);
            let gamma = law.gamma_rp + law.a_prime * x.powf(law.b);
            let beta = 0.18 + 0.004 * x.powf(law.b);
            ExponentsRow {
                rate,
                f_c: 0.5,
                f_c_err: 0.002,
                nu,
                nu_err: 0.03,
                beta,
                beta_err: 0.02,
                gamma,
                gamma_err: 0.06,
                eta_gr: 0.30,
                eta_gr_err: 0.03,
                eta_beta: 2.0 * beta / nu,
                eta_gamma: 2.0 - gamma / nu,
                d_f: 1.85,
                d_f_err: 0.01,
                ..ExponentsRow::default()
            }
        })
        .collect();
    (points, law)
}

#[test]
fn every_figure_renders_as_valid_png_and_svg() {
    let started = std::time::Instant::now();
    let dir = tempfile::tempdir().unwrap();
    common::write_lattice_ensemble(
        dir.path(),
        &[(8, 1), (12, 2), (16, 3), (24, 4)],
        2,
        40,
        1e-6,
    );
    let out = dir.path().join("out");
    let options = AnalyzeOptions {
        inputs: vec![dir.path().to_path_buf()],
        out: out.clone(),
        ..AnalyzeOptions::default()
    };
    analyze(&options, &Quiet).unwrap();
    let h5 = out.join("results.h5");

    let (exponents, law) = synthetic_exponents();
    // The Fig. 2 collapse with the exact 2D bond-percolation values of the square
    // lattice these runs are (f_c = 1/2, nu = 4/3, beta = 5/36, gamma = 43/18).
    let fits = FitInputs {
        exponents,
        rate_law: Some(law),
        collapse: Some(Collapse {
            f_c: 0.5,
            nu: random_percolation::NU,
            nu_err: f64::NAN,
            beta: random_percolation::BETA,
            beta_err: f64::NAN,
            gamma: random_percolation::GAMMA,
            gamma_err: f64::NAN,
        }),
    };
    let keep = std::env::var_os("SHEARPERC_FIGURES_OUT").map(std::path::PathBuf::from);
    let fig_dir = keep.clone().unwrap_or_else(|| out.join("figures"));
    let report = draw_from_results(&h5, &fits, &fig_dir, &FigureOptions::default()).unwrap();
    assert!(report.skipped.is_empty(), "{:?}", report.lines());
    assert_eq!(
        report
            .drawn
            .iter()
            .map(|d| d.name.as_str())
            .collect::<Vec<_>>(),
        FIGURE_NAMES
    );
    for d in &report.drawn {
        let (w, h) = decode_png(&std::fs::read(&d.png).unwrap());
        assert!(w >= 1600 && h >= 900, "{}: {w}x{h}", d.name);
        let svg = read_svg(&d.svg).replace('\n', "");
        let panels = ["A", "B", "C"]
            .iter()
            .filter(|l| svg.contains(&format!(">{l}</text>")))
            .count();
        let expected = match d.name.as_str() {
            "fig1_snapshots" | "fig2_fss" | "fig3_exponents" => 3,
            _ => 0,
        };
        assert_eq!(panels, expected, "{}: panel letters", d.name);
    }
    let svg = |name: &str| read_svg(&fig_dir.join(format!("{name}.svg"))).replace('\n', "");
    // Axis titles and the collapse insets (one per panel) are there.
    let fig2 = svg("fig2_fss");
    for title in [
        "spanning probability P",
        "percolation strength P",
        "mean cluster size",
    ] {
        assert!(fig2.contains(title), "fig2 lacks {title}");
    }
    assert_eq!(
        fig2.matches("(f</text>").count(),
        3,
        "three collapse insets"
    );
    let fig3 = svg("fig3_exponents");
    // Each panel's y title ends in its exponent (long or short form, whichever fits).
    for symbol in ['\u{03BD}', '\u{03B2}', '\u{03B3}'] {
        assert!(
            fig3.contains(&format!("{symbol}</text>")),
            "fig3 lacks {symbol}"
        );
    }
    assert!(svg("fig4_eta").contains("exponent \u{03B7}"));
    assert!(svg("fig5_rate_law").contains("reduced rate"));

    // Fig. 1 of the same frame sheared into a tilted (Lees-Edwards) cell: an affine
    // shear keeps every bond's image valid, so the links must still join up across
    // the slanted edges.
    let mut snap = shearperc::output::results_h5::read_snapshot(&h5)
        .unwrap()
        .unwrap();
    let shear = 0.35;
    let (ylo, ly) = (snap.cell.origin[1], snap.cell.ly);
    snap.cell = shearperc::cell::Cell::tilted(snap.cell.origin, snap.cell.lx, ly, shear * ly);
    for p in &mut snap.positions {
        p[0] += shear * (p[1] - ylo);
    }
    let tilted_dir = fig_dir.join("tilted");
    let tilted = shearperc::figures::snapshot::fig1_snapshots(&snap, &tilted_dir).unwrap();
    assert!(matches!(tilted, shearperc::figures::Outcome::Drawn { .. }));
    decode_png(&std::fs::read(tilted_dir.join("fig1_snapshots.png")).unwrap());

    // Without fits, Figs 3-5 are skipped with reasons and Fig. 2 loses its insets.
    let bare = draw_from_results(
        &h5,
        &FitInputs::default(),
        &out.join("bare"),
        &FigureOptions::default(),
    )
    .unwrap();
    assert_eq!(bare.drawn.len(), 2);
    assert_eq!(bare.skipped.len(), 3);
    assert!(bare.drawn[1].note.contains("no insets"));
    assert!(
        started.elapsed().as_secs_f64() < 20.0,
        "took {:?}",
        started.elapsed()
    );
}
