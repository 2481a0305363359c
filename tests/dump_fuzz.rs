//! Mutation fuzzing of the dump reader (issue 13): a small lattice run's dumps are
//! mutated (bytes flipped, ranges cut or repeated, numbers replaced by absurd ones) and
//! read and assembled frame by frame. The reader must return Ok or Err, never panic.
//! Bounded to a few seconds of `cargo test`; a failure prints the mutation, which then
//! belongs in tests/analyze_errors.rs as a regression test.

use proptest::prelude::*;
use shearperc::read::dump::writer::{write_run, WriteOptions};
use shearperc::read::dump::Run;
use shearperc::read::lattice::{lattice_frames, LatticeKind};

/// One edit of a dump's bytes; positions are fractions of the file length.
#[derive(Clone, Debug)]
enum Mutation {
    Flip(f64, u8),
    Cut(f64, f64),
    Repeat(f64, f64),
    Number(f64, &'static str),
}

const ABSURD: &[&str] = &[
    "nan",
    "-inf",
    "3.1e400",
    "1e308",
    "-1",
    "0",
    "1e-300",
    "9223372036854775807",
    "2147483648",
    "4611686018427387904",
    "-0",
    "",
    "x",
];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (0.0..1.0, any::<u8>()).prop_map(|(p, b)| Mutation::Flip(p, b)),
        (0.0..1.0, 0.0..0.2).prop_map(|(p, l)| Mutation::Cut(p, l)),
        (0.0..1.0, 0.0..0.2).prop_map(|(p, l)| Mutation::Repeat(p, l)),
        (0.0..1.0, prop::sample::select(ABSURD)).prop_map(|(p, n)| Mutation::Number(p, n)),
    ]
}

fn apply(text: &[u8], m: &Mutation) -> Vec<u8> {
    let at = |f: f64| ((f * text.len() as f64) as usize).min(text.len());
    let mut out = text.to_vec();
    match *m {
        Mutation::Flip(p, b) => {
            let k = at(p).min(text.len().saturating_sub(1));
            out[k] = b;
        }
        Mutation::Cut(p, l) => {
            let (a, b) = (at(p), at(p + l));
            out.drain(a..b);
        }
        Mutation::Repeat(p, l) => {
            let (a, b) = (at(p), at(p + l));
            let piece = text[a..b].to_vec();
            out.splice(b..b, piece);
        }
        Mutation::Number(p, n) => {
            // replace the whitespace-separated token at p
            let k = at(p).min(text.len().saturating_sub(1));
            let start = text[..k]
                .iter()
                .rposition(|c| c.is_ascii_whitespace())
                .map_or(0, |i| i + 1);
            let end = text[k..]
                .iter()
                .position(|c| c.is_ascii_whitespace())
                .map_or(text.len(), |i| k + i);
            out.splice(start..end.max(start), n.bytes());
        }
    }
    out
}

/// Read and assemble every frame; any outcome but a panic is fine.
fn read_all(run: &Run) {
    let Ok(mut frames) = run.frames(None) else {
        return;
    };
    let assembler = frames.assembler();
    while let Ok(Some(raw)) = frames.next_raw() {
        let _ = assembler.assemble(&raw);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_dumps_never_panic(
        in_atoms in any::<bool>(),
        gzip in any::<bool>(),
        mutations in prop::collection::vec(mutation(), 1..4),
    ) {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("run");
        let frames = lattice_frames(LatticeKind::Triangular, 4, 3, 7);
        write_run(&dir, &frames, &WriteOptions::default(), serde_json::json!({"n_particles": 16}))
            .unwrap();
        let name = if in_atoms { "atoms.dump" } else { "pairs.dump" };
        let mut text = std::fs::read(dir.join(name)).unwrap();
        for m in &mutations {
            text = apply(&text, m);
        }
        if gzip {
            let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
            std::io::Write::write_all(&mut enc, &text).unwrap();
            text = enc.finish().unwrap();
            std::fs::remove_file(dir.join(name)).unwrap();
            std::fs::write(dir.join(format!("{name}.gz")), &text).unwrap();
        } else {
            std::fs::write(dir.join(name), &text).unwrap();
        }
        if let Ok(run) = Run::open(&dir) {
            read_all(&run);
        }
    }
}
