//! The producer offers compression (issue 10 D): one tiny run of real LAMMPS with the
//! same seed written plain, gzip and zstd (`custom/zstd`, `local/zstd`) holds the same
//! text once decompressed, passes `shearperc run`'s frame check, and analyses to a
//! byte-identical curves.csv.

mod common;

use common::run_deck;
use shearperc::analyze::{analyze, AnalyzeOptions, Quiet};
use shearperc::simulation::params::{Compression, RunParams};
use std::io::Read;
use std::path::Path;

fn text(path: &Path) -> Vec<u8> {
    let file = std::fs::File::open(path).unwrap();
    let mut out = Vec::new();
    match path.extension().and_then(|e| e.to_str()) {
        Some("gz") => flate2::read::MultiGzDecoder::new(file)
            .read_to_end(&mut out)
            .unwrap(),
        Some("zst") => zstd::stream::read::Decoder::new(file)
            .unwrap()
            .read_to_end(&mut out)
            .unwrap(),
        _ => std::io::BufReader::new(file).read_to_end(&mut out).unwrap(),
    };
    out
}

#[test]
fn plain_gzip_and_zstd_runs_of_one_seed_analyse_identically() {
    let root = tempfile::tempdir().unwrap();
    let mut curves = Vec::new();
    let mut dumps = Vec::new();
    for compression in [Compression::None, Compression::Gzip, Compression::Zstd] {
        let dir = root.path().join(format!("{compression:?}"));
        let params = RunParams {
            strain_discard: 0.05,
            strain_between: Some(0.01),
            configs: 5,
            restart_every: Some(2),
            compression,
            ..RunParams::paper(128, 1e-3, 23)
        };
        let description = run_deck(&dir, &params);
        assert!(dir.join("DONE").exists(), "{compression:?}: frames checked");
        let (atoms, pairs) = (
            dir.join(&description.files.atoms),
            dir.join(&description.files.pairs),
        );
        let ext = compression.dump_ext();
        assert!(
            description.files.atoms.ends_with(ext) && atoms.exists() && pairs.exists(),
            "{compression:?}: {atoms:?}"
        );
        if compression == Compression::Zstd {
            // written by LAMMPS itself: zstd frames, one per dump frame
            let head = std::fs::read(&pairs).unwrap();
            assert_eq!(head[..4], [0x28, 0xb5, 0x2f, 0xfd]);
        }
        dumps.push((compression, text(&atoms), text(&pairs)));
        let out = root.path().join(format!("out-{compression:?}"));
        analyze(
            &AnalyzeOptions {
                inputs: vec![dir.clone()],
                out: out.clone(),
                cache: false,
                figures: false,
                ..AnalyzeOptions::default()
            },
            &Quiet,
        )
        .unwrap();
        curves.push((compression, std::fs::read(out.join("curves.csv")).unwrap()));
    }
    for (c, atoms, pairs) in &dumps[1..] {
        assert!(atoms == &dumps[0].1, "{c:?}: atoms text differs from plain");
        assert!(pairs == &dumps[0].2, "{c:?}: pairs text differs from plain");
    }
    assert!(dumps[0].2.len() > 1000, "contacts were dumped");
    for (c, bytes) in &curves[1..] {
        assert!(
            bytes == &curves[0].1,
            "{c:?}: curves.csv differs from plain"
        );
    }
}
